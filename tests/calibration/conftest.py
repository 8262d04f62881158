"""Calibrated plants shared by the calibration tests (each calibration takes a few seconds)."""

import pytest

from truth import calibrated

#: the plants the tests calibrate: a few of the varied profile and one grSim-like
PLANTS = (("varied", 0), ("varied", 3), ("varied", 4), ("grsim-like", 0))


@pytest.fixture(scope="session")
def plants():
    cache = {}

    def get(name, seed):
        if (name, seed) not in cache:
            cache[(name, seed)] = calibrated(name, seed)
        return cache[(name, seed)]

    return get
