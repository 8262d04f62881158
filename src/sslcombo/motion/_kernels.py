"""Compiled (numba) kernels of the motion package: bang-bang profiles, the 2D split, avoidance checks.

Everything compiled in ``sslcombo.motion`` lives in this one file: numba's disk cache
(``cache=True``) is keyed on the file of the function it compiles, so a cached kernel that
called a kernel of another module would keep running a stale copy of it after that module
changed. Nothing here calls compiled code outside this file. The Python entry points (input
checks, trajectories) are ``bangbang`` and ``avoidance``.

**1D profile, scaled.** An axis that gets the share ``1/z`` of the limits (``z >= 1``) moves
like an axis with the full limits over ``z`` times the distance from ``z`` times the velocity,
in the same time (``x = y / z``): ``T(s, v0; V/z, A/z, B/z) = T(z s, z v0; V, A, B)``. So every
profile is computed with the full limits, from the constants of ``_lims`` (reciprocals, so the
hot path multiplies instead of dividing), and accelerations are divided by ``z`` at the end.
``_axis`` also returns ``q = D dT/dD + U dT/dU`` (scaled distance and velocity), from which
``dT/dz = q / z``: the slope Newton's method needs.

**The split.** The x axis gets ``cos(alpha)``, y ``sin(alpha)``; the kernels carry
``tau = tan(alpha)`` in ``[TAU_MIN, TAU_MAX] = [e^-40, e^40]``, so ``z_x = sqrt(1 + tau^2)``
and ``z_y = z_x / tau``, without transcendental functions. The duration is
``f(tau) = max(t_x, t_y)``; ``_sync_tau`` returns the split that minimises it:

* An axis' time is non-decreasing in ``z`` (fewer limits, never faster) except on one
  segment: moving towards its target at ``u > 0`` over distance ``d`` with ``u V < B d``, the
  time is ``u z / B + d z / V - u^2 z^2 / (2 B V)`` while the axis is over its scaled cap and
  does not have to stop first -- concave in ``z``, rising to ``z_m = (u V + d B) / u^2`` and
  falling to ``z* = 2 B d / u^2``, where the axis brakes exactly onto its target and takes
  ``2 d / u``; beyond ``z*`` it overshoots and the time rises again. (``_dip``.)
* Outside those "dips" ``t_x`` rises with ``tau`` and ``t_y`` falls, so ``g = t_x - t_y`` has one
  crossing and ``f`` is smallest there; inside a dip ``f >= 2 d / u`` of that axis. The fast path
  is a safeguarded Newton iteration on ``g`` in ``w = log(tau)``; its crossing is the answer
  when it lies outside both dips' regions and no dip's bound ``2 d / u`` is below it (typically
  94 % of targets); otherwise every piece between the dips' breakpoints is examined
  (``_robust``): the endpoints, and the crossing of each piece on which the two axes' times move
  in opposite directions. The minimum can be at a breakpoint ``z*`` with the other axis done
  earlier: then the axes do not finish together (one brakes onto its target, the other waits).

**Many targets.** ``times_outer`` (robots x targets) and ``times_flat`` (element-wise) run the
first ``N_LOCKSTEP`` Newton steps for a block of targets in lockstep -- a branch-free loop over
the block that LLVM vectorises, left early once every target of the block is done -- then
finish each target with the scalar code. ``times_robot_below`` also takes a limit per target and
gives up on a target (+inf) once ``_lower``, a bound from the axes' times at any evaluated split,
puts it above its limit. A target's
state freezes once it has converged, and no operation here is contracted or reordered (no
fast-math), so a target's result is bit for bit the one of the scalar ``_sync_tau`` used by
``Trajectory2D.plan``.
"""

from __future__ import annotations

import math

import numpy as np
from numba import njit

#: tan(alpha) range of the split: shares down to ~4e-18 of the limits (log(tan) in [-40, 40])
W_RANGE = 40.0
TAU_MIN = math.exp(-W_RANGE)
TAU_MAX = math.exp(W_RANGE)
#: at most this many steps of the search for one crossing (Newton, bisection when it stalls)
ALPHA_ITERATIONS = 64
#: the axes agree to this fraction of the duration at a crossing
SYNC_TOL = 1e-10
#: a Newton step moves log(tan(alpha)) by at most this much
MAX_STEP = 1.5
#: Newton steps run in lockstep over a block of targets before each finishes on its own
N_LOCKSTEP = 6
#: targets per block of the many-target kernels
BLOCK = 64
#: a block with fewer targets than this is done one target at a time (the lockstep would waste lanes)
SCALAR_BELOW = 12

_INF = math.inf
_OPT = dict(cache=True, error_model="numpy")


# -- 1D ------------------------------------------------------------------------------------------
@njit(inline="always", **_OPT)
def _lims(vmax, acc, brake):
    """Constants of one set of limits: (V, A, B, 1/V, 1/A, 1/B, 2AB/(A+B), B/(A+B))."""
    return (vmax, acc, brake, 1.0 / vmax, 1.0 / acc, 1.0 / brake, 2.0 * acc * brake / (acc + brake),
            brake / (acc + brake))


