"""The opponent team: one behaviour per robot, chosen by the scenario's opponent kind.

Kinds (``KINDS``, the same as the scenario format's ``OPPONENT_KINDS``):

- ``stationary-goalie``: the paper's goalkeeper, which stands still (``Stand``);
- ``stationary``: any robot that stands still (``Stand``);
- ``active-goalie``: stays between the ball and the goal it defends (``Goalie``);
- ``interceptor``: a defender that goes to intercept every moving ball at the earliest point
  its bang-bang motion allows (``Intercept``), and otherwise holds its start spot;
- ``man-marker``: intercepts too, and otherwise marks a receiver of ours, the most dangerous
  first (``ManMark``; the k-th man-marker of the team marks the k-th receiver);
- ``pass-blocker``: intercepts too, and otherwise stands in the passing lane from the ball to a
  receiver (``PassBlock``; the k-th pass-blocker blocks the lane to the k-th receiver).

The opponents see the world through their own ``WorldModel`` (in their frame, where they attack
+x); their start spots are given in the simulator's world frame and converted here. Their
debug shapes are returned in the world frame. Robots of stationary kinds need no world at all,
so a team of only those skips the world model (``needs_world``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from .. import debug as dbg
from ..errors import ConfigError
from ..frames import RobotCommand
from ..geometry.field import Field
from ..kick_model import RedirectModel
from ..profiles import RobotProfile
from ..stp.play import Tactic
from ..stp.skills.base import SkillContext
from ..stp.tactics.defending import Goalie, Intercept, ManMark, PassBlock
from ..stp.tactics.holding import Stand
from ..world.ball_model import TwoPhaseBall
from ..world.state import WorldState

KINDS = ("stationary-goalie", "active-goalie", "interceptor", "stationary", "man-marker", "pass-blocker")  #: as the scenario format's
STATIONARY = ("stationary-goalie", "stationary")


@dataclass(frozen=True, slots=True)
class OpponentOutput:
    """The opponents' result for one frame (world-frame debug shapes)."""

    commands: tuple  #: RobotCommand per robot
    debug: list
    tactics: dict = field(default_factory=dict)  #: robot id -> tactic name


def _flip(shape):
    """A debug shape rotated by pi (their frame <-> the world frame)."""
    neg = lambda p: (-float(p[0]), -float(p[1]))  # noqa: E731
    if isinstance(shape, dbg.Line):
        return dbg.Line(neg(shape.a), neg(shape.b), shape.color, shape.label, shape.layer)
    if isinstance(shape, dbg.Point):
        return dbg.Point(neg(shape.p), shape.color, shape.label, shape.layer)
    if isinstance(shape, dbg.Path):
        return dbg.Path(tuple(neg(p) for p in shape.points), shape.color, shape.label, shape.layer)
    if isinstance(shape, dbg.Circle):
        return dbg.Circle(neg(shape.c), shape.r, shape.color, shape.label, shape.layer)
    return shape


class OpponentTeam:
    """Behaviours for the opponents, ids 0.. in the order of ``kinds``.

    ``homes`` [m] are the start spots in the world frame; ``world_attacks_positive_x`` says
    whether this team attacks +x in the world frame (False for yellow against our blue).
    """

    def __init__(self, field: Field, profile: RobotProfile, ball: TwoPhaseBall, kinds, homes, *,
                 team: str = "yellow", world_attacks_positive_x: bool = False, dt: float = 0.01,
                 redirect: RedirectModel = RedirectModel()) -> None:
        kinds = list(kinds)
        homes = [np.asarray(h, dtype=float) for h in homes]
        if len(kinds) != len(homes):
            raise ConfigError(f"{len(kinds)} opponent kinds but {len(homes)} start spots")
        for k in kinds:
            if k not in KINDS:
                raise ConfigError(f"unknown opponent kind {k!r}; expected one of {list(KINDS)}")
        self.field = field
        self.team = team
        self.flip = not world_attacks_positive_x
        self.kinds = kinds
        self.ctx = SkillContext(profile, ball, team, dt, redirect)
        self.tactics: dict[int, Tactic] = {}
        for i, (kind, home) in enumerate(zip(kinds, homes)):
            home_own = -home if self.flip else home
            if kind in STATIONARY:
                self.tactics[i] = Stand(self.ctx)
            elif kind == "active-goalie":
                self.tactics[i] = Goalie(self.ctx)
            elif kind == "man-marker":
                self.tactics[i] = ManMark(self.ctx, home_own, rank=kinds[:i].count(kind))
            elif kind == "pass-blocker":
                self.tactics[i] = PassBlock(self.ctx, home_own, rank=kinds[:i].count(kind))
            else:
                self.tactics[i] = Intercept(self.ctx, home_own)

    @property
    def needs_world(self) -> bool:
        """Whether any robot reacts to the world (else ``tick`` may be given ``world=None``)."""
        return any(k not in STATIONARY for k in self.kinds)

    def tick(self, world: WorldState | None, now: float = 0.0) -> OpponentOutput:
        """One frame: commands for every robot (stationary robots get a stop command)."""
        commands, debug, names = [], [], {}
        for i, tactic in self.tactics.items():
            robot = world.our(i) if world is not None else None
            if isinstance(tactic, Stand) or robot is None:
                commands.append(RobotCommand(self.team, i))
                names[i] = tactic.name if isinstance(tactic, Stand) else "unseen"
                continue
            out = tactic.tick(world, robot)
            commands.append(out.command)
            names[i] = tactic.name
            debug.extend(_flip(s) if self.flip else s for s in out.debug)
        return OpponentOutput(tuple(commands), debug, names)
