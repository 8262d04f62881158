"""Shoot a ball that lies at the kicker face: turn round it, the face kept at the ball, and kick.

After a received pass (``stp.skills.receive``) the ball lies at the kicker, turned towards the
passer. A robot without a dribbler cannot carry it round; lining up behind it again from a
distance (``PassToPoint``) leaves the ball alone at rest, which ends a play. ``PivotShot``
instead orbits the ball: every frame the robot's centre is sent to the point
``contact_offset + gap`` behind the ball on the bearing that has turned towards the shot
direction by at most ``turn_rate * lookahead`` (the shorter way round), facing the ball, so the
kicker face stays within ``gap`` of it all the way. Once the heading is within
``fire_tolerance`` of the direction to the aim point (``Shoot.aim``: the widest open goal
interval) it closes in and kicks (``KickMode.IMMEDIATE``). States: ``PIVOT``, ``KICK``,
``KICKED`` (the ball is away: done).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from ... import debug as dbg
from ...errors import ConfigError
from ...frames import KickMode
from ...world.state import WorldState
from .base import SkillContext, SkillOutput, as_tuple, command, find_robot, heading_vector, stop, wrap_angle
from .motion_step import drive_to
from .shoot import Shoot, ShootParams


class PivotState(enum.Enum):
    PIVOT = "pivot"
    KICK = "kick"
    KICKED = "kicked"


@dataclass(frozen=True, slots=True)
class PivotParams:
    """Parameters of the pivot shot. SI units."""

    gap: float = 0.01  #: [m] kicker face to ball while turning round it
    turn_rate: float = 2.5  #: [rad/s] bearing change round the ball at most
    lookahead: float = 0.1  #: [s] the orbit's next pose is this far ahead
    fire_tolerance: float = 0.03  #: [rad] heading error allowed to kick
    kicked_speed: float = 0.4  #: [m/s] the ball moving away faster than this: kicked

    def __post_init__(self) -> None:
        for key in ("gap", "turn_rate", "lookahead", "fire_tolerance", "kicked_speed"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
                raise ConfigError(f"pivot shot {key} must be a finite number > 0, got {v!r}")


class PivotShot:
    """Turn round the ball at the kicker and shoot at the goal. One instance per shot."""

    def __init__(self, ctx: SkillContext, kick_speed: float | None = None, params: PivotParams = PivotParams()) -> None:
        self.ctx = ctx
        self.params = params
        self.kick_speed = min(float(kick_speed or ctx.profile.max_kick_speed), ctx.profile.max_kick_speed)
        self.aimer = Shoot(ctx, ShootParams(kick_speed=self.kick_speed))
        self.state = PivotState.PIVOT

    def tick(self, world: WorldState, robot_id: int) -> SkillOutput:
        ctx, p = self.ctx, self.params
        robot = find_robot(world, robot_id)
        if robot is None:
            return stop(ctx, robot_id, "robot not seen")
        ball = np.asarray(world.ball.pos, dtype=float)
        rel = ball - robot.pos
        if self.state is PivotState.KICKED or (
                self.state is PivotState.KICK and world.ball.speed > p.kicked_speed and float(rel @ world.ball.vel) > 0):
            self.state = PivotState.KICKED
            return SkillOutput(command(ctx, robot_id), [], True, self.state.value)
        aim = self.aimer.aim(world, robot_id)
        to_aim = aim - ball
        want = math.atan2(to_aim[1], to_aim[0])  # the heading of the shot
        facing = math.atan2(rel[1], rel[0])  # the heading that faces the ball from here
        err = wrap_angle(want - facing)
        heading_err = abs(wrap_angle(want - robot.theta))
        shapes = [dbg.Line(as_tuple(ball), as_tuple(aim), "#ff66ff", "pivot shot", "shoot")]
        if abs(err) <= p.fire_tolerance and heading_err <= 2 * p.fire_tolerance:
            self.state = PivotState.KICK
        elif self.state is PivotState.KICK and heading_err > 4 * p.fire_tolerance:
            self.state = PivotState.PIVOT
        if self.state is PivotState.KICK:
            touch = ball - ctx.contact_offset * heading_vector(want)
            vel = drive_to(ctx, robot, touch, want, world, robot_id, avoid_ball=False)
            mode = KickMode.IMMEDIATE if heading_err <= p.fire_tolerance else KickMode.NONE
            return SkillOutput(command(ctx, robot_id, vel, kick_speed=self.kick_speed, kick_mode=mode), shapes, False,
                               self.state.value)
        step = max(-p.turn_rate * p.lookahead, min(p.turn_rate * p.lookahead, err))
        nxt = facing + step
        centre = ball - (ctx.contact_offset + p.gap) * heading_vector(nxt)
        vel = drive_to(ctx, robot, centre, nxt, world, robot_id, avoid_ball=False)
        shapes.append(dbg.Point(as_tuple(centre), "#88ff88", "pivot", "debug"))
        return SkillOutput(command(ctx, robot_id, vel), shapes, False, self.state.value)
