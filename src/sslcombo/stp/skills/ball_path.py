"""The filtered ball's predicted straight path, as a line with a clock: where and when.

A thin view over ``TwoPhaseBall`` for skills: the point at arc length ``s``, the time the ball
gets there, its speed there, and samples of the path for drawing. ``s`` is measured along the
ball's direction of motion from its position at the state's time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

import numpy as np
from scipy.optimize import least_squares

from ...world.ball_model import TwoPhaseBall
from ...world.prediction import switch_speed_of
from .spin_aim import spin_positions
from ...world.state import BallState


@dataclass(frozen=True, slots=True)
class BallPath:
    """A moving ball's predicted path (straight, two-phase deceleration)."""

    origin: np.ndarray  #: [m] (2,) ball position at ``t0``
    direction: np.ndarray  #: (2,) unit direction of motion
    speed: float  #: [m/s] speed at ``t0``
    switch_speed: float  #: [m/s] speed below which it rolls
    t0: float  #: [s] the time ``origin`` and ``speed`` refer to
    model: TwoPhaseBall

    @property
    def length(self) -> float:
        """[m] distance until the ball stops."""
        return self.model.stop_distance_one(self.speed, self.switch_speed)

    # a float ``s`` (the skills' common call) takes the model's float versions: the same numbers
    def point(self, s):
        """[m] point(s) at arc length ``s`` [m] (scalar -> (2,), (N,) -> (N, 2))."""
        if isinstance(s, float):
            o, d = self.origin, self.direction
            return np.array([o[0] + s * d[0], o[1] + s * d[1]])
        s = np.asarray(s, dtype=float)
        return self.origin + s[..., None] * self.direction

    def time_at(self, s):
        """[s] absolute time the ball reaches arc length ``s`` [m] (``inf`` beyond its stop)."""
        if isinstance(s, float):
            return self.t0 + self.model.time_to_distance_one(self.speed, s, self.switch_speed)
        return self.t0 + self.model.time_to_distance(self.speed, s, self.switch_speed)

    def speed_at(self, s):
        """[m/s] ball speed at arc length ``s`` [m]."""
        if isinstance(s, float):
            return self.model.speed_after_distance_one(self.speed, s, self.switch_speed)
        return self.model.speed_after_distance(self.speed, s, self.switch_speed)

    def along(self, p) -> float:
        """[m] arc length of the projection of point ``p`` onto the path line."""
        d = np.asarray(p, dtype=float) - self.origin
        return float(d[0] * self.direction[0] + d[1] * self.direction[1])

    def lateral(self, p) -> float:
        """[m] signed distance of ``p`` from the path line (> 0: to the left of the motion)."""
        d = np.asarray(p, dtype=float) - self.origin
        return float(self.direction[0] * d[1] - self.direction[1] * d[0])

    def sample(self, s_end: float | None = None, n: int = 16) -> tuple[tuple[float, float], ...]:
        """``n`` points of the path from the ball to ``s_end`` [m] (default: the stop point)."""
        end = self.length if s_end is None else min(max(s_end, 0.0), self.length)
        n = max(int(n), 2)
        step = float(end) / (n - 1)  # np.linspace(0, end, n)'s arithmetic: i * step, the last exactly end
        o0, o1, d0, d1 = float(self.origin[0]), float(self.origin[1]), float(self.direction[0]), float(self.direction[1])
        ss = [i * step if step != 0.0 else i / (n - 1) * float(end) for i in range(n - 1)] + [float(end)]
        return tuple((o0 + s * d0, o1 + s * d1) for s in ss)


def ball_path(ball: BallState, model: TwoPhaseBall, now: float, min_speed: float = 1e-3,
              spin: tuple[np.ndarray, float] | None = None) -> BallPath | None:
    """The path of the filtered ``ball`` (state at time ``now`` [s]), or None if it is at rest.

    The rolling phase follows ``world.prediction.switch_speed_of`` (unknown phase: rolling).
    ``spin``: (spin-equivalent velocity [m/s] the ball kept through its last kick, that kick's time
    [s]). A ball that kept its spin slides with its contact point slipping in a fixed direction
    and bends until it rolls (``spin_aim``); the path is then its *settled* line, from where it
    will start rolling, which is what a receiver further on must meet.
    """
    speed = math.hypot(float(ball.vel[0]), float(ball.vel[1]))
    if not math.isfinite(speed) or speed < min_speed:
        return None
    if spin is not None:
        seen = _spun_fit(ball, model, now, spin[0], spin[1])
        if seen is not None:  # the fitted spun path, not the filter's straight one
            ball = replace(ball, pos=seen[0], vel=seen[1])
            speed = math.hypot(float(ball.vel[0]), float(ball.vel[1]))
            if not math.isfinite(speed) or speed < min_speed:
                return None
        settled = _settled(ball, model, now, spin[0], spin[1])
        if settled is not None:
            return settled
    return BallPath(np.asarray(ball.pos, dtype=float).copy(), np.asarray(ball.vel, dtype=float) / speed, speed,
                    switch_speed_of(ball), float(now), model)


