"""Packaged data files (field presets, robot and vision profiles, ball parameters)."""

import copy
import tomllib
from importlib import resources

_parsed: dict = {}  # filename -> (file's (mtime, size), parsed table): an episode reads a dozen of them


def load_table(filename: str) -> dict:
    """Parse one packaged TOML file and return its top-level table (a fresh copy: the caller may change it).

    The parse is kept per file while the file is unchanged (its modification time and size)."""
    path = resources.files(__package__).joinpath(filename)
    try:
        st = path.stat()  # a file on disk (not inside a zip)
        stamp = (st.st_mtime_ns, st.st_size)
    except (AttributeError, OSError):
        stamp = None
    hit = _parsed.get(filename)
    if stamp is not None and hit is not None and hit[0] == stamp:
        return copy.deepcopy(hit[1])
    with path.open("rb") as fh:
        table = tomllib.load(fh)
    if stamp is not None:
        _parsed[filename] = (stamp, table)
        return copy.deepcopy(table)
    return table
