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
from .corridor_kernel import near_segment



def local_to_world(theta: float, forward: float, left: float) -> np.ndarray:
    """[m/s] world velocity of a robot heading ``theta`` [rad] commanded ``forward``/``left`` [m/s]."""
    c, s = math.cos(theta), math.sin(theta)
    return np.array([c * forward - s * left, s * forward + c * left])


def in_corridor(robot: RobotState, target, candidates: list, ctx: SkillContext) -> list:
    """The ``candidates`` (RobotState/BallState) within reach of the way from ``robot`` to ``target``."""
    if not candidates:
        return []
    pts = np.array([c.pos for c in candidates], dtype=float).reshape(-1, 2)
    mask = near_segment(float(robot.pos[0]), float(robot.pos[1]), float(target[0]), float(target[1]), pts,
                        _width(robot, ctx))
    return [c for c, m in zip(candidates, mask.tolist()) if m]


def _width(robot: RobotState, ctx: SkillContext) -> float:
    """[m] the corridor's half-width: ``ctx.corridor`` plus the robot's stopping distance."""
    speed = math.hypot(robot.vel[0], robot.vel[1])
    return ctx.corridor + speed * speed / (2.0 * ctx.profile.braking)


_last: tuple = (None, (), np.zeros((0, 2)))  # (the last world asked about, its robots, their positions)


def _robots(world: WorldState) -> tuple[tuple, np.ndarray]:
    """(their robots then ours, positions (N, 2) [m]) of ``world``: built once per frame, shared by
    every skill's ``drive_to`` (the world state is frozen; one tuple swapped whole, so threads are safe)."""
    global _last
    last = _last
    if last[0] is not world:
        robots = tuple(world.theirs) + tuple(world.ours)
        last = _last = (world, robots, np.array([r.pos for r in robots], dtype=float).reshape(-1, 2))
    return last[1], last[2]


def drive_to(ctx: SkillContext, robot: RobotState, target, theta: float, world: WorldState, robot_id: int, *,
             avoid_ball: bool = False, final_vel=None, arrival_time: float | None = None) -> tuple[float, float, float]:
    """(forward [m/s], left [m/s], angular [rad/s]) that take ``robot`` to ``target``, ``theta``."""
    # the other robots (theirs, then ours) in the corridor, then the ball if asked
    robots, pts = _robots(world)
    n_theirs = len(world.theirs)
    ax, ay, bx, by = float(robot.pos[0]), float(robot.pos[1]), float(target[0]), float(target[1])
    width = _width(robot, ctx)
    near = near_segment(ax, ay, bx, by, pts, width).tolist() if robots else []
    obstacles = [r for i, (r, m) in enumerate(zip(robots, near)) if m and (i < n_theirs or r.robot_id != robot_id)]
    if avoid_ball:
        obstacles += in_corridor(robot, target, [world.ball], ctx)
    return drive(robot, np.asarray(target, dtype=float), float(theta), ctx.profile, ctx.dt, obstacles=obstacles,
                 final_vel=final_vel, arrival_time=arrival_time)
