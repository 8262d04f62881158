"""Write constraints.txt: the exact versions, in this environment, of everything sslcombo needs.

``make`` installs with ``pip install -c constraints.txt``, so a published figure can be re-run
with the versions that made it (MuJoCo's physics changes between releases). The file holds the
dependency closure of ``sslcombo[test,dask]`` as installed here (read with importlib.metadata,
markers evaluated for this interpreter), not the whole environment's ``pip freeze``.

    .venv/bin/python tools/lock.py            # rewrite constraints.txt
    .venv/bin/python tools/lock.py --check    # exit 1 if it differs from this environment
"""

from __future__ import annotations

import argparse
import platform
import sys
from importlib.metadata import PackageNotFoundError, distribution
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]
EXTRAS = ("test", "dask")


def closure(extras=EXTRAS) -> dict[str, str]:
    """{distribution name: version} of pyproject.toml's requirements (with ``extras``), recursively
    through the installed packages' own requirements."""
    import tomllib

    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    lines = list(project["dependencies"]) + [r for e in extras for r in project["optional-dependencies"][e]]
    root = project["name"]
    found: dict[str, str] = {}
    todo = [(Requirement(line).name, tuple(sorted(Requirement(line).extras))) for line in lines]
    seen = set()
    while todo:
        name, ex = todo.pop()
        key = (canonicalize_name(name), ex)
        if key in seen:
            continue
        seen.add(key)
        try:
            dist = distribution(name)
        except PackageNotFoundError:
            continue  # an optional requirement not installed here
        if canonicalize_name(name) != canonicalize_name(root):
            found[dist.metadata["Name"]] = dist.version
        for line in dist.requires or ():
            req = Requirement(line)
            env_ok = [req.marker is None or req.marker.evaluate({"extra": e}) for e in (ex or ("",))]
            if req.marker is None or any(env_ok):
                todo.append((req.name, tuple(sorted(req.extras))))
    return dict(sorted(found.items(), key=lambda kv: kv[0].lower()))


def text() -> str:
    pins = closure()
    head = [f"# sslcombo's dependencies as last tested: Python {platform.python_version()} on "
            f"{platform.system()} {platform.machine()}.",
            "# Written by tools/lock.py; the Makefile installs with `pip install -c constraints.txt`",
            "# (make CONSTRAINTS= ... installs without it).", ""]
    return "\n".join(head + [f"{n}=={v}" for n, v in pins.items()]) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--check", action="store_true", help="compare with constraints.txt instead of writing it")
    args = ap.parse_args(argv)
    path = ROOT / "constraints.txt"
    new = text()
    if args.check:
        old = path.read_text() if path.exists() else ""
        if strip_lines(old) != strip_lines(new):
            print("constraints.txt differs from this environment; run tools/lock.py", file=sys.stderr)
            return 1
        return 0
    path.write_text(new)
    print(f"wrote {path} ({len(strip_lines(new))} packages)")
    return 0


def strip_lines(s: str) -> list[str]:
    return [ln for ln in s.splitlines() if ln and not ln.startswith("#")]


if __name__ == "__main__":
    raise SystemExit(main())
