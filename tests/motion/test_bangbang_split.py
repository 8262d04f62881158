"""The 2D split: the fastest one against a dense scan, the dips it rests on, and the many-target kernel.

``motion.bangbang`` used to take the first crossing of t_x = t_y a bracketing search found; with
an axis over its scaled speed cap there can be three, and the first was up to 0.12 s (modern
limits, under the cap) or 10 s (over the cap) slower than the best split. These tests hold the
new search to a brute-force scan over the split angle, and the vectorised kernel to the scalar
path bit for bit.
"""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sslcombo.motion import _kernels
from sslcombo.motion.bangbang import Trajectory2D, time_1d, time_to_reach


def scan_best(p, v, target, vmax, acc, brake, n=20001):
    """min over a dense grid of split angles of max(t_x, t_y): the brute-force truth."""
    d = np.asarray(target, float) - np.asarray(p, float)
    a = np.concatenate([np.linspace(0.0, 0.5 * math.pi, n)[1:-1],  # uniform in the angle ...
                        np.arctan(np.exp(np.linspace(-40.0, 40.0, n)))])  # ... and in log(tan)
    a = a[(a > 0) & (a < 0.5 * math.pi)]
    c, s = np.cos(a), np.sin(a)
    tx = time_1d(d[0], v[0], vmax * c, acc * c, brake * c)
    ty = time_1d(d[1], v[1], vmax * s, acc * s, brake * s)
    return float(np.min(np.maximum(tx, ty)))


def check_not_slower(p, v, target, vmax, acc, brake):
    T = Trajectory2D.plan(p, v, target, vmax, acc, brake).duration
    best = scan_best(p, v, target, vmax, acc, brake)
    assert T <= best * (1 + 1e-9) + 1e-12, (T, best)
    return T, best


def test_the_documented_case_gets_the_best_split():
    # docs/dominant-region.md (inputs rounded there): the old search returned 3.014 s here
    T, best = check_not_slower([2.92, 2.62], [-0.08, -2.62], [-3.23, -1.17], 3.0, 3.0, 5.0)
    assert T == pytest.approx(2.8931, abs=1e-4)
    assert best - T < 1e-3  # the scan, 20 001 angles, comes close but not below


coord = st.floats(-5.0, 5.0, allow_nan=False)
limit = st.floats(0.3, 6.0, allow_nan=False)


@settings(max_examples=120, deadline=None)
@given(px=coord, py=coord, speed=st.floats(0.0, 1.0), heading=st.floats(0.0, 2 * math.pi), tx=coord, ty=coord)
def test_never_slower_than_a_dense_scan_modern_limits(px, py, speed, heading, tx, ty):
    v = 3.0 * speed * np.array([math.cos(heading), math.sin(heading)])  # |v| <= vmax
    check_not_slower([px, py], v, [tx, ty], 3.0, 3.0, 5.0)


@settings(max_examples=120, deadline=None)
@given(px=coord, py=coord, vx=st.floats(-6.0, 6.0), vy=st.floats(-6.0, 6.0), tx=coord, ty=coord,
       vmax=limit, acc=limit, brake=limit)
def test_never_slower_than_a_dense_scan_any_limits(px, py, vx, vy, tx, ty, vmax, acc, brake):
    check_not_slower([px, py], [vx, vy], [tx, ty], vmax, acc, brake)


def test_random_batch_never_slower_than_the_scan():
    rng = np.random.default_rng(11)
    worst = 0.0
    for _ in range(150):
        vmax, acc, brake = rng.uniform(0.3, 6.0, 3)
        p, t = rng.uniform(-4.5, 4.5, (2, 2))
        v = rng.uniform(-6, 6, 2)
        T, best = check_not_slower(p, v, t, vmax, acc, brake)
        worst = max(worst, T - best)
    assert worst <= 1e-8