@njit(inline="always", **_OPT)
def _axis(s, v0, z, L):
    """The time-optimal profile over signed distance ``s`` from ``v0`` with the limits ``L`` / ``z``.

    Returns (t0, t1, t2, t3, a0, a1, a3, q): durations [s] of stop, speed change, cruise and
    brake, the *scaled* accelerations of segments 0, 1, 3 (divide by ``z`` for the real ones)
    and the slope ``q`` (``dT/dz = q / z``).
    """
    V, A, B, iV, iA, iB, kd, kw = L
    S = z * s
    U = z * v0
    # work in the direction of the target (d >= 0); at s == 0 use the direction of motion
    if S > 0.0:
        direction = 1.0
    elif S < 0.0:
        direction = -1.0
    elif U >= 0.0:
        direction = 1.0
    else:
        direction = -1.0
    d = S * direction
    u = U * direction
    au = abs(u)
    d_stop = 0.5 * u * au * iB  # signed stopping distance along the target direction
    stop = u < 0.0 or d_stop > d  # moving away, or too fast to stop in time: stop first
    r = d - d_stop  # remaining signed distance once at rest
    t0 = au * iB if stop else 0.0
    a0 = (-B if U > 0.0 else B) if stop else 0.0
    w = 0.0 if stop else u  # speed (>= 0) when the direct part starts
    dist = abs(r) if stop else d  # its distance
    back = stop and r < 0.0
    dir2 = -direction if back else direction
    # direct part: reach v_top (accelerate, or brake when over the cap), cruise, brake
    vp = math.sqrt(max(kd * dist + kw * w * w, 0.0))
    capped = vp > V or w > V
    v_top = V if capped else vp
    up = w <= v_top
    t1 = (v_top - w) * iA if up else (w - v_top) * iB
    a1 = A * dir2 if up else -B * dir2
    d1 = 0.5 * (v_top + w) * t1
    t3 = v_top * iB
    d3 = 0.5 * v_top * t3
    t2 = max(dist - d1 - d3, 0.0) * iV if capped else 0.0
    # slope: D dT/dD + U dT/dU of the branch taken
    if stop:
        num = (d - u * au * iB) * (-1.0 if back else 1.0) + au * iB * v_top
    elif up:
        num = d + u * (u - v_top) * iA
    else:
        num = d - u * (u - v_top) * iB
    q = num / v_top if v_top > 0.0 else au * iB
    return t0, t1, t2, t3, a0, a1, -B * dir2, q


@njit(inline="always", **_OPT)
def _tq(s, v0, z, L):
    """(duration [s], slope q) of an axis with the share 1/z of the limits."""
    t0, t1, t2, t3, _, _, _, q = _axis(s, v0, z, L)
    return t0 + t1 + t2 + t3, q


@njit(**_OPT)
def profile_1d(s, v0, vmax, acc, brake):
    """(t0, t1, t2, t3, a0, a1, a3) of the 1D profile with the full limits (real accelerations)."""
    t0, t1, t2, t3, a0, a1, a3, _ = _axis(s, v0, 1.0, _lims(vmax, acc, brake))
    return t0, t1, t2, t3, a0, a1, a3


@njit(**_OPT)
def time_1d_flat(s, v0, vmax, acc, brake, out):
    """Durations [s] of the 1D profiles, element-wise over flat arrays."""
    for i in range(out.size):
        out[i] = _tq(s[i], v0[i], 1.0, _lims(vmax[i], acc[i], brake[i]))[0]


@njit(inline="always", **_OPT)
def _state_1d(s, v0, z, L, t):
    """Offset [m] and velocity [m/s] at time ``t`` [s] on the profile with the share 1/z."""
    t0, t1, t2, t3, a0, a1, a3, _ = _axis(s, v0, z, L)
    p = 0.0
    v = v0
    start = 0.0
    for k in range(4):
        if k == 0:
            dur, a = t0, a0 / z
        elif k == 1:
            dur, a = t1, a1 / z
        elif k == 2:
            dur, a = t2, 0.0
        else:
            dur, a = t3, a3 / z
        tau = min(max(t - start, 0.0), dur)
        p += v * tau + 0.5 * a * tau * tau
        v += a * tau
        start += dur
    return p, v


@njit(**_OPT)
def state_1d(s, v0, vmax, acc, brake, t):
    """Offset [m] and velocity [m/s] ``t`` [s] into the 1D profile with the full limits."""
    return _state_1d(s, v0, 1.0, _lims(vmax, acc, brake), t)


# -- the split -----------------------------------------------------------------------------------
@njit(inline="always", **_OPT)
def _zs(tau):
    """z_x, z_y (inverse shares of x and y) for tan(alpha) = tau."""
    zx = math.sqrt(1.0 + tau * tau)
    return zx, zx / tau


@njit(inline="always", **_OPT)
def _eval(dx, dy, vx, vy, L, tau):
    """(t_x, t_y, a_x, a_y, 1 + tau^2) at the split tan(alpha) = tau.

    With ``w = log(tau)``: ``dt_x/dw = a_x / (1 + tau^2)`` and ``dt_y/dw = -a_y / (1 + tau^2)``
    (``dz_x/dw = z_x sin^2``, ``dz_y/dw = -z_y cos^2`` and ``dT/dz = q / z``).
    """
    t2 = tau * tau
    zx = math.sqrt(1.0 + t2)
    zy = zx / tau
    tx, qx = _tq(dx, vx, zx, L)
    ty, qy = _tq(dy, vy, zy, L)
    return tx, ty, t2 * qx, qy, 1.0 + t2


