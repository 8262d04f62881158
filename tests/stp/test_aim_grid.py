"""The redirect aim's bracketing grid is ``np.linspace(0, hi, 65)`` bit for bit (built without it for speed)."""

import numpy as np

from sslcombo.stp.skills import aim


def test_grid_equals_linspace():
    rng = np.random.default_rng(3)
    for hi in np.concatenate([rng.uniform(1.0, 60.0, 20000), rng.uniform(1.0, 1.001, 2000), [1.0, 3.0, 64.0]]):
        assert np.array_equal(aim._bracket_grid(hi), np.linspace(0.0, hi, 65)), hi