@settings(max_examples=200, deadline=None)
# subnormal distances and speeds (5e-324 m) leave ~1 bit of precision, so T(z) jitters by rounding
@given(
    s=st.floats(-5.0, 5.0, allow_subnormal=False),
    v0=st.floats(-6.0, 6.0, allow_subnormal=False),
    vmax=limit,
    acc=limit,
    brake=limit,
)
def test_axis_time_rises_with_smaller_share_except_in_its_dip(s, v0, vmax, acc, brake):
    """The search's premise: T(z) (share 1/z) never falls with z outside [z_m, z*] (the dip)."""
    z = np.exp(np.linspace(0.0, 8.0, 3000))
    T = time_1d(s, v0, vmax / z, acc / z, brake / z)
    falls = np.diff(T) < -1e-9 * T[1:]
    zm, zs, bound = _kernels._dip(s, v0, vmax, brake)
    if bound < math.inf:
        # in the dip's region (z >= z_m) the axis never beats braking exactly onto its target
        assert np.all(T[z >= zm] >= bound * (1 - 1e-9))
        zz = zs * (1 - 1e-12)  # and gets there at z* (checked for shares down to 1e-9)
        # to rounding: the axis's limits are ~1/z* of the inputs, so the time carries ~eps * z* of
        # relative error (hypothesis found 1e-8 at z* = 2e8: s=1, v0=1e-4, vmax=acc=brake=1)
        # and 1.02e-9 at z* = 2.6e5 (s=1, v0=2^-8, vmax=0.5, acc=1, brake=2): a floor of 1e-8
        rel = max(1e-8, 8 * np.finfo(float).eps * zs)
        assert zs > 1e9 or time_1d(s, v0, vmax / zz, acc / zz, brake / zz) == pytest.approx(bound, rel=rel)
    if falls.any():
        assert bound < math.inf, "the time falls outside any dip"
        lo, hi = z[:-1][falls].min(), z[1:][falls].max()
        assert lo >= zm * (1 - 3e-3) and hi <= zs * (1 + 3e-3)  # one grid step of slack


def _many(seed, n_robots, n_targets, over_cap):
    rng = np.random.default_rng(seed)
    P = rng.uniform(-6, 6, (n_robots, 2))
    V = rng.normal(0, 2.5 if over_cap else 1.0, (n_robots, 2))
    T = rng.uniform(-6, 6, (n_targets, 2))
    T[:5] = P[0] + rng.normal(0, 1e-4, (5, 2))  # tiny moves
    T[5:10, 0] = P[0, 0]  # axis-aligned moves
    T[10] = P[0]
    return P, V, T


@pytest.mark.parametrize("over_cap", [False, True])
def test_many_target_kernel_equals_the_scalar_path_bit_for_bit(over_cap):
    P, V, T = _many(3, 4, 700, over_cap)
    V[1] = 0.0
    V[2, 0] = 0.0
    out = time_to_reach(P[:, None, :], V[:, None, :], T, 2.0, 3.0, 5.0)
    assert out.shape == (4, 700)
    ones = np.ones(T.shape[0])
    for k in range(4):
        ref = np.empty(T.shape[0])
        d = T - P[k]
        _kernels.times_scalar_flat(d[:, 0].copy(), d[:, 1].copy(), ones * V[k, 0], ones * V[k, 1], ones * 2.0,
                                   ones * 3.0, ones * 5.0, ref)
        np.testing.assert_array_equal(out[k], ref)
        # one target at a time (the scalar branch of the kernel) and the trajectory
        np.testing.assert_array_equal(time_to_reach(P[k], V[k], T[:7], 2.0, 3.0, 5.0), ref[:7])
        for i in (0, 4, 10, 11, 399, 699):
            assert Trajectory2D.plan(P[k], V[k], T[i], 2.0, 3.0, 5.0).duration == ref[i]
    # element-wise shapes (limits per element) go through the flat kernel: the same numbers
    flat = time_to_reach(np.repeat(P[:, None, :], 700, 1), np.repeat(V[:, None, :], 700, 1), T, np.full((4, 700), 2.0),
                         3.0, 5.0)
    np.testing.assert_array_equal(flat, out)


def test_kernel_is_fast_enough_to_matter():
    """Not a benchmark: the vectorised kernel must beat one-target-at-a-time by a clear factor."""
    import time

    P, V, T = _many(5, 3, 6000, False)
    time_to_reach(P[:, None, :], V[:, None, :], T[:100], 3.0, 3.0, 5.0)
    d = np.ascontiguousarray(T - P[0])
    ones = np.ones(T.shape[0])
    ref = np.empty(T.shape[0])
    args = (d[:, 0].copy(), d[:, 1].copy(), ones * V[0, 0], ones * V[0, 1], ones * 3.0, ones * 3.0, ones * 5.0)
    _kernels.times_scalar_flat(*(a[:10] for a in args), ref[:10])

    def best(fn):
        out = []
        for _ in range(5):
            t0 = time.process_time()
            fn()
            out.append(time.process_time() - t0)
        return min(out)

    t_vec = best(lambda: time_to_reach(P[:1, None, :], V[:1, None, :], T, 3.0, 3.0, 5.0))
    t_sca = best(lambda: _kernels.times_scalar_flat(*args, ref))
    assert t_vec < t_sca / 1.5, (t_vec, t_sca)
