"""Compiled (numba) kernels of the three arrival-time models, for grids and point batches.

The maths is the one of ``sslcombo.analysis.arrival`` (the numpy reference; tested equal).
``bang-bang`` is not here: its times always come from ``sslcombo.motion.bangbang.time_to_reach``
(see ``dominant_region``), so that the analysis and the trajectory generator agree by
construction -- a numba function cached here that called into another module would keep stale
code when that module changes (numba's cache only watches the caller's file). The kernels are
generic over float32/float64: every constant comes from the array ``C`` of the working dtype
(``consts(dtype)``), so that float32 arithmetic stays float32 and vectorises.

Layout for speed: the grid is processed one row at a time; for each robot a whole row is
computed in a tight loop that LLVM vectorises (branches written as selects), and the running
minimum per team is kept in row buffers that stay in cache. ``error_model="numpy"`` matters:
with Python's zero-division checks LLVM does not vectorise the divisions.

The ball-aware pass test's kernels are here too (``worst_margins``, ``bangbang_bounds``; see
their docstrings): they call the row kernels, and numba's cache only notices changes to the
file of the cached function itself, so kernels that call each other must live in one file.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np


#: fast-math flags without nnan/ninf: infinities are used (empty teams, unreachable points)
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}

MODEL_CODES = {"paper": 0, "reachable-disc": 1}  # bang-bang: motion.bangbang.time_to_reach

# indices into the constants array
_Z, _H, _ONE, _TWO, _THREE, _INF, _TINY, _TOL, _K8, _K9, _Q, _FOUR, _K12 = range(13)
_NC = 13


def consts(dtype) -> np.ndarray:
    """The constants array ``C`` in ``dtype`` (float32 or float64)."""
    dt = np.dtype(dtype)
    eps = float(np.finfo(dt).eps)
    c = np.zeros(_NC, dtype=dt)
    c[_Z] = 0.0
    c[_H] = 0.5
    c[_ONE] = 1.0
    c[_TWO] = 2.0
    c[_THREE] = 3.0
    c[_INF] = np.inf
    c[_TINY] = float(np.finfo(dt).tiny) * 16
    c[_TOL] = 8 * eps
    c[_K8] = 3.0 * math.sqrt(3.0) / (2.0 * math.sqrt(2.0))
    c[_K9] = 2.0 * math.pi / 3.0
    c[_Q] = 0.25
    c[_FOUR] = 4.0
    c[_K12] = 2.0 / 3.0
    return c


# -- paper ------------------------------------------------------------------------------------
@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _paper_one(dx, dy, vx, vy, a, C):
    L2 = dx * dx + dy * dy
    L = math.sqrt(L2)
    vd = vx * dx + vy * dy
    q = math.sqrt(vd * vd + C[_TWO] * a * L2 * L)
    pos = vd >= C[_Z]
    num = (L2 + L2) if pos else (q - vd)
    den = (vd + q) if pos else (a * L)
    return num / max(den, C[_TINY])


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _paper_row(px, py, vx, vy, a, X, Y, out, C):
    for i in range(X.size):
        out[i] = _paper_one(X[i] - px, Y[i] - py, vx, vy, a, C)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _paper_row_min(px, py, vx, vy, a, X, y, best, bidx, ident, C):
    dy = y - py
    for i in range(X.size):
        t = _paper_one(X[i] - px, dy, vx, vy, a, C)
        better = t < best[i]
        best[i] = t if better else best[i]
        bidx[i] = ident if better else bidx[i]


# -- reachable disc -----------------------------------------------------------------------------
@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _disc_one(dx, dy, vx, vy, a, C):
    zero = C[_Z]
    two = C[_TWO]
    L2 = dx * dx + dy * dy
    if L2 <= zero:
        return zero
    L = math.sqrt(L2)
    vv = vx * vx + vy * vy
    dv = dx * vx + dy * vy
    q = math.sqrt(dv * dv + two * a * L2 * L)
    tp = (L2 + L2) / (dv + q) if dv >= zero else (q - dv) / (a * L)
    if vv <= zero:
        return tp
    speed = math.sqrt(vv)
    a2q = C[_Q] * a * a
    t_c = math.sqrt(C[_K12] * vv) / a
    concave = False
    t_m = t_c
    if dv > zero:
        cphi = -(C[_K8] * a * dv) / (vv * speed)
        if cphi > -C[_ONE]:
            t_m = two * t_c * math.cos(math.acos(cphi) / C[_THREE] - C[_K9])
        t_m = min(max(t_m, zero), t_c)
        tm2 = t_m * t_m
        g_m = a2q * tm2 * tm2 - vv * tm2 + two * dv * t_m - L2
        concave = g_m >= zero
    if concave:
        lo = tp
        hi = max(t_m, tp)
        t = lo
    else:
        lo = max(t_c, tp)
        hi = (speed + math.sqrt(vv + two * a * L)) / a
        t = hi
    tol = C[_TOL]
    for _ in range(80):
        t2 = t * t
        g = a2q * t2 * t2 - vv * t2 + two * dv * t - L2
        gp = C[_FOUR] * a2q * t2 * t - two * vv * t + two * dv
        if g <= zero:
            lo = t
        if g >= zero:
            hi = t
        tn = t - g / gp
        if not (tn >= lo and tn <= hi):
            tn = C[_H] * (lo + hi)
        if abs(tn - t) <= tol * tn or hi - lo <= tol * hi:
            return tn
        t = tn
    return t


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _disc_row(px, py, vx, vy, a, X, Y, out, C):
    for i in range(X.size):
        out[i] = _disc_one(X[i] - px, Y[i] - py, vx, vy, a, C)


# -- drivers ------------------------------------------------------------------------------------
@nb.njit(cache=True, error_model="numpy")
def _robot_row(model, k, P, V, A, X, Y, out, C):
    if model == 0:
        _paper_row(P[k, 0], P[k, 1], V[k, 0], V[k, 1], A[k], X, Y, out, C)
    else:
        _disc_row(P[k, 0], P[k, 1], V[k, 0], V[k, 1], A[k], X, Y, out, C)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _merge(t, best, bidx, ident):
    for i in range(t.size):
        better = t[i] < best[i]
        best[i] = t[i] if better else best[i]
        bidx[i] = ident if better else bidx[i]


@nb.njit(cache=True, error_model="numpy")
def grid_map(model, xs, ys, P, V, A, ours, local, C, time, margin, winner, win_ours):
    """Dominant-region map over the grid xs (nx,) x ys (ny,) for ``paper`` (0) or ``reachable-disc`` (1).

    Robots: P, V (K, 2), A (K,) acc; ``ours`` (K,) bool; ``local`` (K,) index of
    each robot within its team. Outputs (ny, nx): time of the winner, margin = t_theirs - t_ours,
    winner = local index, win_ours = ours strictly faster (ties go to the opponents).
    """
    nx = xs.size
    ny = ys.size
    K = A.size
    inf = C[_INF]
    best_o = np.empty_like(xs)
    best_t = np.empty_like(xs)
    idx_o = np.empty(nx, dtype=np.int16)
    idx_t = np.empty(nx, dtype=np.int16)
    Y = np.empty_like(xs)
    tbuf = np.empty_like(xs)
    for j in range(ny):
        y = ys[j]
        for i in range(nx):
            best_o[i] = inf
            best_t[i] = inf
            idx_o[i] = -1
            idx_t[i] = -1
            Y[i] = y
        for k in range(K):
            if model == 0:
                if ours[k]:
                    _paper_row_min(P[k, 0], P[k, 1], V[k, 0], V[k, 1], A[k], xs, y, best_o, idx_o, local[k], C)
                else:
                    _paper_row_min(P[k, 0], P[k, 1], V[k, 0], V[k, 1], A[k], xs, y, best_t, idx_t, local[k], C)
            else:
                _robot_row(model, k, P, V, A, xs, Y, tbuf, C)
                if ours[k]:
                    _merge(tbuf, best_o, idx_o, local[k])
                else:
                    _merge(tbuf, best_t, idx_t, local[k])
        for i in range(nx):
            o = best_o[i] < best_t[i]
            time[j, i] = best_o[i] if o else best_t[i]
            win_ours[j, i] = o
            winner[j, i] = idx_o[i] if o else idx_t[i]
            margin[j, i] = best_t[i] - best_o[i]


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def merge_team(t, best, bidx, ident):
    """Running minimum over a team: where ``t`` < ``best`` (flat arrays), take it and ``ident``."""
    _merge(t, best, bidx, ident)


@nb.njit(cache=True, error_model="numpy")
def finish_map(best_o, idx_o, best_t, idx_t, time, margin, winner, win_ours):
    """Per cell: the winner (ties to the opponents), its time and margin = t_theirs - t_ours (flat)."""
    for i in range(best_o.size):
        o = best_o[i] < best_t[i]
        time[i] = best_o[i] if o else best_t[i]
        win_ours[i] = o
        winner[i] = idx_o[i] if o else idx_t[i]
        margin[i] = best_t[i] - best_o[i]


@nb.njit(cache=True, error_model="numpy")
def shift_targets(X, Y, px, py, reach, Xs, Ys, near):
    """Targets moved towards the robot at (px, py) by ``reach``; ``near`` where already within it."""
    for i in range(X.size):
        dx = X[i] - px
        dy = Y[i] - py
        L = math.sqrt(dx * dx + dy * dy)
        inside = reach > 0.0 and L <= reach
        f = 0.0 if inside else (L - reach) / L if L > 0.0 else 1.0
        Xs[i] = px + dx * f
        Ys[i] = py + dy * f
        near[i] = inside


@nb.njit(cache=True, error_model="numpy")
def point_times(model, X, Y, P, V, A, reach, C, out):
    """Arrival times out (K, N) of each robot at each point (X[i], Y[i]) (``paper``, ``reachable-disc``).

    ``reach`` [m] >= 0: a robot counts as arrived when its centre is within ``reach`` of the point
    (the target is moved towards the robot by ``reach``; time 0 when it is already that close).
    """
    n = X.size
    K = A.size
    Xs = np.empty_like(X)
    Ys = np.empty_like(X)
    tbuf = np.empty_like(X)
    zero = C[_Z]
    for k in range(K):
        px = P[k, 0]
        py = P[k, 1]
        for i in range(n):
            dx = X[i] - px
            dy = Y[i] - py
            L = math.sqrt(dx * dx + dy * dy)
            f = max(L - reach, zero) / L if L > reach else zero
            Xs[i] = px + dx * f
            Ys[i] = py + dy * f
        _robot_row(model, k, P, V, A, Xs, Ys, tbuf, C)
        for i in range(n):
            dx = X[i] - px
            dy = Y[i] - py
            out[k, i] = zero if (reach > zero and dx * dx + dy * dy <= reach * reach) else tbuf[i]


# -- the ball-aware pass test -------------------------------------------------------------------
# For each candidate pass the ball path is sampled every ``step``; the margin of opponent k at
# sample i is t_k(point_i) + reaction - t_ball(point_i), and the pass's margin is the minimum.
# A branch and bound avoids evaluating the exact model everywhere: a cheap lower bound lb <= t_k
# for every (k, i) (``paper`` is its own bound and bounds ``reachable-disc``; for ``bang-bang``,
# ``bangbang_bounds``), the exact model at the pair with the smallest bound (an upper bound UB of
# the minimum), then the exact model only where lb + reaction - t_ball < UB. The result is the
# exact minimum over the samples. Then the same on 2 * refine + 1 points within one sample step
# around the worst sample. ``worst_margins`` does it all for ``paper`` and ``reachable-disc``;
# for ``bang-bang`` the exact times must come from motion.bangbang, so
# ``sslcombo.analysis.passing`` runs the rounds in numpy around ``bangbang_bounds``.
@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def ball_time(v, sw, acc_slide, acc_roll, d):
    """TwoPhaseBall.time_to_distance for one distance; ``sw`` is the switch speed (>= 0)."""
    v = max(v, 0.0)
    v1 = min(v, max(sw, 0.0))
    ts = (v - v1) / acc_slide
    ds = (v * v - v1 * v1) / (2.0 * acc_slide)
    d = max(d, 0.0)
    if d <= ds:
        if d <= 0.0:
            return 0.0
        return 2.0 * d / (v + math.sqrt(max(v * v - 2.0 * acc_slide * d, 0.0)))
    dr = d - ds
    disc = v1 * v1 - 2.0 * acc_roll * dr
    if disc < 0.0:
        return np.inf
    den = v1 + math.sqrt(disc)
    if den <= 0.0:
        return np.inf
    return ts + 2.0 * dr / den


@nb.njit(cache=True, error_model="numpy")
def sym_time(d, u, vcap, a):
    """Time-optimal 1D motion over d >= 0 from speed u (towards the target) to rest, |acc| <= a, |v| <= vcap.

    Both cases are computed and one is selected (no branches), so that loops over points vectorise.
    """
    au = abs(u)
    stop = (u < 0.0) | (u * u > 2.0 * a * d)  # moving away or too fast: stop first, then from rest
    t0 = au / a
    r = abs(d - u * au / (2.0 * a))
    vs = math.sqrt(a * r)
    ts = t0 + 2.0 * vs / a if vs <= vcap else t0 + 2.0 * vcap / a + (r - vcap * vcap / a) / vcap
    vp = math.sqrt(a * d + 0.5 * u * u)
    t1 = (vcap - u) / a
    t3 = vcap / a
    td = (2.0 * vp - u) / a if vp <= vcap else t1 + t3 + max(d - 0.5 * (vcap + u) * t1 - 0.5 * vcap * t3, 0.0) / vcap
    return ts if stop else td


@nb.njit(cache=True, error_model="numpy")
def bangbang_bounds(X, Y, P, V, A, B, VM, reach, reaction, tb, lbm, shx, shy, near):
    """For ``bang-bang`` opponents: targets moved by ``reach`` and lower-bound margins (K, N).

    The bound is ``sym_time`` along the line to the target from the velocity component towards
    it, with acceleration max(acc, brake) and speed cap sqrt(|v0|^2 + vmax^2): the synchronised
    2D trajectory's acceleration and speed norms never exceed these, so its projection on the
    line is a feasible 1D motion ending at rest (tested against motion.bangbang).
    """
    K = A.size
    for k in range(K):
        px = P[k, 0]
        py = P[k, 1]
        vx = V[k, 0]
        vy = V[k, 1]
        a = max(A[k], B[k])
        vcap = math.sqrt(vx * vx + vy * vy + VM[k] * VM[k])
        for i in range(X.size):
            dx = X[i] - px
            dy = Y[i] - py
            L = math.sqrt(dx * dx + dy * dy)
            inside = L <= reach
            f = 0.0 if inside else (L - reach) / L
            shx[k, i] = px + dx * f
            shy[k, i] = py + dy * f
            near[k, i] = inside
            Ls = L - reach
            if inside:
                lbm[k, i] = reaction - tb[i]
            else:
                u = (vx * dx + vy * dy) / L
                lbm[k, i] = sym_time(Ls, u, vcap, a) + reaction - tb[i]


@nb.njit(cache=True, error_model="numpy", inline="always")
def _bb_lower(dx, dy, vx, vy, vcap, ia, iv):
    """Lower bound of a ``bang-bang`` time over (dx, dy) from velocity (vx, vy), to rest (see ``bangbang_lower``).

    ``sym_time`` along the line with the reciprocals ``ia`` = 1/a and ``iv`` = 1/vcap multiplied
    in (divisions cost most of a vectorised loop; the last bits do not matter in a bound whose
    users allow a relative slack), and (1 + sqrt 2) |w| / a across it.
    """
    L = math.sqrt(dx * dx + dy * dy)
    iL = 1.0 / L if L > 0.0 else 0.0
    u = (vx * dx + vy * dy) * iL
    w = abs(vx * dy - vy * dx) * iL
    au = abs(u)
    stop = (u < 0.0) | (u * u * ia > 2.0 * L)  # moving away or too fast: stop first, then from rest
    r = abs(L - 0.5 * u * au * ia)
    # one square root serves the branch taken: the peak speed from rest over r (stop), or of the
    # direct motion, divided by a
    sq = math.sqrt(r * ia if stop else L * ia + 0.5 * u * u * ia * ia)
    vs = sq
    ts = au * ia + (2.0 * vs if vs * iv <= ia else 2.0 * vcap * ia + (r * iv - vcap * ia))
    vp = sq
    t1 = (vcap - u) * ia
    t3 = vcap * ia
    td = 2.0 * vp - u * ia if vp * iv <= ia else t1 + t3 + max(L - 0.5 * (vcap + u) * t1 - 0.5 * vcap * t3, 0.0) * iv
    b = max(ts if stop else td, (1.0 + math.sqrt(2.0)) * w * ia)
    return b if L > 0.0 else 0.0


@nb.njit(cache=True, error_model="numpy")
def bangbang_lower(X, Y, P, V, A, B, VM, lb):
    """(K, N) lower bounds of each robot's ``bang-bang`` time to each point (X[i], Y[i]), at rest.

    With a = max(acc, brake) and vcap = sqrt(|v0|^2 + vmax^2) (the synchronised 2D trajectory's
    acceleration and speed norms never exceed these), the larger of: ``sym_time`` along the line
    to the point from the velocity component towards it (the bound of ``bangbang_bounds``), and
    (1 + sqrt 2) |w| / a for the component w across the line, which must be stopped and undone
    (stop in |w| / a, return the w^2 / 2a from rest in at least sqrt 2 |w| / a).
    """
    for k in range(A.size):
        _bb_lower_row(X, Y, *_bb_robot(k, P, V, A, B, VM), lb[k])


@nb.njit(cache=True, error_model="numpy", inline="always")
def _bb_robot(k, P, V, A, B, VM):
    """(px, py, vx, vy, vcap, 1/a, 1/vcap) of robot k for ``_bb_lower``."""
    a = max(A[k], B[k])
    px, py, vx, vy = P[k, 0], P[k, 1], V[k, 0], V[k, 1]
    vcap = math.sqrt(vx * vx + vy * vy + VM[k] * VM[k])
    return px, py, vx, vy, vcap, 1.0 / a, 1.0 / vcap


@nb.njit(cache=True, error_model="numpy")
def _bb_lower_row(X, Y, px, py, vx, vy, vcap, ia, iv, out):
    for i in range(X.size):
        out[i] = _bb_lower(X[i] - px, Y[i] - py, vx, vy, vcap, ia, iv)


@nb.njit(cache=True, error_model="numpy")
def bangbang_guess(X, Y, P, V, A, B, VM, lb, guess):
    """``bangbang_lower`` into ``lb`` (K, N), and per point the robot with the smallest bound (the
    first of them on a tie): the branch-and-bound's first choice, a heuristic (exactness never
    depends on it). Written as selects over whole rows, so that the loops vectorise."""
    low = np.empty(X.size)
    for k in range(A.size):  # each robot's row of bounds, and the running argmin while it is in cache
        _bb_lower_row(X, Y, *_bb_robot(k, P, V, A, B, VM), lb[k])
        if k == 0:
            low[:] = lb[0]
            guess[:] = 0
        else:
            _argmin_row(lb[k], k, low, guess)


@nb.njit(cache=True, error_model="numpy")
def _argmin_row(row, k, low, guess):
    for i in range(row.size):
        better = row[i] < low[i]
        low[i] = row[i] if better else low[i]
        guess[i] = k if better else guess[i]


@nb.njit(cache=True, error_model="numpy")
def group_cells(guess, K, X, Y, order, ends, T):
    """Points grouped by their guessed robot (counting sort): ``order`` the point indices, robot k's
    at ``order[ends[k-1]:ends[k]]``, ``T`` their coordinates (N, 2) in that order."""
    ends[:] = 0
    for i in range(guess.size):
        ends[guess[i]] += 1
    for k in range(1, K):
        ends[k] += ends[k - 1]
    pos = np.empty(K, dtype=np.int64)
    for k in range(K):
        pos[k] = ends[k - 1] if k else 0
    for i in range(guess.size):
        j = pos[guess[i]]
        order[j] = i
        T[j, 0] = X[i]
        T[j, 1] = Y[i]
        pos[guess[i]] += 1


@nb.njit(cache=True, error_model="numpy")
def open_cells(X, Y, lb, best, guess, k, slack, cells, T, lims):
    """The points where robot ``k``, with its lower bounds ``lb`` (N,) (``bangbang_lower``), could
    still beat or tie ``best``, leaving out those where it was the first guess (already merged):
    their indices in ``cells``, coordinates in ``T`` (N, 2), and ``best (1 + slack)`` in ``lims``
    (above it the robot's time cannot win; ``motion.bangbang.time_to_reach_below`` skips such
    targets early); returns their count.

    A point is closed when ``lb (1 - slack) > best (1 + slack)``: the robot's time there is then
    strictly above ``best`` even after rounding to float32 (``slack`` covers that and the
    bound's own rounding), so skipping it changes neither time nor winner.
    """
    shrink = 1.0 - slack
    n = 0
    for i in range(best.size):
        lim = best[i] * (1.0 + slack)
        if guess[i] == k or lb[i] * shrink > lim:
            continue
        cells[n] = i
        T[n, 0] = X[i]
        T[n, 1] = Y[i]
        lims[n] = lim
        n += 1
    return n


@nb.njit(cache=True, error_model="numpy")
def merge_cells(t, cells, best, bidx, ident):
    """Merge one robot's times ``t`` at ``cells`` into a team's minima: a strictly smaller time, or an
    equal one from a robot earlier in the team's list, wins (the order-independent form of the
    running minimum in list order)."""
    for j in range(cells.size):
        i = cells[j]
        if t[j] < best[i] or (t[j] == best[i] and ident < bidx[i]):
            best[i] = t[j]
            bidx[i] = ident


@nb.njit(cache=True, error_model="numpy")
def _exact_row(model, k, P, V, A, B, VM, X, Y, out, C):
    if model == 0:
        _paper_row(P[k, 0], P[k, 1], V[k, 0], V[k, 1], A[k], X, Y, out, C)
    else:
        _disc_row(P[k, 0], P[k, 1], V[k, 0], V[k, 1], A[k], X, Y, out, C)


@nb.njit(cache=True, error_model="numpy")
def _bound_row(model, k, P, V, A, B, VM, X, Y, out, C):
    _paper_row(P[k, 0], P[k, 1], V[k, 0], V[k, 1], A[k], X, Y, out, C)  # exact for paper, <= disc


@nb.njit(cache=True, error_model="numpy")
def _worst(model, sx, sy, ux, uy, dist, n, v, sw, acc_slide, acc_roll, P, V, A, B, VM, reach, reaction,
           ub, C, shx, shy, near, lb, tb, gx, gy, gi, gt, res):
    """Exact minimum margin over the n points at ``dist[:n]`` along one pass, below ``ub``.

    ``res`` gets (margin, distance, opponent, t_ball) when a pair beats ``ub``; returns the new ub.
    """
    K = A.size
    for i in range(n):
        tb[i] = ball_time(v, sw, acc_slide, acc_roll, dist[i])
    # lower bounds for every (k, i), with the targets moved towards each opponent by reach
    best_lb = np.inf
    bk = -1
    bi = -1
    for k in range(K):
        px = P[k, 0]
        py = P[k, 1]
        for i in range(n):
            x = sx + ux * dist[i]
            y = sy + uy * dist[i]
            dx = x - px
            dy = y - py
            L = math.sqrt(dx * dx + dy * dy)
            inside = L <= reach
            f = 0.0 if inside else (L - reach) / L
            shx[k, i] = px + dx * f
            shy[k, i] = py + dy * f
            near[k, i] = inside
        _bound_row(model, k, P, V, A, B, VM, shx[k, :n], shy[k, :n], lb[k, :n], C)
        for i in range(n):
            m = (0.0 if near[k, i] else lb[k, i]) + reaction - tb[i]
            lb[k, i] = m
            if m < best_lb:
                best_lb = m
                bk = k
                bi = i
    if bk < 0 or best_lb >= ub:
        return ub
    # exact at the most promising pair first, then every pair whose bound is below the best
    for phase in range(2):
        for k in range(K):
            if phase == 0 and k != bk:
                continue
            cnt = 0
            for i in range(n):
                if phase == 0:
                    take = i == bi
                else:
                    take = lb[k, i] < ub and not (k == bk and i == bi)
                if take:
                    if near[k, i]:
                        m = reaction - tb[i]
                        if m < ub:
                            ub = m
                            res[0] = m
                            res[1] = dist[i]
                            res[2] = k
                            res[3] = tb[i]
                    else:
                        gx[cnt] = shx[k, i]
                        gy[cnt] = shy[k, i]
                        gi[cnt] = i
                        cnt += 1
            if cnt == 0:
                continue
            _exact_row(model, k, P, V, A, B, VM, gx[:cnt], gy[:cnt], gt[:cnt], C)
            for c in range(cnt):
                i = gi[c]
                m = gt[c] + reaction - tb[i]
                if m < ub:
                    ub = m
                    res[0] = m
                    res[1] = dist[i]
                    res[2] = k
                    res[3] = tb[i]
    return ub


@nb.njit(cache=True, error_model="numpy")
def worst_margins(model, S, U, Lm, Vk, SW, acc_slide, acc_roll, P, V, A, B, VM, reach, reaction, step,
                  refine, C, out):
    """For each pass m: out[m] = (margin, distance along the pass, opponent, t_ball) of the worst pair.

    S, U (M, 2): start and unit direction; Lm, Vk, SW (M,): length, kick speed, switch speed.
    A pass whose ball stops short still gets its worst pair over the reachable part (the caller
    marks it unsafe).
    """
    M = Lm.size
    K = A.size
    nmax = 2 * refine + 1
    for m in range(M):
        nmax = max(nmax, int(math.ceil(Lm[m] / step)) + 1)
    dist = np.empty(nmax)
    shx = np.empty((K, nmax))
    shy = np.empty((K, nmax))
    near = np.empty((K, nmax), dtype=np.bool_)
    lb = np.empty((K, nmax))
    tb = np.empty(nmax)
    gx = np.empty(nmax)
    gy = np.empty(nmax)
    gi = np.empty(nmax, dtype=np.int64)
    gt = np.empty(nmax)
    res = np.empty(4)
    for m in range(M):
        L = Lm[m]
        nseg = max(int(math.ceil(L / step)), 1)
        n = nseg + 1
        h = L / nseg
        for i in range(n):
            dist[i] = min(i * h, L)
        res[0] = np.inf
        res[1] = L
        res[2] = -1
        res[3] = np.inf
        ub = _worst(model, S[m, 0], S[m, 1], U[m, 0], U[m, 1], dist, n, Vk[m], SW[m], acc_slide, acc_roll,
                    P, V, A, B, VM, reach, reaction, np.inf, C, shx, shy, near, lb, tb, gx, gy, gi, gt, res)
        if refine > 0 and res[2] >= 0:
            d0 = res[1]
            n2 = 2 * refine + 1
            for i in range(n2):
                dist[i] = min(max(d0 + h * (i - refine) / refine, 0.0), L)
            ub = _worst(model, S[m, 0], S[m, 1], U[m, 0], U[m, 1], dist, n2, Vk[m], SW[m], acc_slide,
                        acc_roll, P, V, A, B, VM, reach, reaction, ub, C, shx, shy, near, lb, tb, gx, gy,
                        gi, gt, res)
        out[m, 0] = res[0]
        out[m, 1] = res[1]
        out[m, 2] = res[2]
        out[m, 3] = res[3]
