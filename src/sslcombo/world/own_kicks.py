"""Latency compensation through our own kicks: a ball predicted into an armed kicker of ours is kicked.

Vision shows the ball as it was ``delay`` ago. Between its last detection and ``now`` the ball
may have reached one of our robots whose kicker we armed (we sent the command, we know its kick
speed and, from the world model's response model, when the robot acts on it): the kick has then
almost surely happened, though no frame shows it yet. ``kick_through`` predicts the ball along
the two-phase model over that interval on a time grid, our robots along their predicted motion
(back from ``now`` at their velocity, a short interval), and finds the first time the ball's
centre reaches an armed robot's kicker face (the kicker's own test: in front of the face, within
its width, coming at it). It then applies our redirect law (``kick_model.RedirectModel``; the
kick speed is the achieved one the skill wanted) and predicts the kicked ball on to ``now``.

The filter's own state is not touched: this is only the state handed to the AI, and the next
detection (of a kicked ball, or of one that was not kicked) takes over as before.

Most calls find no kick: the ball is far from every armed kicker, or too slow. A bound in floats
(``_may_hit``) drops those robots before the time grid is built; it only drops robots the grid
test cannot find hitting, so the result is the grid's, bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..kick_model import RedirectModel
from .ball_model import TwoPhaseBall

STEP = 0.004  #: [s] time grid of the search
HORIZON = 0.4  #: [s] at most this far from the last detection
REACH = 0.01  #: [m] the ball's surface within this of the face counts as touching
APPROACH = 0.0  #: [m/s] the ball comes at the face or grazes it (relative normal speed at most this)
#: [m/s] a moving ball only: when a ball at rest (a pass) is kicked depends on how the robot gets
#: to it, not on a predictable path
MIN_SPEED = 0.5
_SLACK = 1e-3  #: [m] the bound's allowance for round-off (far more than a grid step's)


@dataclass(frozen=True, slots=True)
class OwnKickModel:
    """What the world model needs to predict our own kicks: our redirect law and our kicker's shape."""

    redirect: RedirectModel  #: the law our AI aims with (nominal, calibrated or learnt)
    kicker_offset: float  #: [m] robot centre to the kicker face
    robot_radius: float  #: [m]

    @property
    def half_face(self) -> float:
        """[m] half the kicker face's width (the chord of the robot's circle)."""
        return math.sqrt(max(self.robot_radius ** 2 - self.kicker_offset ** 2, 0.0))


@dataclass(frozen=True, slots=True)
class ArmedRobot:
    """One of our robots with its kicker armed, as predicted at ``now``."""

    robot_id: int
    pos: np.ndarray  #: [m] (2,) centre at ``now``
    vel: np.ndarray  #: [m/s] (2,)
    theta: float  #: [rad] heading at ``now``
    omega: float  #: [rad/s]
    kick_speed: float  #: [m/s] achieved kick speed wanted
    t_from: float  #: [s] the armed command acts from this time on ...
    t_to: float  #: [s] ... until this time
    face: float  #: [m] centre to the ball's centre at the face (kicker offset + ball radius)
    half_face: float  #: [m] half the face's width


@dataclass(frozen=True, slots=True)
class PredictedKick:
    """A kick of ours that the prediction says happened."""

    robot_id: int
    t: float  #: [s] when
    pos: np.ndarray  #: [m] (2,) ball at ``now``
    vel: np.ndarray  #: [m/s] (2,) ball at ``now``
    switch_speed: float  #: [m/s] the kicked ball rolls below this


def kick_through(model: TwoPhaseBall, redirect: RedirectModel, pos, vel, switch, t0: float, now: float,
                 robots) -> PredictedKick | None:
    """The first kick of one of ``robots`` (``ArmedRobot``) on the ball at ``pos``, ``vel`` at ``t0``
    [s] (rolling below ``switch``) before ``now``; None when the ball meets no armed kicker."""
    span = min(now - t0, HORIZON)
    if span <= 0 or not robots:
        return None
    robots = [r for r in robots if _may_hit(pos, vel, span, now - t0, r)]
    if not robots:
        return None
    ts = np.arange(0.0, span + 1e-9, STEP)
    p, v = model.predict(np.asarray(pos, dtype=float), np.asarray(vel, dtype=float), ts, switch)
    best = None
    for r in robots:
        back = (t0 + ts) - now  # <= 0
        th = r.theta + r.omega * back
        n = np.stack([np.cos(th), np.sin(th)], axis=1)
        c = r.pos + r.vel * back[:, None]
        d = p - c
        along = np.sum(d * n, axis=1)
        lat = d[:, 0] * n[:, 1] * -1.0 + d[:, 1] * n[:, 0]
        rel = np.sum((v - r.vel) * n, axis=1)
        hit = ((along <= r.face + REACH) & (along > r.face - 2 * REACH - 0.02) & (np.abs(lat) <= r.half_face)
               & (rel <= APPROACH) & (np.hypot(v[:, 0], v[:, 1]) >= MIN_SPEED) & (t0 + ts >= r.t_from)
               & (t0 + ts <= r.t_to))
        idx = np.flatnonzero(hit)
        if len(idx) and (best is None or ts[idx[0]] < best[1]):
            best = (r, float(ts[idx[0]]), n[idx[0]], idx[0])
    if best is None:
        return None
    r, tc, n, i = best
    v_out = r.vel + redirect.outgoing(r.kick_speed, n, v[i] - r.vel)
    sp = float(np.hypot(v_out[0], v_out[1]))
    if not math.isfinite(sp) or sp <= 0.0:
        return None
    sw = model.k_switch * sp
    p2, v2 = model.predict(p[i], v_out, now - (t0 + tc), sw)
    return PredictedKick(r.robot_id, t0 + tc, np.asarray(p2, dtype=float), np.asarray(v2, dtype=float), sw)


def _may_hit(pos, vel, span: float, back: float, r: ArmedRobot) -> bool:
    """False when the ball (at ``pos`` with ``vel``, over ``span`` [s]) cannot meet the kicker of ``r``
    in ``kick_through``'s test, whose robot moves back from ``now`` by at most ``back`` [s].

    The ball's centre stays on the segment it covers in ``span`` at its current speed (it only slows),
    the robot's centre on the segment its velocity covers in ``back``; a hit needs the ball's centre
    within ``hypot(face + REACH, half_face)`` of the robot's (for any face
    longer than 1 cm) and the ball at ``MIN_SPEED`` or faster.
    Each segment lies in the disc around its midpoint, so discs farther apart than that reach
    cannot hit.
    """
    x, y, vx, vy = float(pos[0]), float(pos[1]), float(vel[0]), float(vel[1])
    speed = math.hypot(vx, vy)
    if speed < MIN_SPEED * (1.0 - 1e-9):
        return False
    rx, ry = float(r.pos[0]), float(r.pos[1])
    rvx, rvy = float(r.vel[0]), float(r.vel[1])
    gap = math.hypot((x + 0.5 * vx * span) - (rx - 0.5 * rvx * back), (y + 0.5 * vy * span) - (ry - 0.5 * rvy * back))
    along = max(abs(r.face + REACH), abs(r.face - 2 * REACH - 0.02))  # the grid's test of ``along``
    reach = math.hypot(along, r.half_face) + 0.5 * speed * span + 0.5 * math.hypot(rvx, rvy) * back
    return gap <= reach + _SLACK
