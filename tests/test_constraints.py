"""constraints.txt pins every requirement of pyproject.toml, inside its range, and the Makefile installs with it."""

import re
import tomllib
from pathlib import Path

from packaging.requirements import Requirement
from packaging.utils import canonicalize_name

ROOT = Path(__file__).resolve().parents[1]


def test_constraints_pin_every_requirement_within_its_range():
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())["project"]
    pins = {}
    for line in (ROOT / "constraints.txt").read_text().splitlines():
        if line and not line.startswith("#"):
            name, _, version = line.partition("==")
            assert version, f"not an exact pin: {line!r}"
            pins[canonicalize_name(name)] = version
    reqs = [*project["dependencies"], *project["optional-dependencies"]["test"],
            *project["optional-dependencies"]["dask"]]
    for line in reqs:
        req = Requirement(line)
        name = canonicalize_name(req.name)
        assert name in pins, f"{req.name} is not pinned in constraints.txt (run tools/lock.py)"
        assert req.specifier.contains(pins[name], prereleases=True), (line, pins[name])


def test_the_makefile_installs_with_the_constraints_and_names_its_python():
    make = (ROOT / "Makefile").read_text()
    assert "CONSTRAINTS ?= constraints.txt" in make
    assert len(re.findall(r"pip install --quiet \$\(PIP_C\) -e", make)) == 2
    assert "make: using $(PYTHON)" in make and "(3, 11) <= v <= (3, 13)" in make
