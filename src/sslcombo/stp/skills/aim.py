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

_GRID_STEPS = np.arange(65, dtype=float)  #: the root bracketing grid of ``aim_for_kick``, in steps


def _bracket_grid(hi: float) -> np.ndarray:
    """``np.linspace(0.0, hi, 65)`` bit for bit (its arithmetic: i * (hi / 64), the end set to ``hi``)
    without its per-call overhead."""
    grid = _GRID_STEPS * (hi / 64.0)
    grid[-1] = hi
    return grid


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
    out = vc + model.outgoing(kick, (math.cos(heading), math.sin(heading)), v)
    err = math.atan2(d[0] * out[1] - d[1] * out[0], d[0] * out[0] + d[1] * out[1])
    return abs(err), math.hypot(float(out[0]), float(out[1]))


def _illinois(fn, a: float, b: float, fa: float, fb: float, tol: float = 1e-12) -> float:
    """Root of ``fn`` in the bracket [a, b] (fa, fb of opposite signs): Illinois regula falsi."""
    side = 0
    for _ in range(100):
        if fb == fa:
            break
        x = b - fb * (b - a) / (fb - fa)
        fx = fn(x)
        if abs(fx) < tol or abs(b - a) < tol:
            return x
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
    return 0.5 * (a + b)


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
    # physical one: the ball meets the kicker face (v.n < 0), heading nearest the target.
    k, c = model.tangential_keep, model.normal_damping + model.tangential_keep
    hi = 2.0 * (model.kick_gain * kick_speed + abs(c) * math.hypot(v[0], v[1]) + math.hypot(vc[0], vc[1])) + 1.0
    grid = _bracket_grid(hi)
    wx = grid * d[0] - vc[0] - k * v[0]
    wy = grid * d[1] - vc[1] - k * v[1]
    w = np.maximum(np.hypot(wx, wy), 1e-12)
    f = (w + c * (v[0] * wx + v[1] * wy) / w) / model.kick_gain - kick_speed
    idx = np.nonzero((f[:-1] < 0) != (f[1:] < 0))[0]
    base = math.atan2(d[1], d[0])
    best = None  # ((front contact, -|heading - target angle|), heading, v.n)
    for i in idx:
        root = _illinois(lambda x: _heading_and_kick(model, v, d, x, vc)[1] - kick_speed,
                         float(grid[i]), float(grid[i + 1]), float(f[i]), float(f[i + 1]))
        heading, _, vn = _heading_and_kick(model, v, d, root, vc)
        key = (vn < 0.0, -abs(math.remainder(heading - base, 2.0 * math.pi)))
        if best is None or key > best[0]:
            best = (key, heading, vn)
    heading, vn = (best[1], best[2]) if best is not None else (base, float(v @ d))
    err, out_speed = _error(model, kick_speed, heading, v, d, vc)
    if err > 1e-6 and not vc.any():  # no root bracketed (degenerate input): the shared grid search
        phi = model.heading_for(kick_speed, v, d)
        if phi is not None:
            heading = phi
            err, out_speed = _error(model, kick_speed, heading, v, d, vc)
            vn = float(v @ np.array([math.cos(phi), math.sin(phi)]))
    return RedirectAim(heading, kick_speed, out_speed, err, vn < 0.0, False)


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
