"""Receiving: take the speed out of a pass and hold the ball at the kicker (``stp.skills.receive``),
then shoot it from there (``stp.skills.pivot_shot``: turn round the ball, the face kept at it).

Used by C when the play finishes with a received ball and a shot from rest
(``PlayParams.c_finish``: "receive", or "auto" when the play predicts it does better than the
one-touch shot) instead of the one-touch shot of the direct play.
"""

from __future__ import annotations

from ...world.state import RobotState, WorldState
from ..play import Tactic, TacticOutput, TacticStatus
from ..skills.base import SkillContext
from ..skills.pivot_shot import PivotShot as PivotShotSkill
from ..skills.pivot_shot import PivotState
from ..skills.receive import Receive as ReceiveSkill
from ..skills.receive import ReceiveState


class Receive(Tactic):
    """Receive the ball (succeeds once it lies at the kicker face)."""

    name = "receive"

    def __init__(self, ctx: SkillContext) -> None:
        self.skill = ReceiveSkill(ctx)

    def tick(self, world: WorldState, robot: RobotState) -> TacticOutput:
        out = self.skill.tick(world, robot.robot_id)
        done = self.skill.state is ReceiveState.RECEIVED
        return TacticOutput(out.command, TacticStatus.SUCCEEDED if done else TacticStatus.RUNNING,
                            tuple(out.debug), out.status)


class PivotShoot(Tactic):
    """Shoot the ball lying at the kicker: turn round it and kick (succeeds when it is away)."""

    name = "shoot"

    def __init__(self, ctx: SkillContext, kick_speed: float) -> None:
        self.skill = PivotShotSkill(ctx, kick_speed)

    def tick(self, world: WorldState, robot: RobotState) -> TacticOutput:
        out = self.skill.tick(world, robot.robot_id)
        done = self.skill.state is PivotState.KICKED
        return TacticOutput(out.command, TacticStatus.SUCCEEDED if done else TacticStatus.RUNNING,
                            tuple(out.debug), out.status)
