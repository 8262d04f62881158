"""What an agent of the gym environments observes: features of our world model's state.

Everything comes from the ``WorldState`` our world model makes of the delivered vision frames
(noisy, late, with dropped frames, as the AI sees it), never from the simulator's truth. Each
commanded robot contributes ``ROBOT_FEATURES`` in its own frame (x forward, y left), so a policy
learns one geometry whatever the field direction; ``GLOBAL_FEATURES`` close the vector. Lengths
are divided by the field's half length, speeds by ``SPEED_SCALE``, robot speeds by the robot's
speed limit; everything is clipped to +-``LIMIT``. ``docs/gym.md`` lists the entries.
"""

from __future__ import annotations

import math

import numpy as np

from ..world.state import RobotState, WorldState

LIMIT = 5.0  #: every feature is clipped to [-LIMIT, LIMIT]
SPEED_SCALE = 5.0  #: [m/s] ball speeds are divided by this
#: per commanded robot, in its own frame
ROBOT_FEATURES = ("seen", "x", "y", "cos_heading", "sin_heading", "v_forward", "v_left", "omega",
                  "ball_dx", "ball_dy", "ball_vx", "ball_vy", "target_dx", "target_dy", "other_dx", "other_dy")
GLOBAL_FEATURES = ("ball_seen", "ball_x", "ball_y", "ball_speed", "time")


def size(robots: int) -> int:
    """Length of the observation vector for ``robots`` commanded robots."""
    return robots * len(ROBOT_FEATURES) + len(GLOBAL_FEATURES)


def names(roles) -> list[str]:
    """Feature names in order, e.g. ``B.ball_dx``, for the roles commanded."""
    return [f"{r}.{f}" for r in roles for f in ROBOT_FEATURES] + list(GLOBAL_FEATURES)


def _local(theta: float, v) -> tuple[float, float]:
    c, s = math.cos(theta), math.sin(theta)
    return c * v[0] + s * v[1], -s * v[0] + c * v[1]


def _rel(p, pos) -> tuple[float, float]:
    """``p`` - ``pos`` as plain floats (this runs every step: no small numpy arrays)."""
    return float(p[0]) - pos[0], float(p[1]) - pos[1]


def robot_features(world: WorldState, robot: RobotState | None, target, other, max_speed: float,
                   max_angular: float) -> list[float]:
    """``ROBOT_FEATURES`` of ``robot`` (None: not tracked, all zero) with ``target`` and ``other``
    [m] (None: zero) seen from it."""
    if robot is None:
        return [0.0] * len(ROBOT_FEATURES)
    f = world.field
    L = f.half_length
    th = float(robot.theta)
    pos = (float(robot.pos[0]), float(robot.pos[1]))
    vf, vl = _local(th, robot.vel)
    bx, by = _local(th, _rel(world.ball.pos, pos))
    bvx, bvy = _local(th, world.ball.vel)
    out = [1.0, pos[0] / L, pos[1] / f.half_width, math.cos(th), math.sin(th), vf / max_speed, vl / max_speed,
           float(robot.omega) / max_angular, bx / L, by / L, bvx / SPEED_SCALE, bvy / SPEED_SCALE]
    for p in (target, other):
        if p is None:
            out += [0.0, 0.0]
        else:
            dx, dy = _local(th, _rel(p, pos))
            out += [dx / L, dy / L]
    return out


def global_features(world: WorldState, t: float, timeout: float) -> list[float]:
    f = world.field
    b = world.ball
    return [1.0 if b.visible else 0.0, float(b.pos[0]) / f.half_length, float(b.pos[1]) / f.half_width,
            b.speed / SPEED_SCALE, t / timeout]


def vector(parts: list[list[float]]) -> np.ndarray:
    """The observation: the parts joined, as float32, clipped to +-LIMIT (a NaN is a bug: it raises)."""
    v = np.array([x for p in parts for x in p], dtype=np.float64)
    if not np.isfinite(v).all():
        raise AssertionError(f"observation has non-finite entries: {v.tolist()}")
    return np.minimum(np.maximum(v, -LIMIT), LIMIT).astype(np.float32)


def contact_point(robot: RobotState | None, offset: float):
    """[m] the ball's centre touching the middle of ``robot``'s kicker (None: robot not tracked)."""
    if robot is None:
        return None
    th = float(robot.theta)
    return np.array([float(robot.pos[0]) + offset * math.cos(th), float(robot.pos[1]) + offset * math.sin(th)])
