"""The ball tracker's least-squares fit of a kick, as one compiled kernel (numba, cached on disk).

``fit_kick`` takes the detections since a kick and returns the best two-phase fit along the
kick line: the line's direction from a straight-line fit of both axes against time (or the
filter's velocity with fewer than three detections), then for each candidate switch time
``tau_s`` (11 evenly spaced from the first detection to the newest, plus "still sliding" at the
newest, or only the latter below five detections) the weighted least squares of
``s(tau) = s0 + v tau - a (min(tau, tau_s)^2 / 2 + tau_s max(tau - tau_s, 0))`` (plus the
rolling part ``acc_roll max(tau - tau_s, 0)^2 / 2`` moved to the data side) with a Gaussian
prior on ``a``; the candidate with the least residual wins. The model and its weighting are
``BallTracker._fit_kick``'s (which documents them); this is the arithmetic, in a loop over the
few dozen detections instead of numpy's einsum and batched solve, whose per-call costs made
one fit take about as long as the rest of an AI frame. The normal equations (3 x 3) are solved
by Gaussian elimination with partial pivoting, as LAPACK's; the sums run in detection order
(numpy's pairwise sums and BLAS's fused multiply-adds round differently in the last bits).
"""

from __future__ import annotations

import math

import numba
import numpy as np

N_CANDIDATES = 12  #: switch-time candidates of a fit of five detections or more


@numba.njit(cache=True)
def _solve3(m, r, out) -> bool:
    """Solve the 3 x 3 system ``m x = r`` into ``out`` (m, r overwritten); False if singular."""
    for col in range(3):
        piv = col
        for i in range(col + 1, 3):
            if abs(m[i, col]) > abs(m[piv, col]):
                piv = i
        if m[piv, col] == 0.0:
            return False
        if piv != col:
            for j in range(3):
                m[col, j], m[piv, j] = m[piv, j], m[col, j]
            r[col], r[piv] = r[piv], r[col]
        for i in range(col + 1, 3):
            f = m[i, col] / m[col, col]
            for j in range(col, 3):
                m[i, j] -= f * m[col, j]
            r[i] -= f * r[col]
    for i in range(2, -1, -1):
        acc = r[i]
        for j in range(i + 1, 3):
            acc -= m[i, j] * out[j]
        out[i] = acc / m[i, i]
    return True


@numba.njit(cache=True)
def fit_kick(pts, kicked_at, fvx, fvy, acc_roll, acc_slide, prior, sig2):
    """The kick fit of the detections ``pts`` (n, 3) = (t [s], x, y [m]) since the kick at ``kicked_at``.

    ``fvx``, ``fvy`` [m/s]: the filter's velocity (the direction with fewer than three points);
    ``prior`` [s^4/m^2] the inverse variance of the deceleration around ``acc_slide``; ``sig2``
    [m^2] the detections' variance. Returns (status, s0, v, acc, tau_s, last, n_after, rx, ry, dx,
    dy, c): status 0 a fit, 1 no direction (end the fit), 2 singular equations (keep the mean);
    the fit ``s0`` [m], ``v`` [m/s], ``acc`` [m/s^2] of the winning switch time ``tau_s`` [s]
    after the kick (``last`` 1 when it is the newest detection: still sliding), ``n_after``
    detections after it; the line from ``(rx, ry)`` (the first detection) along unit ``(dx, dy)``
    and the mean offset ``c`` [m] across it (to the left).
    """
    n = pts.shape[0]
    tau = np.empty(n)
    for i in range(n):
        tau[i] = pts[i, 0] - kicked_at
    if n >= 3:
        tm = 0.0
        xm = 0.0
        ym = 0.0
        for i in range(n):
            tm += tau[i]
            xm += pts[i, 1]
            ym += pts[i, 2]
        tm /= n
        xm /= n
        ym /= n
        sx = 0.0
        sy = 0.0
        tt = 0.0
        for i in range(n):
            tc = tau[i] - tm
            sx += tc * (pts[i, 1] - xm)
            sy += tc * (pts[i, 2] - ym)
            tt += tc * tc
        den = max(tt, 1e-12)
        slx, sly = sx / den, sy / den
    else:
        slx, sly = fvx, fvy
    sp = math.hypot(slx, sly)
    if sp < 1e-6:
        return 1, 0.0, 0.0, 0.0, 0.0, 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0
    dx, dy = slx / sp, sly / sp
    rx, ry = pts[0, 1], pts[0, 2]
    s = np.empty(n)
    c = 0.0
    for i in range(n):
        ex, ey = pts[i, 1] - rx, pts[i, 2] - ry
        s[i] = ex * dx + ey * dy
        c += ey * dx - ex * dy
    c /= n
    t_last = tau[n - 1]
    if n >= 5:
        k_n = N_CANDIDATES
        cands = np.empty(k_n)
        lo = max(tau[0], 0.0)
        step = (t_last - lo) / (k_n - 1)
        for k in range(k_n - 1):
            cands[k] = lo + k * step
        cands[k_n - 1] = t_last
    else:
        k_n = 1
        cands = np.empty(1)
        cands[0] = t_last
    m = np.empty((3, 3))
    r = np.empty(3)
    sol = np.empty(3)
    best_res = math.inf
    best_k = -1
    b0 = 0.0
    b1 = 0.0
    b2 = 0.0
    for k in range(k_n):
        ts = cands[k]
        for i in range(3):
            r[i] = 0.0
            for j in range(3):
                m[i, j] = 0.0
        for i in range(n):
            after = max(tau[i] - ts, 0.0)
            slide = min(tau[i], ts)
            a2 = -(0.5 * slide * slide + ts * after)
            rhs = s[i] + 0.5 * acc_roll * after * after
            a1 = tau[i]
            m[0, 0] += 1.0
            m[0, 1] += a1
            m[0, 2] += a2
            m[1, 1] += a1 * a1
            m[1, 2] += a1 * a2
            m[2, 2] += a2 * a2
            r[0] += rhs
            r[1] += a1 * rhs
            r[2] += a2 * rhs
        for i in range(3):
            r[i] /= sig2
            for j in range(i, 3):
                m[i, j] /= sig2
        m[1, 0] = m[0, 1]
        m[2, 0] = m[0, 2]
        m[2, 1] = m[1, 2]
        m[2, 2] += prior
        r[2] += prior * acc_slide
        if not _solve3(m, r, sol):
            return 2, 0.0, 0.0, 0.0, 0.0, 0, 0, 0.0, 0.0, 0.0, 0.0, 0.0
        res = 0.0
        for i in range(n):
            after = max(tau[i] - ts, 0.0)
            slide = min(tau[i], ts)
            e = sol[0] + sol[1] * tau[i] - sol[2] * (0.5 * slide * slide + ts * after) \
                - (s[i] + 0.5 * acc_roll * after * after)
            res += e * e
        res = res / sig2 + prior * (sol[2] - acc_slide) ** 2
        if res < best_res or best_k < 0:
            best_res, best_k = res, k
            b0, b1, b2 = sol[0], sol[1], sol[2]
    tau_s = cands[best_k]
    n_after = 0
    for i in range(n):
        if tau[i] > tau_s:
            n_after += 1
    return (0, b0, b1, b2, tau_s, 1 if best_k == k_n - 1 else 0, n_after, rx, ry, dx, dy, c)