SPUN_FIT_MIN = 4  #: detections after a kick before the spun path is fitted to them
SPUN_FIT_SCALE = 0.004  #: [m] soft-L1 scale of that fit (a few times vision's noise)
SETTLE_MARGIN = 0.03  #: [s] detections this long after the fitted end of the slide are of a rolling ball
TAIL_MIN = 6  #: ... and this many of them are fitted as a straight roll instead


def _rolling_tail(model: TwoPhaseBall, tau, xy, tn: float):
    """(position [m], velocity [m/s]) at ``tn`` [s] after the kick of a rolling ball, from a straight
    line fitted to its detections ``xy`` at ``tau`` (least squares in time, then the model's rolling
    deceleration on to ``tn``)."""
    tm = float(np.mean(tau))
    a = np.stack([np.ones_like(tau), tau - tm], axis=1)
    coef = np.linalg.lstsq(a, xy, rcond=None)[0]
    p, v = coef[0], coef[1]
    sp = math.hypot(v[0], v[1])
    if sp < 1e-6:
        return p, v
    u = v / sp
    dt = tn - tm
    sp_now = max(sp - model.acc_roll * dt, 0.0)
    return p + u * (sp * dt - 0.5 * model.acc_roll * dt * dt), u * sp_now


def _spun_fit(ball: BallState, model: TwoPhaseBall, now: float, spin0, t_kick: float):
    """(position [m], velocity [m/s]) at ``now`` of the spun path (``spin_aim.spin_positions``:
    kept spin ``spin0`` [m/s] from ``t_kick`` [s]) fitted to the detections since the kick
    (``BallState.since_kick``; kick point and velocity free, 4 numbers), or None with fewer than
    ``SPUN_FIT_MIN`` of them.

    The world model's filter follows a straight two-phase ball; a ball that slides against a kept
    spin bends, and the filter's velocity lags the bend by 2-12 degrees while it slides (measured
    on spin-keeping plants, docs/calibration.md), which moved a receiver's predicted meeting point
    10-20 cm off the ball's path. The path fitted with the spin does not lag."""
    det = [d for d in ball.since_kick if d[0] > t_kick]
    if len(det) < SPUN_FIT_MIN:
        return None
    arr = np.asarray(det, dtype=float)
    tau, xy = arr[:, 0] - t_kick, arr[:, 1:]
    spin0 = np.asarray(spin0, dtype=float)
    v0 = (xy[-1] - xy[0]) / max(tau[-1] - tau[0], 1e-3)
    p0 = xy[0] - v0 * tau[0]

    def residuals(p):
        return (spin_positions(model, p[0:2], p[2:4], spin0, tau) - xy).ravel()

    r = least_squares(residuals, np.concatenate([p0, v0]), loss="soft_l1", f_scale=SPUN_FIT_SCALE,
                      x_scale=[0.005, 0.005, 0.05, 0.05], max_nfev=60)
    if not np.all(np.isfinite(r.x)):
        return None
    tn = max(float(now) - float(t_kick), 0.0)
    slip = r.x[2:4] - spin0
    t_sl = math.hypot(slip[0], slip[1]) * (1.0 - model.k_switch) / model.acc_slide
    tail = tau > t_sl + SETTLE_MARGIN
    if tail.sum() >= TAIL_MIN:  # it rolls: its straight tail, which no slide model can bias
        return _rolling_tail(model, tau[tail], xy[tail], tn)
    eps = 1e-3
    p_now, p_eps = spin_positions(model, r.x[0:2], r.x[2:4], spin0, np.array([tn, tn + eps]))
    return p_now, (p_eps - p_now) / eps


def _settled(ball: BallState, model: TwoPhaseBall, now: float, spin0, t_kick: float) -> BallPath | None:
    """The settled line of a ball that slides against the spin ``spin0`` [m/s] it kept at ``t_kick``.

    The slip ``u = v - s`` keeps its direction while it shrinks at ``a_s / (1 - k)`` and the spin
    grows at ``a_s k / (1 - k)`` along it, so ``v - spin0`` points along the slip and
    ``|u| = |v - spin0| - a_s k / (1 - k) tau`` (``tau`` since the kick). None once it rolls."""
    a_s, k = model.acc_slide, model.k_switch
    v = np.asarray(ball.vel, dtype=float)
    rel = v - np.asarray(spin0, dtype=float)
    n = math.hypot(rel[0], rel[1])
    tau = max(float(now) - float(t_kick), 0.0)
    slip = n - a_s * k / (1.0 - k) * tau
    if n < 1e-9 or slip <= 0.02:
        return None
    uh = rel / n
    t_left = slip * (1.0 - k) / a_s
    origin = np.asarray(ball.pos, dtype=float) + v * t_left - 0.5 * a_s * t_left * t_left * uh
    v_star = v - a_s * t_left * uh
    sp = math.hypot(v_star[0], v_star[1])
    if sp < 1e-3:
        return None
    return BallPath(origin, v_star / sp, sp, sp, float(now) + t_left, model)
