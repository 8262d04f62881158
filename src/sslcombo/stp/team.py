"""Our team's AI for one frame: world state in, one command per robot out.

``TeamAI.tick(world)`` asks the ``Selector`` for a play when none is running, assigns its roles
(``stp.roles.assign``, or the fixed roles it was given), ticks the play, and gives every robot
without a role a ``Hold`` tactic. It works in our team's frame (we attack +x, as the world model
delivers it) and knows nothing of where the world states come from: the embedded simulator's
episode runner and the standalone ``sslcombo ai`` process (vision over UDP) drive it alike. It
imports no simulator code.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..frames import RobotCommand
from ..kick_model import RedirectModel
from ..profiles import RobotProfile
from ..world.ball_model import TwoPhaseBall
from ..world.state import WorldState
from .actuation import Actuation
from .params import PlayParams
from .play import Play, PlayStatus
from .plays.common import PlayContext
from .roles import assign
from .selector import Decision, Selector
from .skills.base import SkillContext
from .tactics.holding import Hold

__all__ = ["PlayParams", "TeamAI", "TeamOutput"]

ROLE_KEEP = 0.3  #: [s] role assignment favours the previous assignment by this much


@dataclass(frozen=True, slots=True)
class TeamOutput:
    """The team's result for one frame."""

    commands: tuple  #: RobotCommand per seen robot of ours
    debug: list  #: ``sslcombo.debug`` shapes, in our team's frame
    play: str  #: the running play ("shoot", "direct-pass", "123", "open-space") or the selector's phase
    tactics: dict  #: robot id -> tactic name
    roles: dict = field(default_factory=dict)  #: role name ("A", "B", "C") -> robot id
    step: str = ""  #: the play's current step
    #: the commands as the skills meant them (achieved speeds), before the calibrated actuation
    #: turned them into ``commands``; what the world model's response model should be told
    intended: tuple = ()


class TeamAI:
    """The selection procedure, the plays and the role assignment of one team.

    ``roles`` fixes which robot plays A, B and C (the episode runner does, from the scenario);
    without it A is the robot nearest to the ball and the rest are assigned by cost.
    ``opponent_profile`` is what the dominant region assumes of the opponents (default: ours).
    """

    def __init__(self, field, profile: RobotProfile, ball: TwoPhaseBall, team: str = "blue", *,
                 params: PlayParams = PlayParams(), roles: dict | None = None,
                 redirect: RedirectModel = RedirectModel(), dt: float = 0.01,
                 opponent_profile: RobotProfile | None = None, actuation: Actuation | None = None,
                 rng=None) -> None:
        self.field = field
        self.team = team
        self.ctx = PlayContext(SkillContext(profile, ball, team, dt, redirect), params, opponent_profile)
        self.selector = Selector(self.ctx, roles, rng)  # rng: the positioning search's candidates
        self.fixed_roles = dict(roles) if roles else None
        self.play: Play | None = None
        self.assignment: dict[str, int] = {}
        self._idle: dict[int, Hold] = {}
        self.actuation = actuation  #: calibrated kickers and drives (None: sent as meant)

    @property
    def decisions(self) -> list[Decision]:
        """Every decision of the selection procedure so far."""
        return self.selector.decisions

    def _assign(self, world: WorldState, play: Play) -> dict[str, int]:
        if self.fixed_roles:
            sel = self.selector.roles
            return {r.name: sel.get(r.name, self.fixed_roles.get(r.name)) for r in play.roles()}
        # A is decided by the selector (the robot at the ball); the others by cost
        a = self.selector.roles.get("A")
        others = [r for r in play.roles() if r.name != "A"]
        ids = [r.robot_id for r in world.ours if r.robot_id != a]
        result = assign(world, tuple(others), robot_ids=ids, previous=self.assignment, keep=ROLE_KEEP).roles
        if a is not None and any(r.name == "A" for r in play.roles()):
            result["A"] = a
        return result

    def tick(self, world: WorldState) -> TeamOutput:
        """One frame of the team."""
        if not world.ours:
            return TeamOutput((), [], self.selector.phase.value, {})
        if self.play is None or self.play.status is not PlayStatus.RUNNING:
            finished, self.play = self.play, None
            nxt = self.selector.next_play(world, finished)
            if nxt is not None:
                assignment = self._assign(world, nxt)
                if all(v is not None and world.our(v) is not None for v in assignment.values()):
                    nxt.begin(world, assignment)
                    self.play, self.assignment = nxt, assignment
                    self._idle.clear()
        commands: dict[int, RobotCommand] = {}
        tactics: dict[int, str] = {}
        debug: list = []
        name, step = self.selector.phase.value, ""
        if self.play is not None:
            out = self.play.tick(world, self.assignment)
            commands.update(out.commands)
            tactics.update(out.tactics)
            debug.extend(out.debug)
            name, step = self.play.name, out.step
        for r in world.ours:
            if r.robot_id not in commands:
                hold = self._idle.setdefault(r.robot_id, Hold(self.ctx.skill))
                o = hold.tick(world, r)
                commands[r.robot_id] = o.command
                tactics[r.robot_id] = hold.name
        roles = dict(self.assignment) if self.play is not None else dict(self.selector.roles)
        meant = tuple(commands[k] for k in sorted(commands))
        sent = meant if self.actuation is None else tuple(self.actuation.command(c) for c in meant)
        return TeamOutput(sent, debug, name, tactics, roles, step, meant)
