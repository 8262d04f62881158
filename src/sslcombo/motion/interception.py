"""Where and when a robot can first meet a moving ball: robot motion against the ball's prediction.

``earliest_interception`` samples the ball's path (``world.prediction``, the two-phase model),
asks the bang-bang model (``motion.bangbang.time_to_reach``, the model of the dominant region's
``bang-bang`` arrival times) when the robot can be at each point, and refines between the last
sample it misses and the first it makes. Times are relative to the ball state's time.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from ..world.ball_model import TwoPhaseBall
from ..world.prediction import AT_REST, ball_at, direction_of, stop_time
from ..world.state import BallState, RobotState
from .bangbang import time_to_reach


@dataclass(frozen=True, slots=True)
class Interception:
    """Where and when a robot can first meet the ball."""

    point: np.ndarray  #: [m] (2,) the ball's position at the meeting
    t_ball: float  #: [s] when the ball is at ``point`` (its stop time if met after it stopped)
    t_robot: float  #: [s] the robot's bang-bang arrival time at ``robot_point``
    robot_point: np.ndarray | None = None  #: [m] (2,) where the robot's centre must be (``offset`` behind ``point``)

    @property
    def slack(self) -> float:
        """[s] how much earlier the robot is there than the ball (>= 0 unless met after the stop)."""
        return self.t_ball - self.t_robot


def earliest_interception(ball: BallState, model: TwoPhaseBall, robot: RobotState, profile, *,
                          horizon: float = 5.0, offset: float = 0.0, dt: float = 0.04,
                          refine: int = 20) -> Interception | None:
    """The earliest point on the ball's path that ``robot`` reaches (at rest) no later than the ball.

    ``profile`` gives ``max_speed`` [m/s], ``acceleration`` and ``braking`` [m/s^2] (a
    ``RobotProfile``). The robot's centre goes to ``offset`` [m] beyond the ball's point along
    the ball's direction (e.g. kicker offset + ball radius: the ball meets the kicker face).
    The path is sampled every ``dt`` [s] up to ``horizon`` [s]; between the last miss and the
    first hit ``refine`` more samples are taken. A ball that stops within the horizon can always
    be met at its stop point (``t_ball`` is then its stop time and ``t_robot`` may exceed it).
    Returns None when the robot cannot meet the ball within ``horizon``.
    """
    for name, v in (("horizon", horizon), ("dt", dt)):
        if not (np.isfinite(v) and v > 0):
            raise InputError(f"earliest_interception {name} must be finite and > 0 s, got {v!r}")
    if not np.isfinite(offset):
        raise InputError(f"earliest_interception offset must be finite, got {offset!r}")
    lim = (profile.max_speed, profile.acceleration, profile.braking)
    d = direction_of(ball)
    if ball.speed <= AT_REST:
        away = ball.pos - robot.pos
        n = np.linalg.norm(away)
        rp = ball.pos - (away / n) * offset if n > 1e-9 else ball.pos.copy()
        t_r = float(time_to_reach(robot.pos, robot.vel, rp[None, :], *lim)[0])
        if t_r > horizon:
            return None
        return Interception(ball.pos.copy(), t_r, t_r, rp)
    t_stop = stop_time(ball, model)
    t_end = min(float(horizon), t_stop)
    ts = np.append(np.arange(0.0, t_end, dt), t_end)
    pos, _ = ball_at(ball, model, ts)
    t_r = time_to_reach(robot.pos, robot.vel, pos + d * offset, *lim)
    ok = t_r <= ts
    if not ok.any():
        if t_stop <= horizon and t_r[-1] <= horizon:  # meet it where it lies
            return Interception(pos[-1], t_stop, float(t_r[-1]), pos[-1] + d * offset)
        return None
    i = int(np.argmax(ok))
    if i > 0:
        tf = np.linspace(ts[i - 1], ts[i], refine + 2)[1:]
        pf, _ = ball_at(ball, model, tf)
        trf = time_to_reach(robot.pos, robot.vel, pf + d * offset, *lim)
        j = int(np.argmax(trf <= tf))  # the last one (== ts[i]) is known to be a hit
        return Interception(pf[j], float(tf[j]), float(trf[j]), pf[j] + d * offset)
    return Interception(pos[0], 0.0, float(t_r[0]), pos[0] + d * offset)
