"""The bang-bang dominant region's branch-and-bound: bit for bit the full evaluation, bounds below."""

import numpy as np
import pytest

from sslcombo.analysis import _kernels
from sslcombo.analysis.arrival import RobotMotion
from sslcombo.analysis.dominant_region import bangbang_map_full, dominant_region_map, robot_arrays
from sslcombo.geometry.field import load_field
from sslcombo.motion.bangbang import time_to_reach
from sslcombo.profiles import load_robot_profile

FIELD = load_field("div-a")


def _teams(rng, n, speed_sd, random_limits):
    prof = load_robot_profile("modern")

    def one():
        pos = rng.uniform([-6, -4.5], [6, 4.5])
        vel = rng.normal(0.0, speed_sd, 2)
        if random_limits:
            return RobotMotion(pos, vel, rng.uniform(1, 4), rng.uniform(1, 6), rng.uniform(1, 3))
        return RobotMotion.from_profile(pos, vel, prof)
    return [one() for _ in range(n)], [one() for _ in range(n)]


@pytest.mark.parametrize("seed,speed_sd,random_limits", [(0, 1.0, False), (1, 3.0, False), (2, 0.0, False),
                                                         (3, 1.5, True)])
@pytest.mark.parametrize("dtype", [np.float64, np.float32])
def test_map_is_bit_identical_to_every_robot_at_every_cell(seed, speed_sd, random_limits, dtype):
    rng = np.random.default_rng(seed)
    ours, theirs = _teams(rng, 11, speed_sd, random_limits)
    m = dominant_region_map(FIELD, ours, theirs, 0.1, "bang-bang", dtype=dtype)
    ref = bangbang_map_full(m.xs, m.ys, ours, theirs, dtype)
    for got, want in zip((m.time, m.margin, m.winner, m.ours), ref):
        assert got.dtype == want.dtype
        np.testing.assert_array_equal(got, want)


def test_ties_go_to_the_first_robot_of_the_list():
    """Copies of one robot tie everywhere: the winner is the first copy, as in list order."""
    rng = np.random.default_rng(4)
    ours, theirs = _teams(rng, 3, 1.0, False)
    ours = [ours[1], ours[0], ours[1], ours[0]]  # 0 and 2 tie, 1 and 3 tie
    theirs = theirs + [theirs[0]]
    for dtype in (np.float64, np.float32):
        m = dominant_region_map(FIELD, ours, theirs, 0.2, "bang-bang", dtype=dtype)
        ref = bangbang_map_full(m.xs, m.ys, ours, theirs, dtype)
        np.testing.assert_array_equal(m.winner, ref[2])
        assert set(np.unique(m.winner[m.ours])) <= {0, 1}


def test_lower_bound_is_below_the_time():
    rng = np.random.default_rng(7)
    for sd, random_limits in ((1.0, False), (3.0, True)):
        ours, _ = _teams(rng, 8, sd, random_limits)
        pts = rng.uniform([-6, -4.5], [6, 4.5], (4000, 2))
        P, V, A, B, VM = robot_arrays(ours, np.float64, "bang-bang")
        lb = np.empty((len(ours), len(pts)))
        _kernels.bangbang_lower(np.ascontiguousarray(pts[:, 0]), np.ascontiguousarray(pts[:, 1]), P, V, A, B, VM, lb)
        t = np.array([time_to_reach(r.pos, r.vel, pts, r.vmax, r.acc, r.brake) for r in ours])
        assert (lb <= t * (1 + 1e-9)).all()
        assert np.median(lb / t) > 0.6  # and tight enough to prune (0.69 to 0.88 here)
