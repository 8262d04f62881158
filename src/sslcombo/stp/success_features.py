"""The success model's features of a 1-2-3 shoot or a direct pass, for many candidates at once.

What the AI can compute from its world state before a play starts (our frame, we attack +x):
where the ball is (A), where B and C would stand, the kick speeds, the opponents' positions and
the nominal (or calibrated) ball and robot figures. One compiled kernel rates a whole batch of
candidates (``features_123``, ``features_direct``); the real-time search calls it thousands of
times per frame, and the training data calls it once per trial, so that the model is fitted on
exactly what it is evaluated on.

Features of the 1-2-3 shoot (``FEATURES_123``), angles [rad], lengths [m], speeds [m/s], times [s]:

- ``redirect_angle``: the angle at B between B->A and B->C (0: straight back, pi: straight on);
- ``turn_c``: the angle at C between C->B (where the ball comes from) and C->aim;
- ``leg_ab``, ``leg_bc``: the pass lengths; ``v_b``, ``v_c``: the two-phase ball's speed on
  arrival at B (A's kick) and at C (B's kick, taken as a fresh kick of the redirect speed);
- ``margin_ab``, ``margin_bc``: the ball-aware time margin along each leg: over points of the
  ball's path (``SAMPLES`` evenly spaced and the one nearest to each opponent), the least (time
  any opponent needs to get within reach of the point) minus (time the ball needs to get there,
  counted from A's kick); clipped to +-``MARGIN_CAP``;
- ``open_angle``: the widest open interval of the goal mouth seen from C (opponents as discs);
- ``keeper_margin``: the same margin along C's shot to the middle of that interval;
- ``shot_distance``: C to that aim point; ``t_ball``: the ball's time from A's kick to C;
- ``own_clearance``: how far our own robots stay from the ball's path: the least of C's distance
  to the pass A->B, A's to the pass B->C, and A's and B's to C's shot, clipped to [0, ``CLEAR_CAP``]
  (the opponents are in the margins and the open angle; a teammate in the way stops the ball too).

The keeper's reaction (last in both lists): the features above take the opponents as still
robots; a keeper that reacts is modelled as every goalkeeper is built: it keeps its distance from
its goal line (its observed x) and moves along that line, with its acceleration and top speed,
to where the rolling ball's path crosses the goal mouth, or, when the path does not cross it,
onto the line from the goal centre to where the ball is going (``keeper_target``). While the ball
rolls A->B it moves towards the target of that leg, then towards the target of B->C for the
second leg's time; where it gets to is its spot when C kicks (from rest each leg):

- ``keeper_lag``: how far [m] that spot still is from the target of the last leg (the keeper is
  not set when C kicks: a redirect across the goal mouth drags it to the wrong side);
- ``open_angle_kick``: the widest open interval of the goal mouth from C with the keeper at that
  spot (C aims at its middle, as the play does when it kicks);
- ``keeper_react``: the keeper's time to get within reach of the shot where it crosses its line,
  from that spot and from rest when C kicks, minus the shot's time to get there; clipped to
  +-``MARGIN_CAP`` (positive: the shot is past before the keeper can reach it).

The keeper is the opponent nearest to their goal centre inside their defence area (grown by a
robot radius); without one the features are those of an open goal (lag 0, the still open
angle, ``keeper_react`` = ``MARGIN_CAP``).

The direct pass (``FEATURES_DIRECT``) has the same with A->C as its one leg: ``turn_c`` (from
A), ``leg_ac``, ``v_c``, ``margin_ac``, ``open_angle``, ``keeper_margin``, ``shot_distance``,
``t_ball`` and the keeper's three.

Opponents are taken at rest at their observed positions (an opponent's acceleration, braking
and top speed from the profile the analysis assumes); their velocities are ignored: before a
play the defenders hold their spots, and a margin of a moving opponent would change every frame.
The kernel's ball time is the two-phase law of ``world.ball_model`` (tested equal to it); it is
written out here because numba's cache only notices changes to the file it compiles.
"""

from __future__ import annotations

import math

import numba as nb
import numpy as np

FEATURES_123 = ("redirect_angle", "turn_c", "leg_ab", "leg_bc", "v_b", "v_c", "margin_ab", "margin_bc",
                "open_angle", "keeper_margin", "shot_distance", "t_ball", "own_clearance",
                "keeper_lag", "open_angle_kick", "keeper_react")
FEATURES_DIRECT = ("turn_c", "leg_ac", "v_c", "margin_ac", "open_angle", "keeper_margin", "shot_distance", "t_ball",
                   "keeper_lag", "open_angle_kick", "keeper_react")
