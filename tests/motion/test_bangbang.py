"""Bang-bang profiles: hand-computed 1D cases, the synchronised 2D trajectory and its limits."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from sslcombo.errors import InputError
from sslcombo.motion.bangbang import (
    Trajectory1D, Trajectory2D, sample_positions, state_after, time_1d, time_to_reach, time_to_reach_below,
    vmax_for_duration,
)


@pytest.mark.parametrize(
    "s, v0, vmax, acc, brake, expected",
    [
        (1.0, 0.0, 2.0, 1.0, 1.0, 2.0),  # triangle: peak 1 m/s at t = 1 s
        (4.0, 0.0, 1.0, 1.0, 1.0, 5.0),  # trapezoid: 1 s up, 3 s cruise, 1 s down
        (3.0, 0.0, 10.0, 2.0, 1.0, 3.0),  # asymmetric: peak 2 m/s, 1 s up, 2 s down
        (-3.0, 0.0, 10.0, 2.0, 1.0, 3.0),  # mirrored
        (1.0, -1.0, 10.0, 1.0, 1.0, 1.0 + 2.0 * math.sqrt(1.5)),  # moving away: stop (1 s, 0.5 m back), then 1.5 m
        (0.2, 1.0, 10.0, 1.0, 1.0, 1.0 + 2.0 * math.sqrt(0.3)),  # overshoot: stops at 0.5, comes back 0.3 m
        (0.5, 1.0, 10.0, 1.0, 1.0, 1.0),  # brakes exactly onto the target
        (10.0, 3.0, 1.0, 1.0, 2.0, 9.25),  # over-speed: brake 3->1 (1 s, 2 m), cruise 7.75 m, brake 0.5 s
        (0.0, 0.0, 1.0, 1.0, 1.0, 0.0),  # already there
        (0.0, 2.0, 10.0, 1.0, 2.0, 1.0 + math.sqrt(3.0)),  # at target, moving: stop (1 s, 1 m), back 1 m: peak sqrt(4/3), 1.5 peak s
    ],
)
def test_1d_hand_computed(s, v0, vmax, acc, brake, expected):
    assert time_1d(s, v0, vmax, acc, brake) == pytest.approx(expected, abs=1e-12)
    traj = Trajectory1D.plan(0.0, v0, s, vmax, acc, brake)
    assert traj.duration == pytest.approx(expected, abs=1e-12)
    p, v = traj.state_at(traj.duration)
    assert p == pytest.approx(s, abs=1e-9)
    assert v == pytest.approx(0.0, abs=1e-9)


def test_1d_vectorised_matches_scalar():
    rng = np.random.default_rng(3)
    s = rng.uniform(-5, 5, 200)
    v0 = rng.uniform(-4, 4, 200)
    t = time_1d(s, v0, 2.0, 3.0, 5.0)
    for i in range(0, 200, 17):
        assert t[i] == Trajectory1D.plan(0.0, v0[i], s[i], 2.0, 3.0, 5.0).duration


def test_rest_to_rest_2d_equals_straight_line():
    # from rest the split by alpha = atan2(dy, dx) reproduces the straight-line 1D profile
    targets = np.array([[3.0, 4.0], [-1.0, 0.5], [0.0, 2.0], [2.0, 0.0]])
    t = time_to_reach(np.zeros(2), np.zeros(2), targets, 2.0, 3.0, 5.0)
    straight = time_1d(np.hypot(targets[:, 0], targets[:, 1]), 0.0, 2.0, 3.0, 5.0)
    np.testing.assert_allclose(t, straight, rtol=1e-7)


def test_time_to_reach_broadcasts_over_robots():
    targets = np.array([[1.0, 1.0], [2.0, -1.0], [0.0, 0.0]])
    p0 = np.array([[0.0, 0.0], [1.0, 2.0]])[:, None, :]
    v0 = np.array([[1.0, 0.0], [0.0, -1.0]])[:, None, :]
    t = time_to_reach(p0, v0, targets, 2.0, 3.0, 5.0)
    assert t.shape == (2, 3)
    for i in range(2):
        for j in range(3):
            tr = Trajectory2D.plan(p0[i, 0], v0[i, 0], targets[j], 2.0, 3.0, 5.0)
            assert t[i, j] == tr.duration


@pytest.mark.parametrize("speed_sd,random_limits", [(0.0, False), (1.0, False), (3.0, True), (1.5, True)])
def test_time_to_reach_below_is_exact_or_provably_above_its_limit(speed_sd, random_limits):
    """Bit for bit time_to_reach, or inf only where the time is above the limit; and it prunes."""
    rng = np.random.default_rng(int(10 * speed_sd) + random_limits)
    for _ in range(4):
        p0, v0 = rng.uniform(-3, 3, 2), rng.normal(0.0, speed_sd, 2)
        lim = tuple(rng.uniform([1, 1, 1], [4, 6, 3])) if random_limits else (3.0, 3.0, 5.0)
        targets = np.concatenate([rng.uniform(-6, 6, (1500, 2)), p0 + rng.normal(0, 0.02, (20, 2)), p0[None]])
        t = time_to_reach(p0, v0, targets, *lim)
        limits = t * rng.uniform(0.3, 1.7, t.size)
        limits[::7] = t[::7]  # a limit equal to the time: never skipped
        limits[::11] = np.inf
        got = time_to_reach_below(p0, v0, targets, limits, *lim)
        kept = np.isfinite(got)
        assert np.array_equal(got[kept].view(np.int64), t[kept].view(np.int64))
        assert (t[~kept] > limits[~kept]).all() and kept[t <= limits].all()
        assert (~kept[limits < 0.8 * t]).mean() > 0.5  # the bound is tight enough to skip most of them


def test_time_to_reach_below_rejects_bad_limits():
    with pytest.raises(InputError, match="limits"):
        time_to_reach_below(np.zeros(2), np.zeros(2), np.ones((3, 2)), np.ones(2), 2.0, 3.0, 5.0)
    with pytest.raises(InputError, match="limits"):
        time_to_reach_below(np.zeros(2), np.zeros(2), np.ones((1, 2)), [np.nan], 2.0, 3.0, 5.0)
    with pytest.raises(InputError, match="slack"):
        time_to_reach_below(np.zeros(2), np.zeros(2), np.ones((1, 2)), [1.0], 2.0, 3.0, 5.0, slack=1.0)


@pytest.mark.parametrize("bad", [dict(vmax=0.0), dict(acc=-1.0), dict(brake=float("nan"))])
def test_bad_limits_raise(bad):
    kw = dict(vmax=2.0, acc=3.0, brake=5.0) | bad
    with pytest.raises(InputError, match=next(iter(bad))):
        time_to_reach(np.zeros(2), np.zeros(2), np.ones((1, 2)), **kw)


def test_bad_vectors_raise():
    with pytest.raises(InputError, match="targets"):
        time_to_reach(np.zeros(2), np.zeros(2), np.ones((3, 3)), 2.0, 3.0, 5.0)
    with pytest.raises(InputError, match="p0"):
        Trajectory2D.plan([np.nan, 0.0], [0, 0], [1, 1], 2.0, 3.0, 5.0)


coord = st.floats(-5.0, 5.0, allow_nan=False)
speed = st.floats(-3.5, 3.5, allow_nan=False)
limit = st.floats(0.3, 6.0, allow_nan=False)


@settings(max_examples=150, deadline=None)
@given(px=coord, py=coord, vx=speed, vy=speed, tx=coord, ty=coord, vmax=limit, acc=limit, brake=limit)
def test_2d_trajectory_ends_at_rest_and_respects_limits(px, py, vx, vy, tx, ty, vmax, acc, brake):
    traj = Trajectory2D.plan([px, py], [vx, vy], [tx, ty], vmax, acc, brake)
    T = traj.duration
    assert np.isfinite(T) and T >= 0
    pos, vel = traj.state_at(T)
    np.testing.assert_allclose(pos, [tx, ty], atol=1e-7)
    np.testing.assert_allclose(vel, [0.0, 0.0], atol=1e-7)
    # the start is the start
    pos0, vel0 = traj.state_at(0.0)
    np.testing.assert_allclose(pos0, [px, py], atol=1e-12)
    np.testing.assert_allclose(vel0, [vx, vy], atol=1e-12)
    # both axes finish together, unless one axis has next to nothing to do (under a nanometre:
    # the split's floor, tan(alpha) ~ 4e-18, then lets that axis finish early), or the fastest
    # split is where the later axis brakes exactly onto its target (a single braking segment)
    if min(max(abs(tx - px), abs(vx)), max(abs(ty - py), abs(vy))) > 1e-9:
        if abs(traj.x.duration - traj.y.duration) > 1e-6 * max(T, 1.0):
            late, d, v = (traj.x, tx - px, vx) if traj.x.duration > traj.y.duration else (traj.y, ty - py, vy)
            if T == pytest.approx(float(time_1d(d, v, vmax, acc, brake)), rel=1e-9):
                # the later axis alone, with the full limits, needs T: no split can be faster, and
                # the other axis (here one with almost nothing to do) may finish early
                pass
            else:
                assert d * v > 0 and late.duration == pytest.approx(2 * d / v, rel=1e-9), (traj.x, traj.y)
                assert late.durations[0] <= 1e-9 * T and late.durations[2] <= 1e-9 * T
    # limits along the trajectory
    c, s = math.cos(traj.alpha), math.sin(traj.alpha)
    ts = np.linspace(0.0, T, 400)
    _, v = traj.state_at(ts)
    a = traj.acceleration_at(ts)
    eps = 1e-9
    assert np.all(np.abs(v[:, 0]) <= max(abs(vx), vmax * c) + eps)
    assert np.all(np.abs(v[:, 1]) <= max(abs(vy), vmax * s) + eps)
    assert np.all(np.abs(a[:, 0]) <= max(acc, brake) * c + eps)
    assert np.all(np.abs(a[:, 1]) <= max(acc, brake) * s + eps)
    assert np.all(np.hypot(a[:, 0], a[:, 1]) <= max(acc, brake) + eps)
    # speeding up on an axis uses at most that axis' share of acc
    for k, share in ((0, c), (1, s)):
        up = (a[:, k] * v[:, k]) > 0
        assert np.all(np.abs(a[up, k]) <= acc * share + eps)
    if vx == 0.0 and vy == 0.0:
        assert np.all(np.hypot(v[:, 0], v[:, 1]) <= vmax + eps)
    # no faster than either axis alone with the full limits (an axis over the cap is forced to
    # brake harder with the full limits, so the bound holds only within the cap), and equal to
    # time_to_reach
    if abs(vx) <= vmax:
        assert T >= time_1d(tx - px, vx, vmax, acc, brake) - 1e-9
    if abs(vy) <= vmax:
        assert T >= time_1d(ty - py, vy, vmax, acc, brake) - 1e-9
    t_vec = time_to_reach(np.array([px, py]), np.array([vx, vy]), np.array([[tx, ty]]), vmax, acc, brake)
    assert t_vec.shape == (1,) and t_vec[0] == T


@settings(max_examples=100, deadline=None)
@given(s=coord, v0=speed, vmax=limit, acc=limit, brake=limit)
def test_1d_profile_is_consistent(s, v0, vmax, acc, brake):
    traj = Trajectory1D.plan(0.0, v0, s, vmax, acc, brake)
    p, v = traj.state_at(traj.duration)
    assert p == pytest.approx(s, abs=1e-8) and v == pytest.approx(0.0, abs=1e-8)
    ts = np.linspace(0, traj.duration, 300)
    _, vv = traj.state_at(ts)
    assert np.all(np.abs(vv) <= max(abs(v0), vmax) + 1e-9)
    # more generous limits never make it slower (not so when over the cap: a harder brake is forced)
    if abs(v0) <= vmax:
        assert time_1d(s, v0, vmax * 1.5, acc * 1.5, brake * 1.5) <= traj.duration + 1e-12


def test_fast_entry_points_match_the_trajectory():
    p0, v0, p1 = np.array([0.5, -1.0]), np.array([1.2, 0.7]), np.array([-1.0, 2.0])
    traj = Trajectory2D.plan(p0, v0, p1, 2.0, 3.0, 5.0)
    ts = np.linspace(0.0, traj.duration + 0.5, 23)
    pos, vel = traj.state_at(ts)
    np.testing.assert_allclose(sample_positions(p0, v0, p1, 2.0, 3.0, 5.0, ts), pos, atol=1e-12)
    for k in (0, 5, 11, 22):
        p, v = state_after(p0, v0, p1, 2.0, 3.0, 5.0, ts[k])
        np.testing.assert_allclose(p, pos[k], atol=1e-12)
        np.testing.assert_allclose(v, vel[k], atol=1e-12)


@pytest.mark.parametrize("duration", [3.0, 5.0, 12.0])
def test_vmax_for_duration_slows_to_the_wanted_time(duration):
    p0, v0, p1 = np.array([0.0, 0.0]), np.array([0.3, 0.0]), np.array([3.0, 1.0])
    t_min = Trajectory2D.plan(p0, v0, p1, 2.0, 3.0, 5.0).duration
    assert t_min < duration
    vm = vmax_for_duration(p0, v0, p1, 2.0, 3.0, 5.0, duration)
    assert vm < 2.0
    assert Trajectory2D.plan(p0, v0, p1, vm, 3.0, 5.0).duration == pytest.approx(duration, rel=1e-6)
    # asking for less than the minimum time gives the full cap
    assert vmax_for_duration(p0, v0, p1, 2.0, 3.0, 5.0, 0.5 * t_min) == 2.0