@njit(inline="always", **_OPT)
def _step(dx, dy, vx, vy, L, tau, lo, hi, s_old, s_cur, sg, done):
    """One step of the search for the crossing t_x = t_y in [lo, hi], where ``sg (t_x - t_y)`` rises.

    Evaluates at ``tau``; returns (next tau, lo, hi, s_old, s_cur, t_x, t_y, converged, done).
    The step is Newton's on ``4 tanh(G / 4)``, ``G = log(t_x / t_y)``, in ``w = log(tau)``: the
    same root and slope as ``G`` (so quadratic convergence), but the step is bounded far from it,
    where ``G`` is nearly linear in ``w`` and ``t_x - t_y`` nearly exponential (Newton on the
    difference crawls there at ~0.5 per step). ``tanh(G/4) = (s - 1) / (s + 1)`` with
    ``s = sqrt(t_x / t_y)``: no logarithm. The step is applied as ``tau (2 + d) / (2 - d)``
    (``exp(d)`` to third order). It bisects in ``log(tau)`` when Newton leaves the bracket or
    moves more than half the step before the last one (``rtsafe``'s rule: it stalls or cycles
    round a kink); while the end of the bracket on the crossing's side is still the range limit
    (never evaluated), Newton is not judged by that rule and the fallback moves ``tau`` by a
    factor of 8 towards it. ``done`` (converged, or the bracket has collapsed) freezes the
    state: a search that is done evaluates the same point again. Branch-free, for the lockstep.
    """
    tx, ty, ax, ay, k = _eval(dx, dy, vx, vy, L, tau)
    g = tx - ty
    conv = abs(g) <= SYNC_TOL * max(tx, ty) + 1e-15
    above = sg * g > 0.0
    hi2 = tau if above else hi
    lo2 = lo if above else tau
    den = ax * ty + ay * tx  # = t_x t_y (1 + tau^2) dG/dw
    good = sg * den > 0.0 and tx > 0.0 and ty > 0.0
    sr = math.sqrt(tx / ty) if good else 1.0
    d = -4.0 * (sr - 1.0) * tx * ty * k / ((sr + 1.0) * den) if good else 0.0
    d = min(max(d, -MAX_STEP), MAX_STEP)
    tn = tau * (2.0 + d) / (2.0 - d)
    # has the end of the bracket on the crossing's side been evaluated (not the range limit)?
    known = lo2 > TAU_MIN if above else hi2 < TAU_MAX
    newton = good and lo2 < tn and tn < hi2 and (2.0 * abs(d) <= s_old or not known)
    mid = math.sqrt(lo2 * hi2)
    tb = mid if known else (tau * 0.125 if above else tau * 8.0)
    tb = tb if lo2 < tb and tb < hi2 else mid
    tn = tn if newton else tb
    s_new = abs(d) if newton else _INF
    now_done = conv or hi2 <= lo2 * (1.0 + 1e-12)
    tn = tau if (done or now_done) else tn
    return (tn, lo if done else lo2, hi if done else hi2, s_old if done else s_cur, s_cur if done else s_new,
            tx, ty, conv, done or now_done)


@njit(inline="always", **_OPT)
def _start(dx, dy, vx, vy, L):
    """First guess of tan(alpha): the ratio of the axes' distances to go, counting a stop.

    Per axis ``|s - v|v| / 2B| + v^2 / 2B`` (where it comes to rest, plus the braking distance):
    from rest it is ``|dy| / |dx|``, the exact split. Clamped to the range.
    """
    h = 0.5 * L[5]
    ex = abs(dx - vx * abs(vx) * h) + vx * vx * h
    ey = abs(dy - vy * abs(vy) * h) + vy * vy * h
    tau = ey / ex if ex > 0.0 else TAU_MAX
    return min(max(tau, TAU_MIN), TAU_MAX)


@njit(inline="always", **_OPT)
def _dip(s, v0, V, B):
    """(z_m, z*, 2d/u) of an axis' dip (see the module docstring), or (0, 0, inf) without one."""
    u = v0 if s > 0.0 else -v0
    d = abs(s)
    if not (s != 0.0 and u > 0.0 and u * V < B * d and 2.0 * B * d > u * u):
        return 0.0, 0.0, _INF
    iu2 = 1.0 / (u * u)
    return (u * V + d * B) * iu2, 2.0 * B * d * iu2, 2.0 * d / u


@njit(inline="always", **_OPT)
def _tau_x(z):
    """tan(alpha) at which x's inverse share is z (clamped)."""
    return TAU_MIN if z <= 1.0 else min(max(math.sqrt(z * z - 1.0), TAU_MIN), TAU_MAX)


@njit(inline="always", **_OPT)
def _tau_y(z):
    """tan(alpha) at which y's inverse share is z (clamped)."""
    return TAU_MAX if z <= 1.0 else min(max(1.0 / math.sqrt(z * z - 1.0), TAU_MIN), TAU_MAX)


@njit(**_OPT)
def _search(dx, dy, vx, vy, L, tau, lo, hi, s_old, s_cur, sg, it0):
    """``_step`` from iteration ``it0`` until done; (tau, t_x, t_y, converged) of the last evaluation."""
    tx = _INF
    ty = _INF
    conv = False
    t_ev = tau
    for _ in range(it0, ALPHA_ITERATIONS):
        t_ev = tau
        tau, lo, hi, s_old, s_cur, tx, ty, conv, done = _step(dx, dy, vx, vy, L, tau, lo, hi, s_old, s_cur, sg,
                                                              False)
        if done:
            break
    return t_ev, tx, ty, conv


