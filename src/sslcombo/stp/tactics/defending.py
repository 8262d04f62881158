"""Defensive tactics (the opponents use them; they work for any team in its own frame).

``Goalie``: stay on the line between the ball and the centre of the goal we defend (at -x in
our frame), ``depth`` in front of the goal line, within the goal mouth; when the ball is moving
towards the goal, go to where its path crosses the goalie's line instead.

``Intercept``: while the ball moves, go to the earliest point of its path the robot can reach
in time (``motion.interception.earliest_interception``, the bang-bang arrival model), or rather to
the point beside it from where its body blocks the ball, facing the ball; otherwise mark: hold ``home``, or, with ``mark`` set, stand
``mark_distance`` from that robot of the other team, on its line to the ball.

Two defenders that, like ``Intercept``, go for every moving ball, and differ in where they wait:

``ManMark``: marks a receiver of the other team (``receivers``: every robot of theirs but the
one nearest the ball, the most dangerous first: nearest the goal we defend; the ``rank``-th of
them), ``mark_distance`` from it towards the middle of its directions to the ball and to our
goal, so that it covers both the pass to that robot and its shot.

``PassBlock``: stands in the passing lane from the ball to the ``rank``-th receiver, a share
``lane_share`` of the way from the ball (at least ``ball_gap`` from the ball and from the
receiver), facing the ball.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ...motion.interception import earliest_interception
from ...world.state import RobotState, WorldState
from ..play import Tactic, TacticOutput, TacticStatus
from ..skills.base import SkillContext
from ..skills.move_to_pose import MoveToPose, MoveToPoseParams

MOVING = 0.3  #: [m/s] a ball faster than this is "moving" (a pass or a shot)
BLOCK = 0.7  #: an interceptor aims its centre this fraction of its reach (robot + ball radius) off the ball's line


def _facing(p: np.ndarray, q) -> float:
    d = np.asarray(q, dtype=float) - p
    return math.atan2(d[1], d[0])


class Goalie(Tactic):
    """Keep between the ball and the goal we defend."""

    name = "goalie"

    def __init__(self, ctx: SkillContext, depth: float | None = None) -> None:
        self.ctx = ctx
        self.depth = depth  #: [m] in front of the goal line (default: one robot radius + 0.02 m)
        self.move = MoveToPose(ctx, MoveToPoseParams(pos_tolerance=0.02, angle_tolerance=0.1, speed_tolerance=0.1))

    def tick(self, world: WorldState, robot: RobotState) -> TacticOutput:
        fld = world.field
        r = self.ctx.profile.radius
        depth = r + 0.02 if self.depth is None else self.depth
        goal = fld.our_goal
        x_line = goal[0] + depth
        half = max(fld.goal_width / 2 - 0.5 * r, 0.0)
        ball = np.asarray(world.ball.pos, dtype=float)
        vel = np.asarray(world.ball.vel, dtype=float)
        y = None
        if world.ball.speed > MOVING and vel[0] < -1e-3 and ball[0] > x_line:
            # the ball comes towards our goal line: meet it where its path crosses our line
            t = (x_line - ball[0]) / vel[0]
            y_cross = ball[1] + vel[1] * t
            if abs(y_cross) <= fld.goal_width / 2 + r:
                y = y_cross
        if y is None:
            d = ball - goal
            y = goal[1] + d[1] * (depth / d[0]) if d[0] > depth else float(np.sign(d[1])) * half
        spot = np.array([x_line, float(np.clip(y, -half, half))])
        out = self.move.tick(world, robot.robot_id, spot, _facing(spot, ball))
        return TacticOutput(out.command, TacticStatus.RUNNING, tuple(out.debug), out.status)


class Intercept(Tactic):
    """Intercept a moving ball; otherwise mark (hold ``home`` or shadow a robot)."""

    name = "intercept"
    idle_name = "mark"  #: the tactic's name while no ball moves

    def __init__(self, ctx: SkillContext, home, mark: int | None = None, mark_distance: float = 0.5,
                 horizon: float = 3.0) -> None:
        self.ctx = ctx
        self.home = np.asarray(home, dtype=float)
        self.mark = mark
        self.mark_distance = mark_distance
        self.horizon = horizon
        self.move = MoveToPose(ctx, MoveToPoseParams(pos_tolerance=0.02, angle_tolerance=0.1, speed_tolerance=0.1))
        self.mode = "mark"  #: what it did last tick: "intercept" or "mark"
        self.spot: np.ndarray | None = None  #: [m] where it went last tick (its own frame)

    def tick(self, world: WorldState, robot: RobotState) -> TacticOutput:
        ball = world.ball
        target = None
        if ball.speed > MOVING:
            # a body in the ball's way is enough: plan as if the robot stood ``BLOCK`` of its
            # reach closer to the ball's line, and go to that point's side of the line
            d = np.asarray(ball.vel, dtype=float) / ball.speed
            rel = robot.pos - np.asarray(ball.pos, dtype=float)
            side = rel - (rel @ d) * d
            n = math.hypot(side[0], side[1])
            reach = self.ctx.profile.radius + self.ctx.ball.radius
            if float(rel @ d) > reach and n < BLOCK * reach:
                target = np.asarray(robot.pos, dtype=float)  # already in the ball's way: stay there
            else:
                shift = -side / n * min(BLOCK * reach, n) if n > 1e-9 else np.zeros(2)
                icp = earliest_interception(ball, self.ctx.ball, replace(robot, pos=robot.pos + shift),
                                            self.ctx.profile, horizon=self.horizon)
                if icp is not None and icp.robot_point is not None:
                    point = np.asarray(icp.robot_point, dtype=float) - shift
                    if world.field.in_walls(point, margin=self.ctx.profile.radius):
                        target = point
        if target is not None:
            self.mode = "intercept"
            self.name = "intercept"
            theta = _facing(target, ball.pos)
        else:
            self.mode = "mark"
            self.name = self.idle_name
            target = self._mark_spot(world)
            theta = _facing(target, ball.pos)
        self.spot = np.asarray(target, dtype=float)
        out = self.move.tick(world, robot.robot_id, target, theta)
        return TacticOutput(out.command, TacticStatus.RUNNING, tuple(out.debug), self.mode)

    def _mark_spot(self, world: WorldState) -> np.ndarray:
        if self.mark is not None:
            other = world.their(self.mark)
            if other is not None:
                d = np.asarray(world.ball.pos, dtype=float) - other.pos
                n = math.hypot(d[0], d[1])
                if n > 1e-6:
                    return other.pos + d / n * min(self.mark_distance, 0.5 * n)
        return self.home


def receivers(world: WorldState) -> list[RobotState]:
    """The other team's robots that could receive a pass: all but the one nearest the ball, the
    most dangerous (nearest the goal we defend) first."""
    ball = np.asarray(world.ball.pos, dtype=float)
    others = sorted(world.theirs, key=lambda r: (float(np.hypot(*(r.pos - ball))), r.robot_id))[1:]
    goal = world.field.our_goal
    return sorted(others, key=lambda r: (float(np.hypot(*(r.pos - goal))), r.robot_id))


class _Covering(Intercept):
    """An interceptor that, while no ball moves, covers the ``rank``-th receiver (``receivers``)."""

    def __init__(self, ctx: SkillContext, home, rank: int = 0, mark_distance: float = 0.5,
                 horizon: float = 3.0) -> None:
        super().__init__(ctx, home, mark_distance=mark_distance, horizon=horizon)
        self.rank = int(rank)
        self.covered: int | None = None  #: the robot of theirs it covered last tick

    def _mark_spot(self, world: WorldState) -> np.ndarray:
        rs = receivers(world)
        self.covered = rs[self.rank % len(rs)].robot_id if rs else None
        return self.home if not rs else self._cover(world, rs[self.rank % len(rs)])

    def _cover(self, world: WorldState, r: RobotState) -> np.ndarray:
        raise NotImplementedError


class ManMark(_Covering):
    """Mark the ``rank``-th receiver (``receivers``); intercept every moving ball."""

    name = "man-mark"
    idle_name = "man-mark"

    def __init__(self, ctx: SkillContext, home, rank: int = 0, mark_distance: float = 0.35,
                 horizon: float = 3.0) -> None:
        super().__init__(ctx, home, rank, mark_distance, horizon)

    def _cover(self, world: WorldState, r: RobotState) -> np.ndarray:
        to_ball = _unit(np.asarray(world.ball.pos, dtype=float) - r.pos)
        to_goal = _unit(world.field.our_goal - r.pos)
        d = _unit(to_ball + to_goal)
        return r.pos + self.mark_distance * (d if np.any(d) else to_goal)


class PassBlock(_Covering):
    """Stand in the passing lane from the ball to the ``rank``-th receiver; intercept every moving ball."""

    name = "pass-block"
    idle_name = "pass-block"

    def __init__(self, ctx: SkillContext, home, rank: int = 0, lane_share: float = 0.4, ball_gap: float = 0.35,
                 horizon: float = 3.0) -> None:
        super().__init__(ctx, home, rank, horizon=horizon)
        self.lane_share = float(lane_share)
        self.ball_gap = float(ball_gap)  #: [m]

    def _cover(self, world: WorldState, r: RobotState) -> np.ndarray:
        ball = np.asarray(world.ball.pos, dtype=float)
        lane = r.pos - ball
        n = math.hypot(lane[0], lane[1])
        if n < 1e-6:
            return self.home
        along = min(max(self.lane_share * n, self.ball_gap), max(n - self.ball_gap, 0.5 * n))
        return ball + lane / n * along


def _unit(v) -> np.ndarray:
    v = np.asarray(v, dtype=float)
    n = math.hypot(v[0], v[1])
    return v / n if n > 1e-9 else np.zeros(2)
