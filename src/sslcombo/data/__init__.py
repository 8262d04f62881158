"""Packaged data files (field presets, robot and vision profiles, ball parameters)."""

import copy
import functools
import tomllib
from importlib import resources


@functools.lru_cache(maxsize=None)
def _parsed(filename: str) -> dict:
    with resources.files(__package__).joinpath(filename).open("rb") as fh:
        return tomllib.load(fh)


def load_table(filename: str) -> dict:
    """Parse one packaged TOML file and return its top-level table (a fresh copy: the parse is
    cached per process, since an episode's build loads the same presets many times)."""
    return copy.deepcopy(_parsed(filename))