@njit(inline="always", **_OPT)
def _insert(W, n, x):
    """Insert ``x`` into the ascending ``W[:n]``; returns n + 1."""
    j = n
    while j > 0 and W[j - 1] > x:
        W[j] = W[j - 1]
        j -= 1
    W[j] = x
    return n + 1


@njit(**_OPT)
def _robust(dx, dy, vx, vy, L, best_tau, best_t, fast_tau, fast_ok):
    """The minimum of max(t_x, t_y) over every piece between the dips' breakpoints (rare path).

    ``best_tau``, ``best_t``: the best split so far and its duration; ``fast_tau`` the fast
    search's crossing (``fast_ok``: it converged). On a piece where t_x and t_y move in opposite
    directions the minimum is their crossing (one at most), else at an end. Pieces are skipped
    when a bound says they cannot beat the best: inside x's dip region ``f >= 2 d_x / u_x``
    (likewise y), or the crossing of the piece is the fast search's. Ends are evaluated lazily.
    """
    zxm, zxs, bx = _dip(dx, vx, L[0], L[2])
    zym, zys, by = _dip(dy, vy, L[0], L[2])
    # one scratch array, no sort call (for so few points numpy's sort costs more than the rest):
    # W[:n] the breakpoints in ascending order, W[6 + e], W[12 + e] t_x, t_y at breakpoint e
    W = np.empty(18)
    W[0] = TAU_MIN
    W[1] = TAU_MAX
    n = 2
    xa = xb = ya = yb = 2.0 * TAU_MAX  # x: falling part [xa, xb], region f >= bx from xa on
    # the kink z* is approached from inside the dip (z* (1 - 1e-12)): just beyond it the axis
    # overshoots and its time rises like the square root of the overshoot, so a rounding error
    # in tau would cost ~1e-7 of the duration there, against ~1e-12 on this side
    if bx < _INF:
        xa = _tau_x(zxm)
        xb = _tau_x(zxs * (1.0 - 1e-12))
        n = _insert(W, _insert(W, n, xa), xb)
    if by < _INF:  # y: rising part [ya, yb], region f >= by up to yb
        ya = _tau_y(zys * (1.0 - 1e-12))
        yb = _tau_y(zym)
        n = _insert(W, _insert(W, n, ya), yb)
    for e in range(n):
        W[6 + e] = np.nan
        W[12 + e] = np.nan
    for i in range(n - 1):
        a = W[i]
        b = W[i + 1]
        if not b > a:
            continue
        m = math.sqrt(a * b)
        lb = bx if m > xa else 0.0
        if by < _INF and m < yb:
            lb = max(lb, by)
        if lb >= best_t:
            continue
        dirx = -1.0 if xa < m < xb else 1.0  # t_x falls inside its dip's falling part
        diry = 1.0 if ya < m < yb else -1.0  # t_y rises inside its own
        if dirx != diry and fast_ok and a <= fast_tau <= b:
            continue  # the fast search's crossing is this piece's minimum
        for e in (i, i + 1):
            if not W[6 + e] == W[6 + e]:
                tx, ty, _, _, _ = _eval(dx, dy, vx, vy, L, W[e])
                W[6 + e] = tx
                W[12 + e] = ty
                if max(tx, ty) < best_t:
                    best_t = max(tx, ty)
                    best_tau = W[e]
        if dirx == diry:  # both the same way: the minimum of the piece is at an end
            continue
        ga = W[6 + i] - W[12 + i]
        gb = W[7 + i] - W[13 + i]
        if not (dirx * ga <= 0.0 < dirx * gb):
            continue
        if max(min(W[6 + i], W[7 + i]), min(W[12 + i], W[13 + i])) >= best_t:
            continue  # the crossing cannot beat the best so far
        la = math.log(a)
        lb = math.log(b)
        t0 = math.exp((la * gb - lb * ga) / (gb - ga))
        if not a < t0 < b:
            t0 = m
        t_ev, tx, ty, _ = _search(dx, dy, vx, vy, L, t0, a, b, _INF, _INF, dirx, 0)
        if max(tx, ty) < best_t:
            best_t = max(tx, ty)
            best_tau = t_ev
    return best_tau


@njit(inline="always", **_OPT)
def _fast_ok(dx, dy, vx, vy, L, tau, T):
    """True when the crossing at ``tau`` (duration ``T``) is the minimum: outside both dips' regions.

    For each axis with a dip: ``T <= 2 d / u`` and ``z(tau) <= z_m`` (written without divisions).
    """
    V = L[0]
    B = L[2]
    t2 = tau * tau
    ok = True
    ux = vx if dx > 0.0 else -vx
    ax = abs(dx)
    if dx != 0.0 and ux > 0.0 and ux * V < B * ax and 2.0 * B * ax > ux * ux:
        m = ux * V + ax * B
        ok = ok and T * ux <= 2.0 * ax and (1.0 + t2) * (ux * ux) * (ux * ux) <= m * m
    uy = vy if dy > 0.0 else -vy
    ay = abs(dy)
    if dy != 0.0 and uy > 0.0 and uy * V < B * ay and 2.0 * B * ay > uy * uy:
        m = uy * V + ay * B
        ok = ok and T * uy <= 2.0 * ay and (1.0 + t2) * (uy * uy) * (uy * uy) <= t2 * m * m
    return ok