N_KEEPER = 3  #: the keeper features, last in both lists
#: the 1-2-3 columns that depend on the spots and A's kick only, and those that change with B's kick
PAIR_COLS = (0, 1, 2, 3, 4, 6, 8, 10, 12)
SPEED_COLS = (5, 7, 9, 11, 13, 14, 15)
CLEAR_CAP = 1.0  #: [m] own_clearance is clipped to this
MARGIN_CAP = 1.0  #: [s] margins are clipped to +- this (beyond it a pass is as safe / as lost as it gets)
SAMPLES = 4  #: points per leg at which the margin is taken, besides the point nearest to each opponent
_INF = 1e9
_INT_MAX = 2 ** 62  #: no limit on the candidates rated
#: fast-math flags without nnan/ninf (as ``analysis``'s kernels)
FAST = {"nsz", "arcp", "contract", "afn", "reassoc"}


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _ball_time(v, sw, acc_slide, acc_roll, d):
    """[s] the two-phase ball's time over ``d`` [m] from kick speed ``v`` (switch at ``sw``); _INF if it stops."""
    v1 = min(v, sw)
    ds = (v * v - v1 * v1) / (2.0 * acc_slide)
    if d <= ds:
        return 2.0 * d / (v + math.sqrt(max(v * v - 2.0 * acc_slide * d, 0.0)))
    disc = v1 * v1 - 2.0 * acc_roll * (d - ds)
    if disc < 0.0:
        return _INF
    return (v - v1) / acc_slide + 2.0 * (d - ds) / (v1 + math.sqrt(disc))


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _ball_time_speed(v, sw, acc_slide, acc_roll, d):
    """(``_ball_time``, ``_ball_speed``) of the same ball and distance, sharing the root."""
    v1 = min(v, sw)
    ds = (v * v - v1 * v1) / (2.0 * acc_slide)
    if d <= ds:
        r = math.sqrt(max(v * v - 2.0 * acc_slide * d, 0.0))
        return 2.0 * d / (v + r), r
    disc = v1 * v1 - 2.0 * acc_roll * (d - ds)
    if disc < 0.0:
        return _INF, 0.0
    r = math.sqrt(disc)
    return (v - v1) / acc_slide + 2.0 * (d - ds) / (v1 + r), r


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _ball_speed(v, sw, acc_slide, acc_roll, d):
    v1 = min(v, sw)
    ds = (v * v - v1 * v1) / (2.0 * acc_slide)
    if d <= ds:
        return math.sqrt(max(v * v - 2.0 * acc_slide * d, 0.0))
    return math.sqrt(max(v1 * v1 - 2.0 * acc_roll * (d - ds), 0.0))


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _robot_time(d, acc, vmax):
    """[s] from rest over ``d`` [m] with acceleration ``acc`` and top speed ``vmax`` (no stop at the end)."""
    if d <= 0.0:
        return 0.0
    d_acc = vmax * vmax / (2.0 * acc)
    if d <= d_acc:
        return math.sqrt(2.0 * d / acc)
    return vmax / acc + (d - d_acc) / vmax


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _leg_margin_raw(sx, sy, ex, ey, v, ball, opp, rob, tbuf, lo, hi):
    """Least opponent-minus-ball time [s] along start->end for a ball kicked at ``v`` at time 0
    (unclipped; a later kick at t0 has the margin ``raw - t0``); ``tbuf``: scratch of SAMPLES.

    Only the range [``lo``, ``hi``] matters to the caller (its margin is clipped there): the
    result is at most ``hi``, and the search stops once it is at most ``lo``."""
    dx, dy = ex - sx, ey - sy
    L = math.sqrt(dx * dx + dy * dy)
    if L < 1e-6:
        return min(MARGIN_CAP, hi)
    acc_slide, acc_roll, k_switch = ball[0], ball[1], ball[2]
    sw = k_switch * v
    reach, acc, vmax, stop = rob[0], rob[1], rob[2], rob[3]
    ux, uy = dx / L, dy / L
    end = max(L - stop, 0.5 * L)  # the receiver's own body covers the last part
    t_end = _ball_time(v, sw, acc_slide, acc_roll, end)
    filled = False
    best = hi
    for j in range(opp.shape[0]):
        # bound: no point of the leg is nearer than the segment distance, none is reached later by the ball
        qx, qy = opp[j, 0] - sx, opp[j, 1] - sy
        along = min(max(qx * ux + qy * uy, 0.0), end)
        gx, gy = qx - along * ux, qy - along * uy
        t_near = _robot_time(math.sqrt(gx * gx + gy * gy) - reach, acc, vmax)
        if t_near - t_end >= best:
            continue
        if not filled:  # the ball's times at the fixed samples, once an opponent may matter
            for k in range(SAMPLES - 1):
                tbuf[k] = _ball_time(v, sw, acc_slide, acc_roll, end * (k + 1.0) / SAMPLES)
            tbuf[SAMPLES - 1] = t_end
            filled = True
        # the point of the leg nearest to the opponent, then the fixed samples
        m = t_near - _ball_time(v, sw, acc_slide, acc_roll, max(along, 1e-3))
        if m < best:
            best = m
        for k in range(SAMPLES):
            s = end * (k + 1.0) / SAMPLES
            ox, oy = qx - ux * s, qy - uy * s
            m = _robot_time(math.sqrt(ox * ox + oy * oy) - reach, acc, vmax) - tbuf[k]
            if m < best:
                best = m
        if best <= lo:
            break
    return best


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _near_times(sx, sy, ex, ey, opp, rob, tn):
    """tn[j]: opponent j's time [s] to get within reach of the leg start->end (the part before the
    receiver's body), the bound ``_leg_margin_raw`` starts from; returns that part's length [m]."""
    dx, dy = ex - sx, ey - sy
    L = math.sqrt(dx * dx + dy * dy)
    end = max(L - rob[3], 0.5 * L)
    ux, uy = dx / max(L, 1e-9), dy / max(L, 1e-9)
    for j in range(opp.shape[0]):
        qx, qy = opp[j, 0] - sx, opp[j, 1] - sy
        along = min(max(qx * ux + qy * uy, 0.0), end)
        gx, gy = qx - along * ux, qy - along * uy
        tn[j] = _robot_time(math.sqrt(gx * gx + gy * gy) - rob[0], rob[1], rob[2])
    return end


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _clip(m):
    return min(max(m, -MARGIN_CAP), MARGIN_CAP)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _margin_bc(bx, by, cx, cy, vr, t_ab, end_bc, tn, ball, opp, rob, tbuf):
    """The clipped margin of the second leg B->C kicked at ``vr`` at ``t_ab`` (``tn``, ``end_bc``:
    ``_near_times`` of the leg): the cap when no opponent can matter within the clip range."""
    t_end = _ball_time(vr, ball[2] * vr, ball[0], ball[1], end_bc)
    near = False  # can any opponent matter (the bound of _leg_margin_raw)?
    for q in range(opp.shape[0]):
        near = near or tn[q] - t_end < t_ab + MARGIN_CAP
    if not near:
        return MARGIN_CAP
    return _clip(_leg_margin_raw(bx, by, cx, cy, vr, ball, opp, rob, tbuf, t_ab - MARGIN_CAP, t_ab + MARGIN_CAP) - t_ab)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _robot_reach(t, acc, vmax):
    """[m] how far a robot gets from rest in ``t`` [s] (acceleration ``acc``, top speed ``vmax``)."""
    if t <= 0.0:
        return 0.0
    t_acc = vmax / acc
    if t <= t_acc:
        return 0.5 * acc * t * t
    return 0.5 * vmax * t_acc + vmax * (t - t_acc)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _keeper_target(keeper, goal_y, sx, sy, ex, ey):
    """[m] the y on the keeper's line (x = keeper[1]) a keeper goes to while the ball rolls s->e:
    where the path crosses its line if that is inside the goal mouth, else on the line from the
    goal centre (keeper[4], goal_y) to e; within the mouth (|y - goal_y| <= keeper[3])."""
    kx, half, gx = keeper[1], keeper[3], keeper[4]
    if ex - sx > 1e-6 and kx > sx:
        y = sy + (ey - sy) * (kx - sx) / (ex - sx)
        if abs(y - goal_y) <= half:
            return y
    if gx - ex > 1e-6:
        y = goal_y + (ey - goal_y) * (gx - kx) / (gx - ex)
    else:
        y = goal_y + (half if ey > goal_y else -half)
    return min(max(y, goal_y - half), goal_y + half)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _keeper_move(y, target, t, rob):
    """[m] the keeper's y after moving from rest at ``y`` towards ``target`` for ``t`` [s]."""
    d = target - y
    s = _robot_reach(t, rob[1], rob[2])
    if abs(d) <= s:
        return target
    return y + (s if d > 0.0 else -s)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _keeper_view(cx, cy, y_kick, target, shots_j, keeper, r_obs, ball, rob, shot_speed, row, k0):
    """The keeper features into row[k0:k0 + 3] for C at (cx, cy) with the keeper at ``y_kick``
    when C kicks (``target``: where it was going); ``shots_j``: C's row of ``shot_terms`` (the
    goal mouth's open intervals without the keeper)."""
    kx = keeper[1]
    row[k0] = abs(target - y_kick)
    dx, dy = kx - cx, y_kick - cy
    if dx < 1e-3:  # C level with the keeper's line: no shot past it
        row[k0 + 1] = 0.0
        row[k0 + 2] = -MARGIN_CAP
        return
    ref = shots_j[5]
    ka = math.atan2(dy, dx) - ref
    h = math.asin(min(r_obs / math.sqrt(dx * dx + dy * dy), 1.0))
    sk, ek = ka - h, ka + h
    best_w, best_mid = 0.0, 0.0
    for g in range(int(shots_j[6])):  # each open interval less the keeper's shadow: up to two pieces
        lo_g, hi_g = shots_j[7 + 2 * g], shots_j[8 + 2 * g]
        b1 = min(hi_g, sk)
        if b1 - lo_g > best_w:
            best_w, best_mid = b1 - lo_g, 0.5 * (lo_g + b1)
        a2 = max(lo_g, ek)
        if hi_g - a2 > best_w:
            best_w, best_mid = hi_g - a2, 0.5 * (a2 + hi_g)
    row[k0 + 1] = best_w
    if best_w <= 0.0:
        row[k0 + 2] = -MARGIN_CAP
        return
    ang = best_mid + ref
    c = math.cos(ang)
    ys = cy + dx * math.sin(ang) / c  # where the shot at the interval's middle crosses the keeper's line
    t_ball = _ball_time(shot_speed, ball[2] * shot_speed, ball[0], ball[1], dx / c)
    row[k0 + 2] = _clip(_robot_time(abs(ys - y_kick) - rob[0], rob[1], rob[2]) - t_ball)


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _no_keeper(shots_j, row, k0):
    row[k0] = 0.0
    row[k0 + 1] = shots_j[0]
    row[k0 + 2] = MARGIN_CAP


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _gaps(cx, cy, goal, opp, skip, r_obs, st, en, gaps):
    """The open intervals of the goal mouth from (cx, cy), every opponent but ``skip`` a disc:
    gaps[k] = (low, high) [rad] relative to the direction of the goal's middle, in order; returns
    (how many, that direction [rad]). ``st``, ``en``, ``gaps``: scratch of at least len(opp) + 1."""
    gx, ylo, yhi = goal[0], goal[1], goal[2]
    ref = math.atan2(0.5 * (ylo + yhi) - cy, gx - cx)
    a1 = math.atan2(ylo - cy, gx - cx) - ref
    a2 = math.atan2(yhi - cy, gx - cx) - ref
    lo, hi = min(a1, a2), max(a1, a2)
    m = 0
    gd = math.sqrt((gx - cx) ** 2 + (0.5 * (ylo + yhi) - cy) ** 2)
    for j in range(opp.shape[0]):
        if j == skip:
            continue
        ox, oy = opp[j, 0] - cx, opp[j, 1] - cy
        d = math.sqrt(ox * ox + oy * oy)
        if d >= gd + r_obs or d < 1e-9:
            continue
        half = math.asin(min(r_obs / d, 1.0))
        a = math.atan2(oy, ox) - ref
        a = (a + math.pi) % (2.0 * math.pi) - math.pi
        if abs(a) > 0.5 * math.pi + half:
            continue
        s, e = max(a - half, lo), min(a + half, hi)
        if e <= s:
            continue
        i = m  # insertion sort by start
        while i > 0 and st[i - 1] > s:
            st[i] = st[i - 1]
            en[i] = en[i - 1]
            i -= 1
        st[i] = s
        en[i] = e
        m += 1
    n = 0
    cur = lo
    for i in range(m + 1):
        nxt = hi if i == m else st[i]
        if nxt - cur > 1e-12:
            gaps[n, 0], gaps[n, 1] = cur, nxt
            n += 1
        if i < m and en[i] > cur:
            cur = en[i]
    return n, ref


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _open_angle(cx, cy, goal, opp, r_obs, st, en, gaps, out):
    """The widest open interval of the goal mouth from (cx, cy): out = (width, aim_x, aim_y)."""
    n, ref = _gaps(cx, cy, goal, opp, -1, r_obs, st, en, gaps)
    best_w, best_mid = 0.0, 0.0
    for k in range(n):
        if gaps[k, 1] - gaps[k, 0] > best_w:
            best_w, best_mid = gaps[k, 1] - gaps[k, 0], 0.5 * (gaps[k, 0] + gaps[k, 1])
    ang = best_mid + ref
    c = math.cos(ang)
    out[0] = best_w
    out[1] = goal[0]
    out[2] = cy + (goal[0] - cx) * math.sin(ang) / c if c > 1e-9 else 0.5 * (goal[1] + goal[2])


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _angle_at(px, py, qx, qy, rx, ry):
    """[rad] angle at p between p->q and p->r."""
    ax, ay, bx, by = qx - px, qy - py, rx - px, ry - py
    return abs(math.atan2(ax * by - ay * bx, ax * bx + ay * by))


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _shots(C, shot_speed, goal, opp, skip, r_obs, ball, rob, out):
    """Per spot of C: (open angle, aim x, aim y, raw keeper margin, shot distance, direction of the
    goal's middle, how many open intervals without opponent ``skip`` (the keeper), those intervals)."""
    st = np.empty(opp.shape[0] + 1)
    en = np.empty(opp.shape[0] + 1)
    gaps = np.empty((opp.shape[0] + 1, 2))
    tmp = np.empty(3)
    tbuf = np.empty(SAMPLES)
    for i in range(C.shape[0]):
        cx, cy = C[i, 0], C[i, 1]
        _open_angle(cx, cy, goal, opp, r_obs, st, en, gaps, tmp)
        out[i, 0], out[i, 1], out[i, 2] = tmp[0], tmp[1], tmp[2]
        out[i, 3] = _leg_margin_raw(cx, cy, tmp[1], tmp[2], shot_speed, ball, opp, rob, tbuf, -_INF, _INF)
        out[i, 4] = math.sqrt((tmp[1] - cx) ** 2 + (tmp[2] - cy) ** 2)
        n, ref = _gaps(cx, cy, goal, opp, skip, r_obs, st, en, gaps)
        out[i, 5], out[i, 6] = ref, n
        for k in range(n):
            out[i, 7 + 2 * k], out[i, 8 + 2 * k] = gaps[k, 0], gaps[k, 1]


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _seg_dist2(px, py, sx, sy, ex, ey):
    """[m^2] squared distance from (px, py) to the segment s-e."""
    dx, dy = ex - sx, ey - sy
    L2 = dx * dx + dy * dy
    t = 0.0 if L2 < 1e-12 else min(max(((px - sx) * dx + (py - sy) * dy) / L2, 0.0), 1.0)
    qx, qy = sx + t * dx - px, sy + t * dy - py
    return qx * qx + qy * qy


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _blocked(opp, block2, sx, sy, ex, ey):
    """Whether an opponent stands within sqrt(``block2``) of the segment s-e (it would stop the ball
    where it stands)."""
    for q in range(opp.shape[0]):
        if _seg_dist2(opp[q, 0], opp[q, 1], sx, sy, ex, ey) < block2:
            return True
    return False


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _z_part(row, cols, c, w_raw, w_full, f_lo, f_hi):
    """Component c's logit terms of the columns ``cols`` of a row (clipped features, their squares
    with ``w_full``: the square's weight per column, 0 without one)."""
    z = 0.0
    for k in cols:
        v = min(max(row[k], f_lo[c, k]), f_hi[c, k])
        z += v * (w_raw[c, k] + v * w_full[c, k])
    return z


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _logistic(row, w_raw, w_sq, sq_idx, w0, f_lo, f_hi, mix):
    """The model's P of a row: sum over components k of mix[k] x the logistic of component k
    (weights w_raw[k], w_sq[k], w0[k]), each feature clipped to that component's data range."""
    p = 0.0
    for c in range(mix.shape[0]):
        z = w0[c]
        for k in range(w_raw.shape[1]):
            z += min(max(row[k], f_lo[c, k]), f_hi[c, k]) * w_raw[c, k]
        for q in range(sq_idx.shape[0]):
            v = min(max(row[sq_idx[q]], f_lo[c, sq_idx[q]]), f_hi[c, sq_idx[q]])
            z += v * v * w_sq[c, q]
        z = min(max(z, -40.0), 40.0)
        p += mix[c] / (1.0 + math.exp(-z))
    return p


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _kernel_123(a, B, C, ib, ic, ivp, ivr, VP, VR, shots, ball, opp, rob, keeper, goal, r_obs, shot_speed, ok_b,
                ok_c, lo, hi, min_clear, block2, arrive, limit, w_raw, w_sq, sq_idx, w0, f_lo, f_hi, mix, out, P):
    """Features (out) and P(success) (P; -1: breaks a rule) per candidate; returns how many were
    rated in full (features and P computed; the own-clearance rule may then still reject them).
    Once ``limit`` candidates have been rated the rest get P = -1 unrated (a batch may be drawn
    larger than needed: the surplus costs nothing); also returns how many pairs were looked at.

    Candidate n is B[ib[n]], C[ic[n]], VP[ivp[n]] and VR[ivr[n]], one row each; with ``ivr`` of
    length 0 every pair n is rated at every entry of VR instead (rows n * len(VR) + k), sharing
    what depends on the spots only."""
    tbuf = np.empty(SAMPLES)
    tn = np.empty(opp.shape[0])
    goal_y = 0.5 * (goal[1] + goal[2])
    k0 = 13
    zp = np.empty(mix.shape[0])
    w_full = np.zeros_like(w_raw)  # the squares' weights by column
    for c in range(mix.shape[0]):
        for q in range(sq_idx.shape[0]):
            w_full[c, sq_idx[q]] += w_sq[c, q]
    rated = 0
    every = ivr.shape[0] == 0
    nvr = VR.shape[0] if every else 1
    kfast = 0  # the fastest redirect speed
    for k in range(VR.shape[0]):
        if VR[k] > VR[kfast]:
            kfast = k
    # the first leg depends on B's spot and A's kick speed only: one margin per pair of them
    mab = np.full((B.shape[0], VP.shape[0]), np.nan)
    for n in range(ib.shape[0]):
        if rated >= limit:  # enough: the rest of the batch stays unrated
            for k in range(n * nvr, ib.shape[0] * nvr):
                P[k] = -1.0
            return rated, n
        i, j = ib[n], ic[n]
        bx, by, cx, cy = B[i, 0], B[i, 1], C[j, 0], C[j, 1]
        lab = math.sqrt((bx - a[0]) ** 2 + (by - a[1]) ** 2)
        lbc = math.sqrt((cx - bx) ** 2 + (cy - by) ** 2)
        base = n * nvr
        if not (ok_b[i] and ok_c[j] and lo <= lab <= hi and lo <= lbc <= hi) or \
                _blocked(opp, block2, a[0], a[1], bx, by) or _blocked(opp, block2, bx, by, cx, cy):
            for k in range(nvr):
                P[base + k] = -1.0
            continue
        vp = VP[ivp[n]]
        sw_p = ball[2] * vp
        t_ab, v_b = _ball_time_speed(vp, sw_p, ball[0], ball[1], lab)
        t_ab = min(t_ab, 10.0)
        end_bc = _near_times(bx, by, cx, cy, opp, rob, tn)  # the second leg's bound, for every speed
        m = mab[i, ivp[n]]
        if m != m:  # not yet computed (nan)
            m = _clip(_leg_margin_raw(a[0], a[1], bx, by, vp, ball, opp, rob, tbuf, -MARGIN_CAP, MARGIN_CAP))
            mab[i, ivp[n]] = m
        ax, ay = shots[j, 1], shots[j, 2]
        clear = math.sqrt(min(_seg_dist2(cx, cy, a[0], a[1], bx, by), _seg_dist2(a[0], a[1], bx, by, cx, cy),
                              _seg_dist2(bx, by, cx, cy, ax, ay), _seg_dist2(a[0], a[1], cx, cy, ax, ay)))
        r0 = out[base]
        r0[0] = _angle_at(bx, by, a[0], a[1], cx, cy)
        r0[1] = _angle_at(cx, cy, bx, by, ax, ay)
        r0[2] = lab
        r0[3] = lbc
        r0[4] = v_b
        r0[6] = m
        r0[8] = shots[j, 0]
        r0[10] = shots[j, 4]
        r0[12] = min(clear, CLEAR_CAP)
        for c in range(mix.shape[0]):  # the logit terms of the columns every redirect speed shares
            zp[c] = w0[c] + _z_part(r0, PAIR_COLS, c, w_raw, w_full, f_lo, f_hi)
        y1, tgt, y_last = 0.0, 0.0, 0.0
        if keeper[0] >= 0.0:
            y1 = _keeper_move(keeper[2], _keeper_target(keeper, goal_y, a[0], a[1], bx, by), t_ab, rob)
            tgt = _keeper_target(keeper, goal_y, bx, by, cx, cy)
        # the second leg's margin grows with B's kick speed (the ball is sooner at every point of the
        # same path, the opponents' times stay): lost (clipped low) at the fastest speed, lost at all
        m_fast, lost = 0.0, False
        if every and nvr > 1:
            m_fast = _margin_bc(bx, by, cx, cy, VR[kfast], t_ab, end_bc, tn, ball, opp, rob, tbuf)
            lost = m_fast <= -MARGIN_CAP
        for k in range(nvr):
            row = out[base + k]
            if k > 0:
                row[:] = r0
            vr = VR[k] if every else VR[ivr[n]]
            sw_r = ball[2] * vr
            t_bc, row[5] = _ball_time_speed(vr, sw_r, ball[0], ball[1], lbc)
            t_c = min(t_ab + t_bc, 10.0)
            if lost:  # lost at the fastest redirect: lost at every slower one
                row[7] = -MARGIN_CAP
            elif every and k == kfast:
                row[7] = m_fast
            else:
                row[7] = _margin_bc(bx, by, cx, cy, vr, t_ab, end_bc, tn, ball, opp, rob, tbuf)
            row[9] = _clip(shots[j, 3] - t_c)
            row[11] = t_c
            if keeper[0] >= 0.0:
                y_kick = _keeper_move(y1, tgt, t_c - t_ab, rob)
                if k > 0 and y_kick == y_last:  # the same spot at the kick as at the last speed
                    row[k0:k0 + N_KEEPER] = out[base + k - 1, k0:k0 + N_KEEPER]
                else:
                    _keeper_view(cx, cy, y_kick, tgt, shots[j], keeper, r_obs, ball, rob, shot_speed, row, k0)
                y_last = y_kick
            else:
                _no_keeper(shots[j], row, k0)
            p = 0.0
            for c in range(mix.shape[0]):
                z = min(max(zp[c] + _z_part(row, SPEED_COLS, c, w_raw, w_full, f_lo, f_hi), -40.0), 40.0)
                p += mix[c] / (1.0 + math.exp(-z))
            rated += 1
            # the rules on a rated candidate: no teammate in the ball's way, and (``arrive``) the
            # ball reaches B and C before it stops
            P[base + k] = p if clear >= min_clear and not (arrive and t_ab + t_bc >= 10.0) else -1.0
    return rated, ib.shape[0]


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _kernel_direct(a, C, ic, ivp, VP, shots, ball, opp, rob, keeper, goal, r_obs, shot_speed, ok_c, lo, hi, block2,
                   arrive, w_raw, w_sq, sq_idx, w0, f_lo, f_hi, mix, out, P):
    tbuf = np.empty(SAMPLES)
    goal_y = 0.5 * (goal[1] + goal[2])
    k0 = 8
    rated = 0
    for n in range(ic.shape[0]):
        j = ic[n]
        cx, cy = C[j, 0], C[j, 1]
        lac = math.sqrt((cx - a[0]) ** 2 + (cy - a[1]) ** 2)
        if not (ok_c[j] and lo <= lac <= hi) or _blocked(opp, block2, a[0], a[1], cx, cy):
            P[n] = -1.0
            continue
        vp = VP[ivp[n]]
        sw = ball[2] * vp
        t_c = min(_ball_time(vp, sw, ball[0], ball[1], lac), 10.0)
        row = out[n]
        row[0] = _angle_at(cx, cy, a[0], a[1], shots[j, 1], shots[j, 2])
        row[1] = lac
        row[2] = _ball_speed(vp, sw, ball[0], ball[1], lac)
        row[3] = _clip(_leg_margin_raw(a[0], a[1], cx, cy, vp, ball, opp, rob, tbuf, -MARGIN_CAP, MARGIN_CAP))
        row[4] = shots[j, 0]
        row[5] = _clip(shots[j, 3] - t_c)
        row[6] = shots[j, 4]
        row[7] = t_c
        if keeper[0] >= 0.0:
            tgt = _keeper_target(keeper, goal_y, a[0], a[1], cx, cy)
            _keeper_view(cx, cy, _keeper_move(keeper[2], tgt, t_c, rob), tgt, shots[j], keeper, r_obs, ball, rob,
                         shot_speed, row, k0)
        else:
            _no_keeper(shots[j], row, k0)
        P[n] = -1.0 if arrive and t_c >= 10.0 else _logistic(row, w_raw, w_sq, sq_idx, w0, f_lo, f_hi, mix)
        rated += 1
    return rated


