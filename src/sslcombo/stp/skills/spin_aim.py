"""Aiming a kick on a moving ball when the kick keeps the ball's rolling spin (grSim, rSim).

A kicker that sets only the ball's linear velocity leaves it spinning as it rolled in. Its
contact point then slips with ``u0 = v0 - s`` (``v0`` the kicked velocity, ``s`` the
spin-equivalent velocity: the incoming velocity of a rolling ball, times the share of the spin
the kick keeps). Floor friction acts against the slip with the ball's sliding deceleration
``a_s``, in a fixed direction (``-u0/|u0|``: the slip shrinks but does not turn), until the ball
rolls after ``t* = |u0| (1 - k) / a_s`` (``k`` the ball's switch ratio ``1 / (1 + I/(m r^2))``);
then it rolls straight at ``a_r``. For ``s = 0`` this is exactly the two-phase ball. The path
bends towards the incoming direction, by 5-20 degrees over a pass.

``spin_positions`` is where that ball is at given times after the kick (the calibration's and the
receiver's fits, ``calibration.fit_redirect`` and ``ball_path``); ``spun_path_point`` is where it is when it is ``distance`` from the kick point;
``aim_with_spin`` turns the aim direction of a plain aim (``aim.aim_for_kick`` or
``aim.aim_for_speed``) until the predicted path passes through the target at its distance
(a fixed-point iteration, 2-4 steps for a few degrees of bend).
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ...kick_model import RedirectModel
from ...world.ball_model import TwoPhaseBall
from .aim import RedirectAim

ITERATIONS = 6  #: aim corrections at most
TOLERANCE = 1e-4  #: [rad] the predicted path's direction error at the target that ends them


def spun_path_point(ball: TwoPhaseBall, v0, spin_v, distance: float) -> np.ndarray:
    """[m] (2,) displacement from the kick point of a ball launched at ``v0`` [m/s] with
    spin-equivalent velocity ``spin_v`` [m/s], when it is ``distance`` [m] from the kick point
    (or where it stops, if it stops short)."""
    v0 = np.asarray(v0, dtype=float)
    u0 = v0 - np.asarray(spin_v, dtype=float)
    us = math.hypot(u0[0], u0[1])
    a_s, k, a_r = ball.acc_slide, ball.k_switch, ball.acc_roll
    if us < 1e-9:  # already rolling in its direction: straight
        sp = math.hypot(v0[0], v0[1])
        if sp < 1e-9:
            return np.zeros(2)
        return v0 / sp * min(distance, sp * sp / (2.0 * a_r))
    uh = u0 / us
    t_star = us * (1.0 - k) / a_s

    def slide(t: float) -> np.ndarray:
        return v0 * t - 0.5 * a_s * t * t * uh

    p_star = slide(t_star)
    if math.hypot(p_star[0], p_star[1]) >= distance:
        lo, hi = 0.0, t_star
        for _ in range(60):
            mid = 0.5 * (lo + hi)
            p = slide(mid)
            if math.hypot(p[0], p[1]) < distance:
                lo = mid
            else:
                hi = mid
        return slide(0.5 * (lo + hi))
    v_star = v0 - a_s * t_star * uh
    vs = math.hypot(v_star[0], v_star[1])
    if vs < 1e-9:
        return p_star
    vh = v_star / vs
    b = float(p_star @ vh)
    disc = b * b - float(p_star @ p_star) + distance * distance
    s = -b + math.sqrt(max(disc, 0.0))
    return p_star + vh * min(max(s, 0.0), vs * vs / (2.0 * a_r))


def spin_positions(ball: TwoPhaseBall, p_c, v_out, w_in, tau) -> np.ndarray:
    """[m] (n, 2) positions ``tau`` [s] after a kick at ``p_c`` to ``v_out`` with the spin of a ball rolling at ``w_in``."""
    tau = np.maximum(np.asarray(tau, dtype=float), 0.0)
    v_out, w_in = np.asarray(v_out, dtype=float), np.asarray(w_in, dtype=float)
    slip = v_out - w_in
    s = math.hypot(slip[0], slip[1])
    if s < 1e-9:
        t_sl, acc = 0.0, np.zeros(2)
    else:
        t_sl = s * (1.0 - ball.k_switch) / ball.acc_slide
        acc = -ball.acc_slide * slip / s
    ts = np.minimum(tau, t_sl)[:, None]
    p = np.asarray(p_c, dtype=float) + v_out * ts + 0.5 * acc * ts * ts
    v_set = v_out + acc * t_sl
    sp = math.hypot(v_set[0], v_set[1])
    if sp > 1e-9:
        tr = np.clip(tau - t_sl, 0.0, sp / ball.acc_roll)[:, None]
        p = p + (v_set / sp) * (sp * tr - 0.5 * ball.acc_roll * tr * tr)
    return p


def _rotate(d: np.ndarray, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    return np.array([c * d[0] - s * d[1], s * d[0] + c * d[1]])


def aim_with_spin(model: RedirectModel, ball: TwoPhaseBall, aim: Callable[[np.ndarray], RedirectAim],
                  v_ball, v_contact, point, target, spin_v) -> RedirectAim:
    """The aim (``aim(direction)``, a plain aim towards a direction) whose predicted spun path
    from ``point`` [m] passes through ``target`` [m]; ``v_ball`` [m/s] the incoming ball,
    ``v_contact`` [m/s] the kicker's body velocity at the ball (None: at rest), ``spin_v``
    [m/s] the ball's spin-equivalent velocity that the kick keeps."""
    d = np.asarray(target, dtype=float) - np.asarray(point, dtype=float)
    dist = math.hypot(d[0], d[1])
    vb = np.asarray(v_ball, dtype=float)
    vc = np.zeros(2) if v_contact is None else np.asarray(v_contact, dtype=float)
    best = a = aim(d)
    if dist < 1e-6:
        return a
    best_err = math.inf
    direction = d.copy()
    for _ in range(ITERATIONS):
        n = np.array([math.cos(a.heading), math.sin(a.heading)])
        v0 = vc + model.outgoing(a.kick_speed, n, vb - vc)
        p = spun_path_point(ball, v0, spin_v, dist)
        if math.hypot(p[0], p[1]) < 1e-6:
            break
        err = math.atan2(p[0] * d[1] - p[1] * d[0], float(p @ d))  # from the path to the target
        if abs(err) < best_err:
            best, best_err = a, abs(err)
        if abs(err) < TOLERANCE:
            break
        direction = _rotate(direction, err)
        a = aim(direction)
    return best
