"""Shoot at the goal we attack: aim into the widest open interval of the goal mouth.

Every frame the open intervals are recomputed from the ball position and the opponents
(``shot_target.best_shot``); the aim keeps the previous point while it still lies inside an
open interval with ``keep_margin`` to spare (no dithering between two similar gaps). The kick
itself is ``PassToPoint`` at the shot speed (default: the profile's max kick).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ... import debug as dbg
from ...errors import ConfigError
from ...world.state import WorldState
from .base import SkillContext, SkillOutput, as_tuple, find_robot, stop
from .pass_to_point import PassParams, PassState, PassToPoint
from .shot_target import ShotChoice, best_shot


@dataclass(frozen=True, slots=True)
class ShootParams:
    """Parameters of the shot. SI units."""

    kick_speed: float | None = None  #: [m/s] None: the profile's max kick
    post_margin: float = 0.05  #: [m] keep the aim this far inside each post
    keep_margin: float = math.radians(2.0)  #: [rad] keep the previous aim while this far inside an open interval
    include_teammates: bool = True  #: our other robots block the shot too
    kick: PassParams = PassParams()

    def __post_init__(self) -> None:
        if self.kick_speed is not None and not (isinstance(self.kick_speed, (int, float)) and self.kick_speed > 0):
            raise ConfigError(f"shoot kick_speed must be None or > 0 m/s, got {self.kick_speed!r}")
        for key in ("post_margin", "keep_margin"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"shoot {key} must be a finite number >= 0, got {v!r}")


class Shoot:
    """Shoot at the best point of the goal mouth. One instance per shot; ``tick`` every frame."""

    def __init__(self, ctx: SkillContext, params: ShootParams = ShootParams()) -> None:
        self.ctx = ctx
        self.params = params
        self.kicker = PassToPoint(ctx, params.kick)
        self.choice: ShotChoice | None = None  #: the last shot choice (aim point and interval)
        self._aim: np.ndarray | None = None

    def _obstacles(self, world: WorldState, robot_id: int) -> np.ndarray:
        pts = [r.pos for r in world.theirs]
        if self.params.include_teammates:
            pts += [r.pos for r in world.ours if r.robot_id != robot_id]
        return np.asarray(pts, dtype=float).reshape(-1, 2)

    def aim(self, world: WorldState, robot_id: int) -> np.ndarray:
        """[m] the aim point from the ball now (``choice`` updated): the middle of the widest open
        goal interval, or the previous aim while it stays inside an open interval."""
        ctx, p = self.ctx, self.params
        ball = np.asarray(world.ball.pos, dtype=float)
        choice = best_shot(world.field, ball, self._obstacles(world, robot_id), ctx.profile.radius + ctx.ball.radius,
                           p.post_margin)
        self.choice = choice
        aim = choice.point
        if self._aim is not None and self.kicker.state is not PassState.KICKED:
            a_prev = math.atan2(self._aim[1] - ball[1], self._aim[0] - ball[0])
            for lo, hi in choice.open_intervals:
                if lo + p.keep_margin <= a_prev <= hi - p.keep_margin:
                    aim = self._aim
                    break
        self._aim = aim
        return aim

    def tick(self, world: WorldState, robot_id: int) -> SkillOutput:
        ctx, p = self.ctx, self.params
        robot = find_robot(world, robot_id)
        if robot is None:
            return stop(ctx, robot_id, "robot not seen")
        ball = np.asarray(world.ball.pos, dtype=float)
        aim = self.aim(world, robot_id)
        choice = self.choice
        out = self.kicker.tick(world, robot_id, aim, kick_speed=p.kick_speed or ctx.profile.max_kick_speed)
        shapes = list(out.debug)
        e0, e1 = choice.edges
        shapes += [dbg.Line(as_tuple(ball), as_tuple(e0), "#ff66ff", "open interval", "shoot"),
                   dbg.Line(as_tuple(ball), as_tuple(e1), "#ff66ff", "open interval", "shoot"),
                   dbg.Point(as_tuple(aim), "#ff66ff", f"aim ({math.degrees(choice.width):.1f} deg open)", "shoot")]
        info = dict(out.info)
        info["shot"] = choice
        return SkillOutput(out.command, shapes, out.done, out.status, info)