@nb.njit(cache=True, fastmath=FAST, error_model="numpy", inline="always")
def _in_area(area, x, y, m):
    """Whether (x, y) lies in either defence area grown by ``m`` (``area``: see ``field_areas``)."""
    dx = area[1] - abs(x)  # in front of the nearer goal line
    if area[0] > 0.5:
        ay = max(abs(y) - area[6], 0.0)
        return dx >= -m and dx * dx + ay * ay <= (area[5] + m) ** 2
    return dx >= -m and dx <= area[3] + m and abs(y) <= area[4] + m


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def spot_rules(P, start, others, area, m, clear2, acc, vmax, budget, centre, r_lo, r_hi, ok):
    """ok[i] = the rules of spot P[i]: inside the field lines by ``m``, out of both defence areas
    grown by ``m``, at least sqrt(``clear2``) from every robot of ``others``, reachable from
    ``start`` within ``budget`` [s] (trapezoid from rest: ``acc``, ``vmax``), and between ``r_lo``
    and ``r_hi`` from ``centre``. ``area``: ``field_areas(field)``."""
    hl, hw = area[1], area[2]
    d_acc = vmax * vmax / (2.0 * acc)
    for i in range(P.shape[0]):
        x, y = P[i, 0], P[i, 1]
        good = abs(x) <= hl - m and abs(y) <= hw - m
        if good:
            good = not _in_area(area, x, y, m)
        if good:
            r2 = (x - centre[0]) ** 2 + (y - centre[1]) ** 2
            good = r_lo * r_lo <= r2 <= r_hi * r_hi
        if good:
            d = math.sqrt((x - start[0]) ** 2 + (y - start[1]) ** 2)
            good = (math.sqrt(2.0 * d / acc) if d <= d_acc else vmax / acc + (d - d_acc) / vmax) <= budget
        j = 0
        while good and j < others.shape[0]:
            good = (x - others[j, 0]) ** 2 + (y - others[j, 1]) ** 2 >= clear2
            j += 1
        ok[i] = good


