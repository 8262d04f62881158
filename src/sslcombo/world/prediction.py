"""Ball prediction from a filtered ``BallState`` with the two-phase model.

Every time here is relative to the ball state's time (``t = 0`` is "now" for a state from
``WorldModel.state(now)``). The ball moves on a straight line (the two-phase model has no
curve). ``BallState.switch_speed`` says when the ball rolls; when it is ``None`` (phase unknown)
the ball is assumed to roll already, which is what a ball seen for a while without a kick does.

Where a robot can meet the ball is robot motion against this prediction:
``motion.interception.earliest_interception``.
"""

from __future__ import annotations

import numpy as np

from ..errors import InputError
from .ball_model import TwoPhaseBall
from .state import BallState

AT_REST = 1e-3  #: [m/s] slower than this the ball is treated as lying still


def switch_speed_of(ball: BallState) -> float:
    """[m/s] the speed below which ``ball`` rolls (its own speed when the phase is unknown)."""
    return ball.speed if ball.switch_speed is None else float(ball.switch_speed)


def direction_of(ball: BallState) -> np.ndarray:
    """The unit vector (2,) the ball moves along (zeros when it lies still, ``AT_REST``)."""
    s = ball.speed
    return ball.vel / s if s > AT_REST else np.zeros(2)


def ball_at(ball: BallState, model: TwoPhaseBall, t):
    """Position [m] and velocity [m/s] ((..., 2) each) ``t`` [s] after the state's time."""
    t = np.asarray(t, dtype=float)
    if not np.all(np.isfinite(t)):
        raise InputError(f"prediction time must be finite, got {t!r}")
    return model.predict(ball.pos, ball.vel, t, switch_speed_of(ball))


def time_to_travel(ball: BallState, model: TwoPhaseBall, distance):
    """Time [s] the ball needs to travel ``distance`` [m] along its path (``inf`` where it stops short)."""
    return model.time_to_distance(ball.speed, distance, switch_speed_of(ball))


def stop_time(ball: BallState, model: TwoPhaseBall) -> float:
    """Time [s] until the ball lies still."""
    return float(model.stop_time(ball.speed, switch_speed_of(ball)))


def stop_point(ball: BallState, model: TwoPhaseBall) -> np.ndarray:
    """Where [m] (2,) the ball comes to rest."""
    return ball.pos + direction_of(ball) * float(model.stop_distance(ball.speed, switch_speed_of(ball)))


def path(ball: BallState, model: TwoPhaseBall, horizon: float = 3.0, n: int = 30) -> np.ndarray:
    """``n`` predicted positions [m] (n, 2) from now to ``min(horizon, stop time)``, for debug drawing."""
    t_end = min(float(horizon), stop_time(ball, model))
    pos, _ = ball_at(ball, model, np.linspace(0.0, max(t_end, 0.0), max(int(n), 2)))
    return pos