@njit(inline="always", **_OPT)
def _idle(dx, dy, vx, vy):
    """0: both axes have something to do; 1: x has nothing (dx = vx = 0); 2: y; 3: neither."""
    return (1 if dx == 0.0 and vx == 0.0 else 0) + (2 if dy == 0.0 and vy == 0.0 else 0)


@njit(**_OPT)
def _finish(dx, dy, vx, vy, L, tau, lo, hi, s_old, s_cur, it0, t_ev, tx, ty, conv, done):
    """The split tan(alpha), from the state of the fast search after ``it0`` steps."""
    idle = _idle(dx, dy, vx, vy)
    if idle == 3:
        return 1.0
    if idle != 0:
        return _robust(dx, dy, vx, vy, L, 1.0, _INF, 1.0, False)
    if not done:
        t_ev, tx, ty, conv = _search(dx, dy, vx, vy, L, tau, lo, hi, s_old, s_cur, 1.0, it0)
    T = max(tx, ty)
    if conv and _fast_ok(dx, dy, vx, vy, L, t_ev, T):
        return t_ev
    return _robust(dx, dy, vx, vy, L, t_ev, T, t_ev, conv)


@njit(**_OPT)
def _sync_tau(dx, dy, vx, vy, L):
    """tan(alpha) of the fastest split for offset (dx, dy) [m], velocity (vx, vy), limits ``L``."""
    tau = _start(dx, dy, vx, vy, L)
    if _idle(dx, dy, vx, vy) != 0:
        return _finish(dx, dy, vx, vy, L, tau, TAU_MIN, TAU_MAX, _INF, _INF, 0, tau, _INF, _INF, False, True)
    t_ev, tx, ty, conv = _search(dx, dy, vx, vy, L, tau, TAU_MIN, TAU_MAX, _INF, _INF, 1.0, 0)
    return _finish(dx, dy, vx, vy, L, tau, TAU_MIN, TAU_MAX, _INF, _INF, 0, t_ev, tx, ty, conv, True)


@njit(inline="always", **_OPT)
def _time_at(dx, dy, vx, vy, L, tau):
    """max(t_x, t_y) [s] at the split tan(alpha) = tau."""
    zx, zy = _zs(tau)
    return max(_tq(dx, vx, zx, L)[0], _tq(dy, vy, zy, L)[0])


@njit(**_OPT)
def synced_time(dx, dy, vx, vy, vmax, acc, brake):
    """Duration [s] of the fastest synchronised trajectory (the scalar path)."""
    L = _lims(vmax, acc, brake)
    return _time_at(dx, dy, vx, vy, L, _sync_tau(dx, dy, vx, vy, L))


@njit(**_OPT)
def plan_2d(dx, dy, vx, vy, vmax, acc, brake):
    """(tan(alpha), x profile, y profile) of the trajectory; profiles as ``profile_1d``'s."""
    L = _lims(vmax, acc, brake)
    tau = _sync_tau(dx, dy, vx, vy, L)
    zx, zy = _zs(tau)
    x0, x1, x2, x3, xa0, xa1, xa3, _ = _axis(dx, vx, zx, L)
    y0, y1, y2, y3, ya0, ya1, ya3, _ = _axis(dy, vy, zy, L)
    return (tau, (x0, x1, x2, x3, xa0 / zx, xa1 / zx, xa3 / zx), (y0, y1, y2, y3, ya0 / zy, ya1 / zy, ya3 / zy))


# -- many targets --------------------------------------------------------------------------------
# A block's inputs and search states are rows of two flat arrays (one base pointer each, rows at
# constant offsets, a constant trip count): that is what lets LLVM prove the lanes independent
# and vectorise the lockstep loop (with one array per quantity it gives up on the alias checks).
_IN_ROWS = 12  # dx, dy, vx, vy, then the 8 constants of _lims
_ST_ROWS = 11  # tau, lo, hi, s_old, s_cur, tau evaluated, t_x, t_y, done, converged, above the limit


@njit(**_OPT)
def _lockstep(IN, ST):
    """One ``_step`` for each of the BLOCK lanes (vectorised)."""
    for j in range(BLOCK):
        L = (IN[4 * BLOCK + j], IN[5 * BLOCK + j], IN[6 * BLOCK + j], IN[7 * BLOCK + j], IN[8 * BLOCK + j],
             IN[9 * BLOCK + j], IN[10 * BLOCK + j], IN[11 * BLOCK + j])
        ST[5 * BLOCK + j] = ST[j]
        tn, lo, hi, so, sc, tx, ty, conv, done = _step(
            IN[j], IN[BLOCK + j], IN[2 * BLOCK + j], IN[3 * BLOCK + j], L, ST[j], ST[BLOCK + j], ST[2 * BLOCK + j],
            ST[3 * BLOCK + j], ST[4 * BLOCK + j], 1.0, ST[8 * BLOCK + j] != 0.0)
        ST[j] = tn
        ST[BLOCK + j] = lo
        ST[2 * BLOCK + j] = hi
        ST[3 * BLOCK + j] = so
        ST[4 * BLOCK + j] = sc
        ST[6 * BLOCK + j] = tx
        ST[7 * BLOCK + j] = ty
        ST[8 * BLOCK + j] = 1.0 if done else 0.0
        ST[9 * BLOCK + j] = 1.0 if conv else 0.0


