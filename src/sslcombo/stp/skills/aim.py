"""Aiming kicks: the kick speed of a pass, and the heading + kick speed of a redirect.

The redirect is the exact inverse of the shared ``sslcombo.kick_model.RedirectModel`` (the
model the simulator applies). With ``c = normal_damping + tangential_keep`` the model reads::

    v_out = v_c + (g kick - c (v . n)) n + tangential_keep * v     (v = v_ball - v_c, g = kick_gain)

where ``v_c`` is the velocity of the robot's body at the contact point (the simulator adds it,
as a moving kicker carries the ball along). For a wanted outgoing velocity ``S d`` (speed
``S``, unit direction ``d``) put ``w = S d - v_c - tangential_keep v``: the heading is
``n = unit(w)`` and the kick ``(|w| + c (v . n)) / g`` -- closed form (a calibrated, *settled*
model may have ``c`` < 0 and ``tangential_keep`` > 1: the same algebra holds). For a given kick speed (a clamped or prescribed kick) the outgoing speed ``S`` is
found by bisection on that closed form. Both agree with ``RedirectModel.heading_for`` (tests
check it to 1e-6 rad) but cost microseconds instead of its ~1.8 ms grid search, which alone
would exceed the AI's frame budget; when the closed form has no answer the skill falls back to
``heading_for``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...kick_model import RedirectModel
from ...profiles import RobotProfile
from ...world.ball_model import TwoPhaseBall
from .aim_kernels import kick_root, outgoing_error

@dataclass(frozen=True, slots=True)
class PassKick:
    """The kick of a pass from a ball at rest."""

    kick_speed: float  #: [m/s] commanded kick (clamped to the profile's max kick)
    arrival_speed: float  #: [m/s] speed the model predicts at the target with that kick (0: stops short)
    clamped: bool  #: the wanted arrival speed needs more than the profile's max kick


def pass_kick(ball: TwoPhaseBall, profile: RobotProfile, distance: float, arrival_speed: float) -> PassKick:
    """Kick speed so that a ball at rest arrives ``distance`` [m] away with ``arrival_speed`` [m/s].

    Inverts the two-phase model (``TwoPhaseBall.kick_speed_for``) and clamps to
    ``profile.max_kick_speed``; the returned ``arrival_speed`` is what the clamped kick gives.
    """
    for name, v in (("pass distance", distance), ("pass arrival speed", arrival_speed)):
        if not (isinstance(v, (int, float, np.floating)) and math.isfinite(v) and v >= 0):
            raise InputError(f"{name} must be a finite number >= 0, got {v!r}")
    want = float(ball.kick_speed_for(distance, arrival_speed))
    kick = min(want, profile.max_kick_speed)
    arrive = float(ball.speed_after_distance(kick, distance))
    return PassKick(kick, arrive, want > profile.max_kick_speed + 1e-12)


@dataclass(frozen=True, slots=True)
class RedirectAim:
    """How to meet a moving ball so that it leaves towards a target."""

    heading: float  #: [rad] robot heading (kicker normal) at contact
    kick_speed: float  #: [m/s] kick to command (within [0, max kick])
    out_speed: float  #: [m/s] outgoing ball speed the model predicts
    out_error: float  #: [rad] predicted angle between outgoing ball and target direction
    front_contact: bool  #: the ball comes at the kicker face (v_in . n < 0); False: it cannot
    clamped: bool  #: the wanted outgoing speed needed a kick outside [0, max kick]


def _unit(v: np.ndarray, what: str) -> np.ndarray:
    n = math.hypot(float(v[0]), float(v[1]))
    if not math.isfinite(n) or n == 0.0:
        raise InputError(f"{what} must be a finite non-zero vector, got {v!r}")
    return np.asarray(v, dtype=float) / n


def _heading_and_kick(model: RedirectModel, v: np.ndarray, d: np.ndarray, s: float,
                      vc: np.ndarray) -> tuple[float, float, float]:
    """Closed form: (heading [rad], kick [m/s], v.n) for outgoing speed ``s`` along unit ``d``."""
    k = model.tangential_keep
    c = model.normal_damping + k
    wx = s * d[0] - vc[0] - k * v[0]
    wy = s * d[1] - vc[1] - k * v[1]
    w = math.hypot(wx, wy)
    if w < 1e-12:
        return math.atan2(d[1], d[0]), 0.0, 0.0
    vn = (v[0] * wx + v[1] * wy) / w
    return math.atan2(wy, wx), (w + c * vn) / model.kick_gain, vn


def _error(model: RedirectModel, kick: float, heading: float, v: np.ndarray, d: np.ndarray,
           vc: np.ndarray) -> tuple[float, float]:
    """(angle error [rad] of the model's outgoing ball against ``d``, outgoing speed [m/s])."""
    return outgoing_error(float(kick), float(heading), float(v[0]), float(v[1]), float(vc[0]), float(vc[1]),
                          float(d[0]), float(d[1]), model.normal_damping, model.tangential_keep, model.kick_gain)


def _inputs(v_ball, target_dir, v_contact) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    vb = np.asarray(v_ball, dtype=float)
    if vb.shape != (2,) or not (math.isfinite(vb[0]) and math.isfinite(vb[1])):
        raise InputError(f"incoming ball velocity must be a finite (2,) vector in m/s, got {v_ball!r}")
    vc = np.zeros(2) if v_contact is None else np.asarray(v_contact, dtype=float)
    if vc.shape != (2,) or not (math.isfinite(vc[0]) and math.isfinite(vc[1])):
        raise InputError(f"robot contact velocity must be a finite (2,) vector in m/s, got {v_contact!r}")
    d = _unit(np.asarray(target_dir, dtype=float), "redirect target direction")
    return vb - vc, d, vc


def aim_for_kick(model: RedirectModel, v_ball, target_dir, kick_speed: float, v_contact=None) -> RedirectAim:
    """Heading so that a kick of ``kick_speed`` [m/s] sends the ball along ``target_dir``.

    ``v_ball`` [m/s] is the ball's velocity at contact (world frame), ``v_contact`` [m/s] the
    robot body's velocity at the contact point (default: at rest). With ``v_contact`` zero this
    solves the same equation as ``RedirectModel.heading_for``.
    """
    v, d, vc = _inputs(v_ball, target_dir, v_contact)
    if not (isinstance(kick_speed, (int, float, np.floating)) and math.isfinite(kick_speed) and kick_speed >= 0):
        raise InputError(f"redirect kick speed must be a finite number >= 0 m/s, got {kick_speed!r}")
    kick_speed = float(kick_speed)
    # f(s) = kick needed for outgoing speed s is continuous, tends to +inf, and is <= 0 at
    # s = 0 for a robot at rest (f(0) = -normal_damping |v|); there can be several roots (a
    # ball hitting the back of the robot is one). Bracket them on a grid, refine each, keep the
    # physical one: the ball meets the kicker face (v.n < 0), heading nearest the target
    # (compiled: ``aim_kernels.kick_root``).
    k, c = model.tangential_keep, model.normal_damping + model.tangential_keep
    hi = 2.0 * (model.kick_gain * kick_speed + abs(c) * math.hypot(v[0], v[1]) + math.hypot(vc[0], vc[1])) + 1.0
    dx, dy, vx, vy, cx, cy = float(d[0]), float(d[1]), float(v[0]), float(v[1]), float(vc[0]), float(vc[1])
    found, heading, vn = kick_root(dx, dy, vx, vy, cx, cy, k, model.normal_damping, model.kick_gain, kick_speed, hi)
    if not found:
        heading, vn = math.atan2(d[1], d[0]), vx * dx + vy * dy
    err, out_speed = _error(model, kick_speed, heading, v, d, vc)
    if err > 1e-6 and not vc.any():  # no root bracketed (degenerate input): the shared grid search
        phi = model.heading_for(kick_speed, v, d)
        if phi is not None:
            heading = phi
            err, out_speed = _error(model, kick_speed, heading, v, d, vc)
            vn = float(v @ np.array([math.cos(phi), math.sin(phi)]))
    return RedirectAim(heading, kick_speed, out_speed, err, vn < 0.0, False)


def face_target(v_ball, target_dir, kick_speed: float) -> RedirectAim:
    """The paper's aim (sec. 4.4 Step 2, "the robot B turns to the robot C"): the kicker faces the
    target, the kick is ``kick_speed`` [m/s], nothing is done for the incoming ball (the ball is
    believed to leave along the heading at the kick speed)."""
    v, d, _ = _inputs(v_ball, target_dir, None)
    heading = math.atan2(float(d[1]), float(d[0]))
    n = np.array([math.cos(heading), math.sin(heading)])
    return RedirectAim(heading, float(kick_speed), float(kick_speed), 0.0, bool(float(v @ n) < 0.0), False)


def aim_for_speed(model: RedirectModel, v_ball, target_dir, out_speed: float, max_kick: float,
                  v_contact=None) -> RedirectAim:
    """Heading and kick that send the ball along ``target_dir`` at ``out_speed`` [m/s].

    Arguments as ``aim_for_kick``. When that needs a kick above ``max_kick`` [m/s] (or below 0)
    the kick is clamped and the heading re-solved for it (``clamped`` True, ``out_speed`` the
    speed the clamped kick gives).
    """
    v, d, vc = _inputs(v_ball, target_dir, v_contact)
    if not (isinstance(out_speed, (int, float, np.floating)) and math.isfinite(out_speed) and out_speed > 0):
        raise InputError(f"redirect outgoing speed must be a finite number > 0 m/s, got {out_speed!r}")
    if not (isinstance(max_kick, (int, float, np.floating)) and math.isfinite(max_kick) and max_kick > 0):
        raise InputError(f"max kick speed must be a finite number > 0 m/s, got {max_kick!r}")
    heading, kick, vn = _heading_and_kick(model, v, d, float(out_speed), vc)
    if kick > max_kick or kick < 0.0:
        a = aim_for_kick(model, v_ball, d, min(max(kick, 0.0), float(max_kick)), v_contact)
        return RedirectAim(a.heading, a.kick_speed, a.out_speed, a.out_error, a.front_contact, True)
    err, speed = _error(model, kick, heading, v, d, vc)
    return RedirectAim(heading, kick, speed, err, vn < 0.0, False)