def field_areas(field) -> np.ndarray:
    """The field's lines and defence areas as ``spot_rules`` takes them: (1 for arc-shaped defence
    areas else 0, half length, half width, rectangle depth, rectangle half width, arc radius, half
    the arc's stretch) [m]."""
    return np.array([1.0 if field.defense_shape == "arc" else 0.0, field.half_length, field.half_width,
                     field.defense_depth, 0.5 * field.defense_width, field.defense_radius,
                     0.5 * field.defense_stretch])


@nb.njit(cache=True, fastmath=FAST, error_model="numpy")
def _keeper_index(area, opp, m, gx, gy):
    """The opponent nearest to (gx, gy) inside their defence area grown by ``m``, or -1."""
    best, k = _INF, -1
    for j in range(opp.shape[0]):
        if opp[j, 0] > 0.0 and _in_area(area, opp[j, 0], opp[j, 1], m):
            d = (opp[j, 0] - gx) ** 2 + (opp[j, 1] - gy) ** 2
            if d < best:
                best, k = d, j
    return k


class Scene:
    """The fixed part of a rating: goal, opponents, ball and opponent figures, as kernel arrays."""

    def __init__(self, field, opponents, ball, opponent_profile, our_profile, shot_speed: float,
                 post_margin: float = 0.05) -> None:
        right, left = field.their_goal_posts()
        self.goal = np.array([field.half_length, right[1] + post_margin, left[1] - post_margin], dtype=float)
        self.r_obs = float(our_profile.radius + ball.radius)
        self.ball = np.array([ball.acc_slide, ball.acc_roll, ball.k_switch], dtype=float)
        #: reach [m], acceleration [m/s^2], top speed [m/s], receiver's stop length [m]
        self.rob = np.array([opponent_profile.radius + ball.radius, opponent_profile.acceleration,
                             opponent_profile.max_speed, our_profile.radius], dtype=float)
        self.shot_speed = float(shot_speed)
        self.area = field_areas(field)
        self._keeper_static = (0.5 * field.goal_width, float(field.their_goal[0]), float(field.their_goal[1]),
                               float(opponent_profile.radius))
        self._set_opponents(opponents)

    def _set_opponents(self, opponents) -> None:
        self.opp = np.ascontiguousarray(np.asarray(opponents, dtype=float).reshape(-1, 2))
        half, gx, gy, radius = self._keeper_static
        k = _keeper_index(self.area, self.opp, radius, gx, gy)
        #: the keeper: (index or -1, its line's x, its y, the goal's half width, the goal line's x) [m]
        self.keeper = np.array([-1.0, gx, gy, half, gx]) if k < 0 else \
            np.array([k, min(self.opp[k, 0], gx - 1e-3), self.opp[k, 1], half, gx])

    def with_opponents(self, opponents) -> Scene:
        """The same scene with the opponents at ``opponents`` (the rest shared, not copied)."""
        s = object.__new__(Scene)
        s.__dict__.update(self.__dict__)
        s._set_opponents(opponents)
        return s


