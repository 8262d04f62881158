"""The skills' one door to motion: a target pose -> local velocity command, with obstacles.

Wraps ``sslcombo.motion.control.drive`` (trajectory tracking, limits, avoidance) so that every
skill hands it the same obstacles: the other robots, and the ball when asked -- only those in
the corridor the robot may sweep on its way (within ``corridor`` of the straight segment to the
target, widened by the distance the robot needs to stop from its current speed). An obstacle
outside it cannot be hit by the trajectory, and avoidance costs time per obstacle.
"""

from __future__ import annotations

import math

import numpy as np

from ...motion.control import drive
from ...world.state import RobotState, WorldState
from .base import SkillContext



def local_to_world(theta: float, forward: float, left: float) -> np.ndarray:
    """[m/s] world velocity of a robot heading ``theta`` [rad] commanded ``forward``/``left`` [m/s]."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * forward - s * left, s * forward + c * left])


def in_corridor(robot: RobotState, target, candidates: list, ctx: SkillContext) -> list:
    """The ``candidates`` (RobotState/BallState) within reach of the way from ``robot`` to ``target``.

    In floats, one candidate at a time (a handful per call: numpy's per-call cost exceeded the work)."""
    if not candidates:
        return []
    ax, ay = float(robot.pos[0]), float(robot.pos[1])
    abx, aby = float(target[0]) - ax, float(target[1]) - ay
    den = abx * abx + aby * aby
    speed = math.hypot(robot.vel[0], robot.vel[1])
    width = ctx.corridor + speed * speed / (2.0 * ctx.profile.braking)
    out = []
    for c in candidates:
        px, py = float(c.pos[0]) - ax, float(c.pos[1]) - ay
        t = min(max((px * abx + py * aby) / den, 0.0), 1.0) if den > 1e-12 else 0.0
        if math.hypot(px - t * abx, py - t * aby) < width:
            out.append(c)
    return out


def drive_to(ctx: SkillContext, robot: RobotState, target, theta: float, world: WorldState, robot_id: int, *,
             avoid_ball: bool = False, final_vel=None, arrival_time: float | None = None) -> tuple[float, float, float]:
    """(forward [m/s], left [m/s], angular [rad/s]) that take ``robot`` to ``target``, ``theta``."""
    candidates: list = [r for r in world.theirs] + [r for r in world.ours if r.robot_id != robot_id]
    if avoid_ball:
        candidates.append(world.ball)
    obstacles = in_corridor(robot, target, candidates, ctx)
    return drive(robot, np.asarray(target, dtype=float), float(theta), ctx.profile, ctx.dt, obstacles=obstacles,
                 final_vel=final_vel, arrival_time=arrival_time)
