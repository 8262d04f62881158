#!/usr/bin/env bash
# Build and install rSim (PyPI `rc-robosim`, the engine of rSoccer) into a Python environment.
#
#   tools/build_rsim.sh PYTHON        e.g. tools/build_rsim.sh .venv/bin/python
#
# rc-robosim is on PyPI only as an sdist whose CMakeLists fetches pybind11 from GitHub at
# configure time, which fails on a machine that reaches only package registries. This script
# downloads the pinned sdist with pip, replaces that FetchContent block by
# `find_package(pybind11 CONFIG REQUIRED)` with pybind11 from PyPI, and builds it with
# `pip install --no-build-isolation`. rSim links Debian's ODE (libode-dev): when it is missing and
# we are root with apt-get, it is installed; otherwise the script stops and says what to run.
#
# Idempotent: it does nothing when the pinned version already imports. Fails loudly (set -e,
# a message naming what is missing). Nothing of rSim's source is committed: it is unpacked under
# build/rsim/ (git-ignored).
set -euo pipefail

RSIM_VERSION=1.2
RSIM_SHA256=5080167ece949ad83b6e59fa96420ad0a1b5b8abd8c602776b70fa6c127961e7
PYBIND11_SPEC='pybind11>=2.10,<3'
BUILD_DEPS=(setuptools wheel 'scikit-build>=0.17,<0.19' 'setuptools_scm>=6.2' "$PYBIND11_SPEC")

die() { echo "build_rsim: error: $*" >&2; exit 1; }

[ $# -eq 1 ] || die "usage: tools/build_rsim.sh PYTHON (the python of the environment to install into)"
[ -x "$1" ] && [ -f "$1" ] || die "python '$1' is not an executable file"
PY="$(cd "$(dirname "$1")" && pwd)/$(basename "$1")"  # absolute, symlinks kept (a venv's python is one)
ROOT=$(cd "$(dirname "$0")/.." && pwd)
WORK="$ROOT/build/rsim"

installed() {
    "$PY" - "$RSIM_VERSION" <<'EOF' >/dev/null 2>&1
import sys
from importlib.metadata import version
import robosim
assert version("rc-robosim") == sys.argv[1]
robosim.SSL(1, 1, 0, 1, [0.0, 0.0, 0.0, 0.0], [[-1.0, 0.0, 0.0]], [])
EOF
}

if installed; then
    echo "build_rsim: rc-robosim $RSIM_VERSION already installed for $PY"
    exit 0
fi
start=$(date +%s)

# -- system: cmake, a C++ compiler, ODE ---------------------------------------------------------
command -v cmake >/dev/null || die "cmake not found (Debian: apt-get install cmake)"
command -v g++ >/dev/null || command -v c++ >/dev/null || die "no C++ compiler found (Debian: apt-get install g++)"
if [ ! -f /usr/include/ode/ode.h ] && [ ! -f /usr/local/include/ode/ode.h ]; then
    if [ "$(id -u)" = "0" ] && command -v apt-get >/dev/null; then
        echo "build_rsim: installing Debian's libode-dev (ODE, rSim's physics engine)"
        apt-get update -qq || die "apt-get update failed"
        DEBIAN_FRONTEND=noninteractive apt-get install -y -qq libode-dev >/dev/null \
            || die "apt-get install libode-dev failed"
    else
        die "ODE headers not found; install Debian's libode-dev (apt-get install libode-dev) and run again"
    fi
fi

# -- build tools into the environment ------------------------------------------------------------
"$PY" -m pip install --quiet "${BUILD_DEPS[@]}" || die "could not install the build tools ${BUILD_DEPS[*]}"
PYBIND11_DIR=$("$PY" -m pybind11 --cmakedir) || die "pybind11 did not report its CMake directory"

# -- the sdist -----------------------------------------------------------------------------------
mkdir -p "$WORK"
SDIST="$WORK/rc-robosim-$RSIM_VERSION.tar.gz"
if [ ! -f "$SDIST" ]; then
    "$PY" -m pip download --quiet --no-deps --no-build-isolation --no-binary rc-robosim \
        --dest "$WORK" "rc-robosim==$RSIM_VERSION" || die "could not download the rc-robosim $RSIM_VERSION sdist"
fi
[ -f "$SDIST" ] || die "pip did not leave $SDIST"
got=$(sha256sum "$SDIST" | cut -d' ' -f1)
[ "$got" = "$RSIM_SHA256" ] || die "$SDIST has sha256 $got, expected $RSIM_SHA256"
SRC="$WORK/rc-robosim-$RSIM_VERSION"
rm -rf "$SRC" "$WORK/_skbuild"
tar -xzf "$SDIST" -C "$WORK"

# -- patch: pybind11 from PyPI instead of FetchContent from GitHub ------------------------------
"$PY" - "$SRC/CMakeLists.txt" "$PYBIND11_DIR" <<'EOF' || die "could not patch CMakeLists.txt"
import re, sys
path, cmakedir = sys.argv[1], sys.argv[2]
text = open(path).read()
block = re.compile(r"include\(FetchContent\).*?FetchContent_MakeAvailable\(pybind11\)", re.S)
if not block.search(text):
    sys.exit("the FetchContent block for pybind11 was not found: the sdist changed")
text = block.sub(f'set(pybind11_DIR "{cmakedir}")\nfind_package(pybind11 CONFIG REQUIRED)', text)
open(path, "w").write(text)
EOF
grep -q "github.com" "$SRC/CMakeLists.txt" && die "the patched CMakeLists.txt still downloads from GitHub"

# -- build and install ---------------------------------------------------------------------------
(cd "$SRC" && "$PY" -m pip install --quiet --no-build-isolation --no-deps .) \
    || die "building rc-robosim failed (see the compiler output above)"
installed || die "rc-robosim was built but 'import robosim' or a one-robot world failed"
echo "build_rsim: rc-robosim $RSIM_VERSION installed for $PY in $(( $(date +%s) - start )) s"
