"""The skills' fast paths (issue 17) against the numpy code they replaced, kept here verbatim.

Float rewrites of the same operations are bit for bit; the compiled open intervals round the
angles as libm does (numpy's vectorised atan2/asin/hypot may differ in the last bit)."""

import math

import numpy as np

from sslcombo.stp.skills.shot_target import open_intervals


def _open_intervals_numpy(origin, left_post, right_post, obstacles, obstacle_radius):
    o, lp, rp = (np.asarray(p, dtype=float) for p in (origin, left_post, right_post))
    obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    centre = 0.5 * (lp + rp)
    ref = math.atan2(centre[1] - o[1], centre[0] - o[0])

    def rel(p):
        return np.remainder(np.arctan2(p[..., 1] - o[1], p[..., 0] - o[0]) - ref + np.pi, 2 * np.pi) - np.pi

    a_r, a_l = float(rel(rp)), float(rel(lp))
    lo_g, hi_g = min(a_r, a_l), max(a_r, a_l)
    if hi_g - lo_g <= 0.0:
        return np.zeros((0, 2))
    rvec = obs - o
    dist = np.hypot(rvec[:, 0], rvec[:, 1])
    goal_dist = float(np.hypot(*(centre - o)))
    near = dist < goal_dist + obstacle_radius
    half = np.arcsin(np.clip(obstacle_radius / np.maximum(dist, 1e-9), 0.0, 1.0))
    ang = rel(obs)
    keep = near & (np.abs(ang) < np.pi / 2 + half)
    starts = np.clip(ang[keep] - half[keep], lo_g, hi_g)
    ends = np.clip(ang[keep] + half[keep], lo_g, hi_g)
    order = np.argsort(starts, kind="stable")
    starts, ends = starts[order], ends[order]
    reach = np.maximum.accumulate(ends) if ends.size else ends
    gap_lo = np.concatenate([[lo_g], reach])
    gap_hi = np.concatenate([starts, [hi_g]])
    ok = gap_hi - gap_lo > 1e-12
    out = np.stack([gap_lo[ok], gap_hi[ok]], axis=1) + ref
    widths = out[:, 1] - out[:, 0]
    return out[np.argsort(-widths, kind="stable")]


def test_open_intervals_agree_with_the_numpy_sweep():
    rng = np.random.default_rng(17)
    left, right = np.array([6.0, 0.5]), np.array([6.0, -0.5])
    for _ in range(3000):
        o = rng.uniform([-6.0, -4.5], [6.5, 4.5])
        m = int(rng.integers(0, 12))
        obs = rng.uniform([-6.0, -4.5], [6.5, 4.5], (m, 2))
        if m and rng.random() < 0.5:  # crowd the mouth: overlapping and duplicated shadows
            obs = np.vstack([obs, obs[:1], rng.normal([5.7, 0.0], 0.3, (3, 2))])
        r = float(rng.choice([0.0, 0.1115, 0.3]))
        got, want = open_intervals(o, left, right, obs, r), _open_intervals_numpy(o, left, right, obs, r)
        assert got.shape == want.shape and np.allclose(got, want, rtol=0.0, atol=1e-12), (o, obs, r)


def test_trajectory_1d_state_at_one_equals_state_at():
    from sslcombo.motion.bangbang import Trajectory1D

    rng = np.random.default_rng(4)
    for _ in range(2000):
        tr = Trajectory1D.plan(float(rng.normal()), float(rng.normal(0, 3)), float(rng.normal(0, 4)),
                               float(rng.uniform(0.5, 10)), float(rng.uniform(0.5, 30)), float(rng.uniform(0.5, 30)))
        for t in (0.0, float(rng.uniform(0, tr.duration + 1.0)), tr.duration, tr.duration + 2.0):
            p, v = tr.state_at(t)
            assert tr.state_at_one(t) == (float(p), float(v))
