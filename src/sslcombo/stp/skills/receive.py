"""Receive a pass: be where the ball comes, facing it, and take the speed out of it.

``INTERCEPT``: while the ball comes, the robot goes to the earliest point of its path it can
reach (``motion.interception.earliest_interception`` with the kicker face on the path), facing the
incoming ball, its kicker armed with a zero-speed kick (``ON_CONTACT``, speed 0: the contact
keeps only the redirect model's damped normal component -- the ball sensor acting as a
damper); in the last ``cushion_time`` before contact it gives way along the ball's direction
at the speed that leaves the ball, by the redirect model (normal damping ``d``: the ball keeps
``(1 + d) u - d v`` of an incoming ``v`` against a face giving way at ``u``), rolling back from the
face at ``rebound_speed`` (a ball that stopped dead while the robot still gives way would lie
alone; one that rolls back slowly is met again at once, whatever the true damping). ``SETTLE``: the ball is near and not coming (after the contact, or a slow
pass): chase it, arriving at its kicker-side point with the ball's own velocity, at most
``settle_speed`` faster than the ball, until it lies at the kicker face.
``WAIT``: a ball at rest far away or not coming: face it and hold. ``RECEIVED`` (done): the
ball is at the kicker face and moves with the robot (relative speed below ``received_speed``).
The dribbler is commanded on throughout, for robots and simulators that have one.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from ... import debug as dbg
from ...errors import ConfigError
from ...frames import KickMode
from ...motion.interception import earliest_interception
from ...world.prediction import path as predicted_path
from ...world.state import WorldState
from .base import SkillContext, SkillOutput, as_tuple, command, find_robot, stop
from .motion_step import drive_to, local_to_world


class ReceiveState(enum.Enum):
    WAIT = "wait"
    INTERCEPT = "intercept"
    SETTLE = "settle"
    RECEIVED = "received"


@dataclass(frozen=True, slots=True)
class ReceiveParams:
    """Parameters of receiving. SI units."""

    moving_speed: float = 0.2  #: [m/s] a ball faster than this is "coming" if it heads to the robot
    cushion_time: float = 0.25  #: [s] give way this long before contact
    rebound_speed: float = 0.2  #: [m/s] the ball's speed back from the face after the contact
    received_speed: float = 0.3  #: [m/s] ball-robot relative speed below which the ball is received
    received_gap: float = 0.03  #: [m] ball surface within this of the kicker face
    dribbler: float = 1.0  #: [1] dribbler power while receiving
    horizon: float = 5.0  #: [s] interception horizon
    settle_distance: float = 0.5  #: [m] a ball this near and slower than ``moving_speed`` is settled
    settle_speed: float = 0.25  #: [m/s] closing-in speed while settling

    def __post_init__(self) -> None:
        for key in ("moving_speed", "cushion_time", "rebound_speed", "received_speed", "received_gap", "horizon", "settle_distance",
                    "settle_speed"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"receive {key} must be a finite number > 0, got {v!r}")
        for key in ("dribbler",):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and 0 <= v <= 1):
                raise ConfigError(f"receive {key} must be in [0, 1], got {v!r}")


class Receive:
    """Receive the ball. One instance per pass; ``tick`` every frame."""

    def __init__(self, ctx: SkillContext, params: ReceiveParams = ReceiveParams()) -> None:
        self.ctx = ctx
        self.params = params
        self.state = ReceiveState.WAIT

    def tick(self, world: WorldState, robot_id: int) -> SkillOutput:
        ctx, p = self.ctx, self.params
        robot = find_robot(world, robot_id)
        if robot is None:
            return stop(ctx, robot_id, "robot not seen")
        ball = world.ball
        rel = np.asarray(ball.pos) - robot.pos
        dist = math.hypot(rel[0], rel[1])
        face_ball = math.atan2(rel[1], rel[0])
        rel_speed = math.hypot(*(np.asarray(ball.vel) - robot.vel))
        at_face = dist <= ctx.contact_offset + p.received_gap and abs(
            math.remainder(face_ball - robot.theta, 2 * math.pi)) < 0.5
        if self.state is ReceiveState.RECEIVED or (at_face and rel_speed < p.received_speed):
            self.state = ReceiveState.RECEIVED
            return SkillOutput(command(ctx, robot_id, dribbler=p.dribbler), [], True, self.state.value)
        coming = ball.speed > p.moving_speed and float(rel @ ball.vel) < 0
        shapes: list = []
        if not coming and dist < p.settle_distance + ctx.contact_offset:
            # SETTLE: bring the kicker face to the ball, meeting it with the ball's own velocity
            self.state = ReceiveState.SETTLE
            u = rel / max(dist, 1e-9)
            touch = np.asarray(ball.pos) - ctx.contact_offset * u
            bv = np.asarray(ball.vel, dtype=float)
            vel = drive_to(ctx, robot, touch, face_ball, world, robot_id, final_vel=bv)
            world_v = local_to_world(robot.theta, vel[0], vel[1])
            extra = world_v - bv  # what the robot closes in with, relative to the ball
            closing = math.hypot(extra[0], extra[1])
            if closing > p.settle_speed:
                world_v = bv + extra * (p.settle_speed / closing)
                c, s_ = math.cos(robot.theta), math.sin(robot.theta)
                vel = (c * world_v[0] + s_ * world_v[1], -s_ * world_v[0] + c * world_v[1], vel[2])
            shapes.append(dbg.Point(as_tuple(touch), "#ff0000", "settle", "pass"))
            return SkillOutput(command(ctx, robot_id, vel, kick_mode=KickMode.ON_CONTACT, dribbler=p.dribbler),
                               shapes, False, self.state.value)
        icpt = earliest_interception(ball, ctx.ball, robot, ctx.profile, horizon=p.horizon,
                                     offset=ctx.contact_offset) if coming else None
        if icpt is None:
            self.state = ReceiveState.WAIT
            vel = drive_to(ctx, robot, robot.pos, face_ball, world, robot_id)
            return SkillOutput(command(ctx, robot_id, vel, dribbler=p.dribbler), shapes, False, self.state.value)
        self.state = ReceiveState.INTERCEPT
        d = np.asarray(ball.vel) / ball.speed
        heading = math.atan2(-d[1], -d[0])
        final_vel = None
        if icpt.t_ball <= p.cushion_time:
            damping = ctx.redirect.normal_damping
            v_in = float(ctx.ball.speed_after_distance(ball.speed, math.hypot(*(np.asarray(icpt.point) - ball.pos))))
            final_vel = d * min(max(damping * v_in - p.rebound_speed, 0.0) / (1.0 + damping), ctx.profile.max_speed)
        vel = drive_to(ctx, robot, icpt.robot_point, heading, world, robot_id, final_vel=final_vel)
        shapes += [dbg.Path(tuple(as_tuple(q) for q in predicted_path(ball, ctx.ball, icpt.t_ball + 0.2, 12)),
                            "#ff8800", "predicted ball path", "pass"),
                   dbg.Point(as_tuple(icpt.point), "#ff0000", f"receive in {icpt.t_ball:.2f}s", "pass")]
        return SkillOutput(command(ctx, robot_id, vel, kick_mode=KickMode.ON_CONTACT, dribbler=p.dribbler), shapes,
                           False, self.state.value, {"interception": icpt})
