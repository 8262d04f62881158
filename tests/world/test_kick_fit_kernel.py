"""The compiled kick fit (``world.kick_fit``) agrees with the numpy least squares it replaced."""

import numpy as np
import pytest

from sslcombo.world.kick_fit import fit_kick


def _fit_numpy(pts, kicked_at, fv, ar, a0, prior, sig2):
    """The numpy code of ``BallTracker._fit_kick`` before issue 17 (einsum + batched solve)."""
    arr = np.asarray(pts)
    tau = arr[:, 0] - kicked_at
    xy = arr[:, 1:]
    if len(pts) >= 3:
        tc = tau - tau.mean()
        slope = (tc @ (xy - xy.mean(axis=0))) / max(float(tc @ tc), 1e-12)
    else:
        slope = np.array(fv)
    sp = float(np.hypot(*slope))
    d = slope / sp
    nrm = np.array([-d[1], d[0]])
    ref = xy[0]
    s_i = (xy - ref) @ d
    c = float(np.mean((xy - ref) @ nrm))
    t_last = float(tau[-1])
    cands = np.append(np.linspace(max(float(tau[0]), 0.0), t_last, 12)[:-1], t_last) if len(pts) >= 5 \
        else np.array([t_last])
    ts = cands[:, None]
    after = np.maximum(tau[None, :] - ts, 0.0)
    slide = np.minimum(tau[None, :], ts)
    A = np.stack([np.ones_like(after), np.broadcast_to(tau, after.shape), -(0.5 * slide * slide + ts * after)], axis=2)
    rhs = s_i[None, :] + 0.5 * ar * after * after
    M = np.einsum("kni,knj->kij", A, A) / sig2
    M[:, 2, 2] += prior
    r = np.einsum("kni,kn->ki", A, rhs) / sig2
    r[:, 2] += prior * a0
    sol = np.linalg.solve(M, r[..., None])[..., 0]
    res = np.sum((np.einsum("kni,ki->kn", A, sol) - rhs) ** 2, axis=1) / sig2 + prior * (sol[:, 2] - a0) ** 2
    k = int(np.argmin(res))
    return k, len(cands), sol[k], float(cands[k]), int(np.sum(tau > cands[k])), ref, d, c, res


def test_kernel_matches_the_numpy_fit():
    rng = np.random.default_rng(11)
    ar, a0, prior, sig2 = 0.35, 3.6, 1.0, 0.003 ** 2
    checked = 0
    for _ in range(400):
        n = int(rng.integers(2, 41))
        v0, acc, t_sw = rng.uniform(1.0, 6.5), rng.uniform(2.0, 5.0), rng.uniform(0.05, 1.0)
        heading = rng.uniform(-np.pi, np.pi)
        t_k = rng.uniform(0, 10)
        t = t_k + 0.01 + np.arange(n) / 60.0
        tau = t - t_k
        s = np.where(tau < t_sw, v0 * tau - 0.5 * acc * tau ** 2,
                     v0 * t_sw - 0.5 * acc * t_sw ** 2 + (v0 - acc * t_sw) * (tau - t_sw) - 0.5 * ar * (tau - t_sw) ** 2)
        x0 = rng.uniform(-4, 4, 2)
        xy = x0 + s[:, None] * np.array([np.cos(heading), np.sin(heading)]) + rng.normal(0, 0.003, (n, 2))
        pts = np.column_stack([t, xy])
        fv = (v0 * np.cos(heading), v0 * np.sin(heading))
        status, s0, v, a, tau_s, last, n_after, rx, ry, dx, dy, c = fit_kick(pts, t_k, fv[0], fv[1], ar, a0, prior, sig2)
        assert status == 0
        k, kn, sol, ts_ref, na_ref, ref, d, c_ref, res = _fit_numpy(pts, t_k, fv, ar, a0, prior, sig2)
        assert (rx, ry) == (ref[0], ref[1])
        assert (dx, dy) == pytest.approx(tuple(d), abs=1e-12) and c == pytest.approx(c_ref, abs=1e-12)
        if kn > 1 and np.sort(res)[1] - res.min() < 1e-9 * max(1.0, abs(res.min())):
            continue  # a near tie: either candidate is the fit
        assert tau_s == ts_ref and n_after == na_ref and bool(last) == (k == kn - 1)
        assert (s0, v, a) == pytest.approx(tuple(sol), rel=1e-9, abs=1e-9)
        checked += 1
    assert checked > 300


def test_no_direction_and_two_points():
    pts = np.array([[1.0, 0.5, 0.5], [1.0, 0.5, 0.5], [1.0, 0.5, 0.5]])
    assert fit_kick(pts, 0.9, 0.0, 0.0, 0.35, 3.6, 1.0, 1e-5)[0] == 1
    pts = np.array([[1.0, 0.0, 0.0], [1.02, 0.06, 0.0]])
    status, s0, v, a, tau_s, last, *_ = fit_kick(pts, 0.99, 3.0, 0.0, 0.35, 3.6, 1.0, 1e-5)
    assert status == 0 and last == 1 and v > 0