def _pts(x, n=None) -> np.ndarray:
    p = np.ascontiguousarray(np.asarray(x, dtype=float).reshape(-1, 2))
    return p if n is None else np.ascontiguousarray(np.broadcast_to(p, (n, 2)))


def _speeds(v, n) -> np.ndarray:
    return np.ascontiguousarray(np.broadcast_to(np.asarray(v, dtype=float), (n,)))


def shot_terms(scene: Scene, c) -> np.ndarray:
    """(M, 9 + 2 len(opponents)) per spot of C (M, 2): open angle [rad], aim point [m] (2), raw
    keeper margin [s] (for a shot at time 0), shot distance [m], then what the keeper features
    start from (the direction of the goal's middle [rad], how many open intervals the opponents
    but the keeper leave, those intervals [rad]); shared by every candidate with that spot."""
    c = _pts(c)
    out = np.empty((c.shape[0], 9 + 2 * scene.opp.shape[0]))
    _shots(c, scene.shot_speed, scene.goal, scene.opp, int(scene.keeper[0]), scene.r_obs, scene.ball, scene.rob, out)
    return out


def _weights(model, n_raw: int):
    """The kernels' (w_raw (K, F), w_sq (K, Q), sq_idx, w0 (K,), feature low (K, F), high (K, F),
    mixture weights (K,)) of a ``PlayModel`` or ``PlayMix`` (no model: P = 0.5)."""
    if model is None:
        return (np.zeros((1, n_raw)), np.zeros((1, 0)), np.zeros(0, dtype=np.int64), np.zeros(1),
                np.full((1, n_raw), -np.inf), np.full((1, n_raw), np.inf), np.ones(1))
    cached = getattr(model, "_kernel_weights", None)
    if cached is not None:
        return cached
    comps = model.components if hasattr(model, "components") else (model,)
    mix = model.weights if hasattr(model, "components") else np.ones(1)
    out = (np.ascontiguousarray([c.w_raw for c in comps]), np.ascontiguousarray([c.w_sq for c in comps]).reshape(
        len(comps), -1), comps[0].sq_idx, np.array([c.w0 for c in comps]), np.ascontiguousarray([c.lo for c in comps]),
        np.ascontiguousarray([c.hi for c in comps]), np.ascontiguousarray(mix, dtype=float))
    object.__setattr__(model, "_kernel_weights", out)
    return out