@njit(inline="always", **_OPT)
def _all_done(ST, n):
    """True when the search of each of the first ``n`` lanes is done."""
    for j in range(n):
        if ST[8 * BLOCK + j] == 0.0:
            return False
    return True


@njit(inline="always", **_OPT)
def _lower(dx, dy, vx, vy, L, tx, ty):
    """A lower bound of the duration [s] from the axes' times t_x, t_y at any one split.

    For splits giving x a smaller share than that one, t_x is at least min(t_x, 2 d_x / u_x of a
    dip) (an axis' time only falls inside its dip, down to 2 d / u at its end; see the module
    docstring); for the others, t_y likewise. So every split's max(t_x, t_y) is at least the
    smaller of the two.
    """
    bx = _dip(dx, vx, L[0], L[2])[2]
    by = _dip(dy, vy, L[0], L[2])[2]
    return min(min(tx, bx), min(ty, by))


@njit(inline="always", **_OPT)
def _prune(IN, ST, n, o0, lim, slack):
    """Mark (done, above the limit) the lanes whose lower bound ``_lower`` has lb (1 - slack) > lim."""
    for j in range(n):
        if ST[10 * BLOCK + j] == 0.0:
            L = (IN[4 * BLOCK + j], IN[5 * BLOCK + j], IN[6 * BLOCK + j], IN[7 * BLOCK + j], IN[8 * BLOCK + j],
                 IN[9 * BLOCK + j], IN[10 * BLOCK + j], IN[11 * BLOCK + j])
            lb = _lower(IN[j], IN[BLOCK + j], IN[2 * BLOCK + j], IN[3 * BLOCK + j], L, ST[6 * BLOCK + j],
                        ST[7 * BLOCK + j])
            if lb * (1.0 - slack) > lim[o0 + j]:
                ST[8 * BLOCK + j] = 1.0
                ST[10 * BLOCK + j] = 1.0


@njit(**_OPT)
def _block(IN, ST, n, out, o0, lim, slack):
    """Durations [s] of the first ``n`` lanes of a block into ``out[o0:o0 + n]``.

    ``IN`` holds every lane's inputs (lanes from ``n`` on: any valid padding). ``N_LOCKSTEP``
    lockstep steps, then each lane finishes with the scalar code (under ``SCALAR_BELOW`` targets:
    the scalar code alone). The result is
    ``_time_at(..., _sync_tau(...))`` of each target, bit for bit: a search that is done is
    frozen, so its last evaluation is the one the scalar search stopped at.

    With limits (``lim`` aligned with ``out``; none when empty), a lane whose ``_lower`` bound
    after a lockstep step has lb (1 - slack) > lim gets +inf instead: it stops there (frozen as
    done), and skips the scalar finish.
    """
    if n < SCALAR_BELOW:
        for j in range(n):
            L = (IN[4 * BLOCK + j], IN[5 * BLOCK + j], IN[6 * BLOCK + j], IN[7 * BLOCK + j], IN[8 * BLOCK + j],
                 IN[9 * BLOCK + j], IN[10 * BLOCK + j], IN[11 * BLOCK + j])
            dx, dy, vx, vy = IN[j], IN[BLOCK + j], IN[2 * BLOCK + j], IN[3 * BLOCK + j]
            out[o0 + j] = _time_at(dx, dy, vx, vy, L, _sync_tau(dx, dy, vx, vy, L))
        return
    for j in range(BLOCK):
        L = (IN[4 * BLOCK + j], IN[5 * BLOCK + j], IN[6 * BLOCK + j], IN[7 * BLOCK + j], IN[8 * BLOCK + j],
             IN[9 * BLOCK + j], IN[10 * BLOCK + j], IN[11 * BLOCK + j])
        ST[j] = _start(IN[j], IN[BLOCK + j], IN[2 * BLOCK + j], IN[3 * BLOCK + j], L)
        ST[BLOCK + j] = TAU_MIN
        ST[2 * BLOCK + j] = TAU_MAX
        ST[3 * BLOCK + j] = _INF
        ST[4 * BLOCK + j] = _INF
        ST[8 * BLOCK + j] = 0.0
        ST[10 * BLOCK + j] = 0.0
    bounded = lim.size > 0
    for it in range(N_LOCKSTEP):
        _lockstep(IN, ST)
        if bounded:
            _prune(IN, ST, n, o0, lim, slack)
        if _all_done(ST, n):
            break  # a lane that is done stays frozen: more steps would change nothing
    for j in range(n):
        if ST[10 * BLOCK + j] != 0.0:
            out[o0 + j] = _INF
            continue
        L = (IN[4 * BLOCK + j], IN[5 * BLOCK + j], IN[6 * BLOCK + j], IN[7 * BLOCK + j], IN[8 * BLOCK + j],
             IN[9 * BLOCK + j], IN[10 * BLOCK + j], IN[11 * BLOCK + j])
        dx, dy, vx, vy = IN[j], IN[BLOCK + j], IN[2 * BLOCK + j], IN[3 * BLOCK + j]
        t_ev, tx, ty = ST[5 * BLOCK + j], ST[6 * BLOCK + j], ST[7 * BLOCK + j]
        conv = ST[9 * BLOCK + j] != 0.0
        T = max(tx, ty)
        if conv and _idle(dx, dy, vx, vy) == 0 and _fast_ok(dx, dy, vx, vy, L, t_ev, T):
            out[o0 + j] = T
        else:
            tau = _finish(dx, dy, vx, vy, L, ST[j], ST[BLOCK + j], ST[2 * BLOCK + j], ST[3 * BLOCK + j],
                          ST[4 * BLOCK + j], N_LOCKSTEP, t_ev, tx, ty, conv, ST[8 * BLOCK + j] != 0.0)
            out[o0 + j] = _time_at(dx, dy, vx, vy, L, tau)


