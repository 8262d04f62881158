"""Simple obstacle avoidance: pick a via point when the trajectory to the goal would hit something.

Obstacles are circles (other robots, the ball where asked), optionally moving at constant
velocity. Each is inflated by the driving robot's ``clearance`` (its radius plus a margin).
The bang-bang trajectory to the goal is sampled in time against the obstacles' predicted
positions; if it hits one, via points around the first obstacle hit (at 60, 90 and 120 degrees
either side of the line to the goal, 1.3 inflated radii out) are tried, and the one that is free
and cheapest (arrival time at the via point plus the straight rest at full speed) wins. This is
replanned every control cycle, so the via point slides past the obstacle as the robot moves.

An obstacle that already contains the goal or the robot is shrunk to just exclude them, so the
robot can approach a goal next to an opponent and never freezes inside an inflated circle.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Iterable

import numpy as np

from ..errors import InputError
from ..world.state import BallState, RobotState, WorldState
from ._kernels import via_point as _via_point  # compiled: this runs every cycle

ROBOT_RADIUS = 0.09  #: [m] radius used for a ``RobotState`` obstacle (the league's 0.18 m diameter)
BALL_RADIUS = 0.0215  #: [m]
_SAMPLES = 14
_HORIZON = 1.5  #: [s] how far ahead collisions are checked


#: the state types ``as_obstacle`` turns into an ``Obstacle`` at their position and velocity, with this radius
_STATES = {RobotState: ROBOT_RADIUS, BallState: BALL_RADIUS}


@dataclass(frozen=True, slots=True)
class Obstacle:
    """A circle to keep clear of."""

    center: np.ndarray  #: [m] (2,) position now
    radius: float  #: [m] its own radius (the driving robot's clearance is added)
    vel: np.ndarray = field(default_factory=lambda: np.zeros(2))  #: [m/s] (2,) constant velocity


def as_obstacle(o) -> Obstacle:
    """An ``Obstacle`` from an Obstacle, a RobotState, a BallState or a ``(center, radius)`` pair."""
    if isinstance(o, Obstacle):
        return o
    if isinstance(o, RobotState):
        return Obstacle(np.asarray(o.pos, float), ROBOT_RADIUS, np.asarray(o.vel, float))
    if isinstance(o, BallState):
        return Obstacle(np.asarray(o.pos, float), BALL_RADIUS, np.asarray(o.vel, float))
    try:
        c, r = o
        c = np.asarray(c, dtype=float)
        r = float(r)
    except (TypeError, ValueError) as exc:
        raise InputError(f"obstacle must be an Obstacle, RobotState, BallState or (center, radius), got {o!r}") from exc
    if c.shape != (2,) or not np.all(np.isfinite(c)) or not (math.isfinite(r) and r >= 0):
        raise InputError(f"obstacle (center, radius) must be a finite (2,) centre and radius >= 0, got {o!r}")
    return Obstacle(c, r)


def obstacles_from_world(world: WorldState, robot_id: int, *, ours: bool = True, theirs: bool = True,
                         ball: bool = False) -> tuple[Obstacle, ...]:
    """The obstacles for our robot ``robot_id``: the other robots and, if ``ball``, the ball."""
    out = []
    if ours:
        out += [as_obstacle(r) for r in world.ours if r.robot_id != robot_id]
    if theirs:
        out += [as_obstacle(r) for r in world.theirs]
    if ball:
        out.append(as_obstacle(world.ball))
    return tuple(out)


def waypoint(pos, vel, goal, obstacles: Iterable, clearance: float, vmax: float, acc: float, brake: float, *,
             lead: float = 0.0) -> np.ndarray:
    """Where [m] (2,) to steer now: ``goal`` when the way is free, else the best via point.

    ``pos``/``vel`` may be the robot's state ``lead`` [s] after the obstacles' (the time a command
    takes effect): the obstacles are moved on by their velocity times ``lead`` first."""
    obs = [o if type(o) in _STATES else as_obstacle(o) for o in obstacles]  # states: read as they are
    if not obs:
        return np.asarray(goal, dtype=float)
    ov = np.array([o.vel for o in obs], dtype=float).reshape(-1, 2)
    oc = np.array([o.pos if type(o) in _STATES else o.center for o in obs], dtype=float).reshape(-1, 2)
    if lead:
        oc = oc + ov * float(lead)
    orad = np.array([_STATES[type(o)] if type(o) in _STATES else o.radius for o in obs], dtype=float) \
        + float(clearance)
    wx, wy = _via_point(float(pos[0]), float(pos[1]), float(vel[0]), float(vel[1]), float(goal[0]), float(goal[1]),
                        float(vmax), float(acc), float(brake), _HORIZON, _SAMPLES, oc, ov, orad)
    return np.array([wx, wy])