def rate_123(scene: Scene, a, b_spots, c_spots, ib, ic, ivp, ivr, pass_speeds, redirect_speeds, *, model=None,
             ok_b=None, ok_c=None, legs=(0.0, np.inf), min_clear: float = 0.0, shots: np.ndarray | None = None,
             arrive: bool = False, block: float = 0.0, limit: int | None = None):
    """(P (N,), features (N, len(FEATURES_123)), rated) of N candidates: B at ``b_spots[ib[n]]``, C at
    ``c_spots[ic[n]]``, A's kick ``pass_speeds[ivp[n]]``, B's ``redirect_speeds[ivr[n]]`` [m/s]; with
    an empty ``ivr``, every (ib, ic, ivp) at every redirect speed (N = len(ib) x len(redirect_speeds),
    candidate n x len(redirect_speeds) + k at ``redirect_speeds[k]``).

    ``model``: a ``success_model.PlayModel`` of the 1-2-3 shoot (None: P is 0.5). A candidate whose
    spot is not allowed (``ok_b``/``ok_c`` False) or whose leg lies outside ``legs`` [m] gets
    P = -1 and no features (its row is undefined); one whose ``own_clearance`` is below
    ``min_clear`` [m] (a teammate in the ball's way) gets P = -1 with its features; so does, without
    features, one with an opponent within ``block`` [m] of either pass (it stands in the ball's way).
    ``rated``: how many candidates had their features and P computed; with ``limit``, pairs stop
    being rated once at least that many were (the rest get P = -1, unrated), and a fourth value is
    returned: how many of the (ib, ic, ivp) entries were looked at."""
    b_spots, c_spots = _pts(b_spots), _pts(c_spots)
    idx = [np.ascontiguousarray(v, dtype=np.int64) for v in (ib, ic, ivp, ivr)]
    redirect_speeds = np.ascontiguousarray(redirect_speeds, dtype=float).reshape(-1)
    n = idx[0].shape[0] * (redirect_speeds.shape[0] if idx[3].shape[0] == 0 else 1)
    shots = shot_terms(scene, c_spots) if shots is None else shots
    ok_b = np.ones(b_spots.shape[0], dtype=np.bool_) if ok_b is None else np.ascontiguousarray(ok_b, dtype=np.bool_)
    ok_c = np.ones(c_spots.shape[0], dtype=np.bool_) if ok_c is None else np.ascontiguousarray(ok_c, dtype=np.bool_)
    out = np.empty((n, len(FEATURES_123)))
    P = np.empty(n)
    rated, looked = _kernel_123(np.asarray(a, dtype=float).reshape(2), b_spots, c_spots, *idx,
                np.ascontiguousarray(pass_speeds, dtype=float).reshape(-1),
                redirect_speeds, shots, scene.ball, scene.opp,
                scene.rob, scene.keeper, scene.goal, scene.r_obs, scene.shot_speed, ok_b, ok_c, float(legs[0]), float(legs[1]),
                        float(min_clear), float(block) ** 2, bool(arrive), _INT_MAX if limit is None else int(limit),
                        *_weights(model, len(FEATURES_123)), out, P)
    return (P, out, int(rated)) if limit is None else (P, out, int(rated), int(looked))


