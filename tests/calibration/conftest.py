"""Calibrated plants shared by the calibration tests (each calibration takes a few seconds)."""

import pytest

from truth import calibrated

#: the plants the tests calibrate: varied without (0) and with (3) the spin kept, and one grSim-like
PLANTS = (("varied", 0), ("varied", 3), ("grsim-like", 0))
#: more varied plants, for ``-m slow``
SLOW_PLANTS = (("varied", 1), ("varied", 2), ("varied", 4), ("varied", 5))


@pytest.fixture(scope="session")
def plants():
    cache = {}

    def get(name, seed):
        if (name, seed) not in cache:
            cache[(name, seed)] = calibrated(name, seed)
        return cache[(name, seed)]

    return get
