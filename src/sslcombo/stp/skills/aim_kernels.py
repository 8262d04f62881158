"""The redirect aim's closed-form search, compiled (numba, cached on disk).

``aim.aim_for_kick`` finds the outgoing speeds ``s`` at which the closed form of the redirect
model's inverse needs exactly the given kick, ``f(s) = (|w| + c (v . w) / |w|) / g - kick`` with
``w = s d - v_c - tangential_keep v`` (the module docstring of ``aim`` derives it): it brackets
the roots on a grid of 65 speeds in [0, ``hi``], refines each by Illinois regula falsi and keeps
the physical one (the ball meets the kicker face, ``v . n < 0``, then the heading nearest the
target direction). ``kick_root`` is that search in one call: the same grid, the same bracket
test, the same iteration and tolerances, in compiled floats instead of a dozen numpy calls on
the grid and a Python loop per root. ``outgoing_error`` is ``aim``'s check of the result through
the model's forward direction (``RedirectModel.outgoing``), likewise in floats.
"""

from __future__ import annotations

import math

import numba

GRID = 65  #: speeds of the bracketing grid, 0 to ``hi``


@numba.njit(cache=True)
def _kick_need(s, dx, dy, vx, vy, cx, cy, keep, c, gain):
    """(kick needed for outgoing speed ``s``, heading [rad], v . n) of the closed form."""
    wx = s * dx - cx - keep * vx
    wy = s * dy - cy - keep * vy
    w = math.hypot(wx, wy)
    if w < 1e-12:
        return 0.0, math.atan2(dy, dx), 0.0  # the closed form's guard: no kick, along the target
    vn = (vx * wx + vy * wy) / w
    return (w + c * vn) / gain, math.atan2(wy, wx), vn


@numba.njit(cache=True)
def _wrapped(a):
    """``math.remainder(a, 2 pi)`` (numba has neither it nor ``fmod``): ``a`` wrapped to [-pi, pi]."""
    r = a % (2.0 * math.pi)
    return r - 2.0 * math.pi if r > math.pi else r


@numba.njit(cache=True)
def kick_root(dx, dy, vx, vy, cx, cy, keep, damping, gain, kick, hi):
    """The physical root of the aim's closed form: (found, heading [rad], v . n).

    ``(dx, dy)`` the unit target direction, ``(vx, vy)`` [m/s] the ball's velocity relative to the
    kicker, ``(cx, cy)`` [m/s] the kicker's velocity at the contact point, the model's
    ``tangential_keep``, ``normal_damping`` and ``kick_gain``, ``kick`` [m/s] the kick, ``hi`` [m/s]
    the grid's top. ``found`` False: no sign change on the grid.
    """
    c = damping + keep
    base = math.atan2(dy, dx)
    step = hi / (GRID - 1)
    found = False
    best_front = False
    best_off = 0.0
    best_heading = base
    best_vn = 0.0
    s_prev = 0.0
    f_prev = 0.0
    for i in range(GRID):
        s = i * step if i < GRID - 1 else hi
        wx = s * dx - cx - keep * vx
        wy = s * dy - cy - keep * vy
        w = max(math.hypot(wx, wy), 1e-12)
        f = (w + c * (vx * wx + vy * wy) / w) / gain - kick
        if i > 0 and (f_prev < 0) != (f < 0):
            # Illinois regula falsi on [s_prev, s]
            a, b, fa, fb = s_prev, s, f_prev, f
            side = 0
            root = 0.5 * (a + b)
            for _ in range(100):
                if fb == fa:
                    root = 0.5 * (a + b)
                    break
                x = b - fb * (b - a) / (fb - fa)
                fx = _kick_need(x, dx, dy, vx, vy, cx, cy, keep, c, gain)[0] - kick
                if abs(fx) < 1e-12 or abs(b - a) < 1e-12:
                    root = x
                    break
                if (fx < 0) == (fb < 0):
                    b, fb = x, fx
                    if side == -1:
                        fa *= 0.5
                    side = -1
                else:
                    a, fa = x, fx
                    if side == 1:
                        fb *= 0.5
                    side = 1
                root = 0.5 * (a + b)
            _, heading, vn = _kick_need(root, dx, dy, vx, vy, cx, cy, keep, c, gain)
            front = vn < 0.0
            off = abs(_wrapped(heading - base))
            if not found or (front and not best_front) or (front == best_front and off < best_off):
                found, best_front, best_off, best_heading, best_vn = True, front, off, heading, vn
        s_prev, f_prev = s, f
    return found, best_heading, best_vn


@numba.njit(cache=True)
def outgoing_error(kick, heading, vx, vy, cx, cy, dx, dy, damping, keep, gain):
    """(angle [rad] between the model's outgoing ball and ``(dx, dy)``, its speed [m/s]) for a kick
    of ``kick`` [m/s] at ``heading`` [rad] of a ball at ``(vx, vy)`` relative to the kicker, which
    moves at ``(cx, cy)`` at the contact point (added to the outgoing ball, as the simulator does)."""
    nx, ny = math.cos(heading), math.sin(heading)
    nn = math.sqrt(nx * nx + ny * ny)
    nx, ny = nx / nn, ny / nn
    vn = vx * nx + vy * ny
    ox = cx + ((gain * kick) * nx - damping * (vn * nx) + keep * (vx - vn * nx))
    oy = cy + ((gain * kick) * ny - damping * (vn * ny) + keep * (vy - vn * ny))
    err = math.atan2(dx * oy - dy * ox, dx * ox + dy * oy)
    return abs(err), math.hypot(ox, oy)