def rate_direct(scene: Scene, a, c_spots, ic, ivp, pass_speeds, *, model=None, ok_c=None, legs=(0.0, np.inf),
                shots: np.ndarray | None = None, arrive: bool = False, block: float = 0.0):
    """(P (N,), features (N, len(FEATURES_DIRECT)), rated) of N direct passes to ``c_spots[ic[n]]`` at
    ``pass_speeds[ivp[n]]`` (as ``rate_123``)."""
    c_spots = _pts(c_spots)
    ic = np.ascontiguousarray(ic, dtype=np.int64)
    ivp = np.ascontiguousarray(ivp, dtype=np.int64)
    n = ic.shape[0]
    shots = shot_terms(scene, c_spots) if shots is None else shots
    ok_c = np.ones(c_spots.shape[0], dtype=np.bool_) if ok_c is None else np.ascontiguousarray(ok_c, dtype=np.bool_)
    out = np.empty((n, len(FEATURES_DIRECT)))
    P = np.empty(n)
    rated = _kernel_direct(np.asarray(a, dtype=float).reshape(2), c_spots, ic, ivp,
                   np.ascontiguousarray(pass_speeds, dtype=float).reshape(-1), shots, scene.ball, scene.opp, scene.rob,
                           scene.keeper, scene.goal, scene.r_obs, scene.shot_speed, ok_c, float(legs[0]), float(legs[1]),
                           float(block) ** 2, bool(arrive), *_weights(model, len(FEATURES_DIRECT)), out, P)
    return P, out, int(rated)


def features_123(scene: Scene, a, b, c, pass_speed, redirect_speed) -> np.ndarray:
    """(N, len(FEATURES_123)) for N candidates (b, c (N, 2) or one of them (2,) [m]; speeds [m/s],
    scalars or (N,))."""
    b, c = _pts(b), _pts(c)
    n = max(b.shape[0], c.shape[0])
    b, c = _pts(b, n), _pts(c, n)
    idx = np.arange(n)
    return rate_123(scene, a, b, c, idx, idx, idx, idx, _speeds(pass_speed, n), _speeds(redirect_speed, n))[1]


def features_direct(scene: Scene, a, c, pass_speed) -> np.ndarray:
    """(N, len(FEATURES_DIRECT)) for N candidate spots of C (N, 2) [m]."""
    c = _pts(c)
    n = c.shape[0]
    idx = np.arange(n)
    return rate_direct(scene, a, c, idx, idx, _speeds(pass_speed, n))[1]