@njit(**_OPT)
def _robot_row(px, py, vx, vy, L, T, out, IN, ST, lim, slack):
    """Durations [s] out (N,) of one robot (limits ``L``) to the targets T (N, 2) (``lim``: see ``_block``)."""
    n_t = T.shape[0]
    for j in range(BLOCK):
        IN[2 * BLOCK + j] = vx
        IN[3 * BLOCK + j] = vy
        for m in range(8):
            IN[(4 + m) * BLOCK + j] = L[m]
    for i0 in range(0, n_t, BLOCK):
        n = min(BLOCK, n_t - i0)
        for j in range(BLOCK):
            IN[j] = T[i0 + j, 0] - px if j < n else 1.0
            IN[BLOCK + j] = T[i0 + j, 1] - py if j < n else 1.0
        _block(IN, ST, n, out, i0, lim, slack)


@njit(**_OPT)
def times_robot(px, py, vx, vy, vmax, acc, brake, T, out):
    """Durations [s] out (N,) of one robot (position, velocity, limits: scalars) to targets T (N, 2)."""
    _robot_row(px, py, vx, vy, _lims(vmax, acc, brake), T, out, np.empty(_IN_ROWS * BLOCK), np.empty(_ST_ROWS * BLOCK),
               np.empty(0), 0.0)


@njit(**_OPT)
def times_robot_below(px, py, vx, vy, vmax, acc, brake, T, lim, slack, out):
    """``times_robot``, except that out[i] = +inf where a lower bound of the duration, shrunk by
    (1 - slack), is above lim[i] (N,): the target then takes longer than lim[i], provided
    ``slack`` covers the bound's rounding. Elsewhere the duration, bit for bit."""
    _robot_row(px, py, vx, vy, _lims(vmax, acc, brake), T, out, np.empty(_IN_ROWS * BLOCK), np.empty(_ST_ROWS * BLOCK),
               lim, slack)


@njit(**_OPT)
def times_outer(P, V, VM, AC, BR, T, out):
    """Durations [s] out (K, N): robot k (P, V (K, 2); limits (K,)) to target T[i] (T (N, 2))."""
    IN = np.empty(_IN_ROWS * BLOCK)
    ST = np.empty(_ST_ROWS * BLOCK)
    no_lim = np.empty(0)
    for k in range(P.shape[0]):
        _robot_row(P[k, 0], P[k, 1], V[k, 0], V[k, 1], _lims(VM[k], AC[k], BR[k]), T, out[k], IN, ST, no_lim, 0.0)


@njit(**_OPT)
def times_flat(dx, dy, vx, vy, vmax, acc, brake, out):
    """Durations [s], element-wise over flat arrays (offsets, velocities, limits)."""
    n_t = out.size
    IN = np.empty(_IN_ROWS * BLOCK)
    ST = np.empty(_ST_ROWS * BLOCK)
    no_lim = np.empty(0)
    for i0 in range(0, n_t, BLOCK):
        n = min(BLOCK, n_t - i0)
        for j in range(BLOCK):
            i = i0 + j if j < n else i0  # padding lanes repeat the first target
            IN[j] = dx[i]
            IN[BLOCK + j] = dy[i]
            IN[2 * BLOCK + j] = vx[i]
            IN[3 * BLOCK + j] = vy[i]
            L = _lims(vmax[i], acc[i], brake[i])
            for m in range(8):
                IN[(4 + m) * BLOCK + j] = L[m]
        _block(IN, ST, n, out, i0, no_lim, 0.0)


@njit(**_OPT)
def times_scalar_flat(dx, dy, vx, vy, vmax, acc, brake, out):
    """The same durations one target at a time through ``synced_time`` (reference for the tests)."""
    for i in range(out.size):
        out[i] = synced_time(dx[i], dy[i], vx[i], vy[i], vmax[i], acc[i], brake[i])


# -- trajectory sampling -------------------------------------------------------------------------
@njit(**_OPT)
def state_2d(dx, dy, vx, vy, vmax, acc, brake, t):
    """Offset (x, y) [m] and velocity (x, y) [m/s] ``t`` [s] into the trajectory."""
    L = _lims(vmax, acc, brake)
    zx, zy = _zs(_sync_tau(dx, dy, vx, vy, L))
    px, vx1 = _state_1d(dx, vx, zx, L, t)
    py, vy1 = _state_1d(dy, vy, zy, L, t)
    return px, py, vx1, vy1


@njit(**_OPT)
def path_2d(dx, dy, vx, vy, vmax, acc, brake, ts, out):
    """Offsets [m] out (K, 2) of the trajectory at the times ts (K,) [s]."""
    L = _lims(vmax, acc, brake)
    zx, zy = _zs(_sync_tau(dx, dy, vx, vy, L))
    for i in range(ts.size):
        out[i, 0] = _state_1d(dx, vx, zx, L, ts[i])[0]
        out[i, 1] = _state_1d(dy, vy, zy, L, ts[i])[0]


@njit(**_OPT)
def vmax_for_duration(dx, dy, vx, vy, vmax, acc, brake, duration):
    """The speed cap [m/s] (in [vmax / 1000, vmax]) with which the trajectory takes ``duration``."""
    if synced_time(dx, dy, vx, vy, vmax, acc, brake) >= duration:
        return vmax
    lo = math.log(vmax * 1e-3)
    hi = math.log(vmax)
    if synced_time(dx, dy, vx, vy, math.exp(lo), acc, brake) <= duration:
        return math.exp(lo)
    for _ in range(30):  # geometric bisection: the duration falls as the cap rises
        mid = 0.5 * (lo + hi)
        if synced_time(dx, dy, vx, vy, math.exp(mid), acc, brake) > duration:
            lo = mid
        else:
            hi = mid
    return math.exp(hi)


# -- avoidance -----------------------------------------------------------------------------------
@njit(**_OPT)
def first_hit(px, py, vx, vy, gx, gy, vmax, acc, brake, horizon, n, oc, ov, orad):
    """(index of the first obstacle the trajectory enters, or -1; the trajectory's duration [s]).

    The trajectory from (px, py) moving (vx, vy) to rest at (gx, gy) is sampled at ``n`` times
    up to ``min(duration, horizon)``; obstacle k is at ``oc[k] + t ov[k]`` with radius ``orad[k]``.
    """
    dx, dy = gx - px, gy - py
    L = _lims(vmax, acc, brake)
    tau = _sync_tau(dx, dy, vx, vy, L)
    zx, zy = _zs(tau)
    dur = max(_tq(dx, vx, zx, L)[0], _tq(dy, vy, zy, L)[0])
    t_end = min(dur, horizon)
    for i in range(n):
        t = t_end * i / (n - 1)
        x = px + _state_1d(dx, vx, zx, L, t)[0]
        y = py + _state_1d(dy, vy, zy, L, t)[0]
        for k in range(orad.size):
            ex = x - (oc[k, 0] + t * ov[k, 0])
            ey = y - (oc[k, 1] + t * ov[k, 1])
            if ex * ex + ey * ey < orad[k] * orad[k]:
                return k, dur
    return -1, dur


@njit(**_OPT)
def segment_clear(ax, ay, bx, by, t, oc, ov, orad):
    """True when the segment a-b keeps out of every obstacle (placed at time ``t``)."""
    abx, aby = bx - ax, by - ay
    L2 = abx * abx + aby * aby
    for k in range(orad.size):
        cx, cy = oc[k, 0] + t * ov[k, 0], oc[k, 1] + t * ov[k, 1]
        u = 0.0 if L2 < 1e-12 else min(max(((cx - ax) * abx + (cy - ay) * aby) / L2, 0.0), 1.0)
        qx, qy = ax + u * abx - cx, ay + u * aby - cy
        if qx * qx + qy * qy < orad[k] * orad[k]:
            return False
    return True


@njit(**_OPT)
def via_point(px, py, vx, vy, gx, gy, vmax, acc, brake, horizon, n, oc, ov, orad):
    """The point to steer to: the goal, or the cheapest free via point round the first obstacle hit.

    See ``sslcombo.motion.avoidance``; ``horizon`` [s] and ``n`` samples for the collision check.
    """
    # shrink obstacles that contain the goal or the robot so that they only just exclude them
    for k in range(orad.size):
        dg = math.hypot(gx - oc[k, 0], gy - oc[k, 1]) - 1e-3
        dp = math.hypot(px - oc[k, 0], py - oc[k, 1]) - 1e-3
        orad[k] = max(min(orad[k], dg, dp), 0.0)
    k, _ = first_hit(px, py, vx, vy, gx, gy, vmax, acc, brake, horizon, n, oc, ov, orad)
    if k < 0:
        return gx, gy
    lx, ly = gx - px, gy - py
    nl = math.hypot(lx, ly)
    ux, uy = (lx / nl, ly / nl) if nl > 1e-9 else (1.0, 0.0)
    best_x, best_y, best_cost = gx, gy, math.inf
    for j in range(6):
        ang = (math.pi / 3, math.pi / 2, 2 * math.pi / 3, -math.pi / 3, -math.pi / 2, -2 * math.pi / 3)[j]
        ca, sa = math.cos(ang), math.sin(ang)
        # the direction back to the robot (-u) rotated by ang: points round the obstacle
        ddx, ddy = -ux * ca + uy * sa, -ux * sa - uy * ca
        wx, wy = oc[k, 0] + ddx * 1.3 * orad[k], oc[k, 1] + ddy * 1.3 * orad[k]
        hit, t_via = first_hit(px, py, vx, vy, wx, wy, vmax, acc, brake, horizon, n, oc, ov, orad)
        if hit >= 0:
            continue
        cost = t_via + math.hypot(gx - wx, gy - wy) / vmax
        if not segment_clear(wx, wy, gx, gy, t_via, oc, ov, orad):
            cost += 1.0  # the rest of the way is blocked too: allowed, but worse
        if cost < best_cost:
            best_x, best_y, best_cost = wx, wy, cost
    return best_x, best_y
