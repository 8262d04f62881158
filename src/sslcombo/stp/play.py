"""The STP framework: tactics, roles and plays as machinery, free of any concrete behaviour.

Vocabulary of CMDragons' STP (Browning, Bruce, Bowling, Veloso 2005): a *skill* is a
one-robot primitive (``sslcombo.stp.skills``); a *tactic* is a one-robot behaviour with
parameters, built on skills, that reports whether it is running, has succeeded or has failed;
a *play* is a team plan with an applicability condition, termination conditions and, per role,
a sequence of tactics. A play here is a list of *steps*: in each step every role runs one
tactic, and the step ends when the tactics of the step's ``until`` roles have succeeded
(CMDragons' "the play advances when the active tactic completes"). The content (which tactics,
which plays) lives in ``stp.tactics`` and ``stp.plays``; this module only runs them.
"""

from __future__ import annotations

import abc
import enum
from dataclasses import dataclass
from typing import ClassVar, Protocol

from ..errors import InputError, StateError
from ..frames import RobotCommand
from ..world.state import RobotState, WorldState


class TacticStatus(enum.Enum):
    """What a tactic reports each tick."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"  #: its goal is reached (it may keep commanding, e.g. holding a spot)
    FAILED = "failed"  #: it cannot reach its goal any more (the play decides what that means)


class PlayStatus(enum.Enum):
    """A play's state as seen by the selector."""

    RUNNING = "running"
    SUCCEEDED = "succeeded"  #: all steps done (e.g. the final shot is away)
    FAILED = "failed"  #: a termination condition fired or a tactic failed


@dataclass(frozen=True, slots=True)
class TacticOutput:
    """One tactic's result for one tick."""

    command: RobotCommand
    status: TacticStatus = TacticStatus.RUNNING
    debug: tuple = ()  #: shapes of ``sslcombo.debug``
    note: str = ""  #: why it failed, or what it waits for


class Tactic(abc.ABC):
    """A single-robot behaviour with parameters, ticked every frame with the robot it drives."""

    name: ClassVar[str] = "tactic"

    @abc.abstractmethod
    def tick(self, world: WorldState, robot: RobotState) -> TacticOutput:
        """The command for ``robot`` now and the tactic's status."""


class RoleCost(Protocol):
    """Cost [s] (lower is better) of giving a role to a robot; ``inf`` forbids it."""

    def __call__(self, world: WorldState, robot: RobotState) -> float: ...


@dataclass(frozen=True, slots=True)
class Role:
    """A named slot of a play and the cost of filling it with a given robot."""

    name: str
    cost: RoleCost


@dataclass(frozen=True, slots=True)
class PlayStep:
    """One step of a play: a tactic per role; ends when every role in ``until`` has succeeded."""

    name: str
    tactics: dict  #: role name -> Tactic
    until: tuple[str, ...]  #: roles whose success ends the step (empty: never ends by itself)
    timeout: float = float("inf")  #: [s] the play fails if the step lasts longer


@dataclass(frozen=True, slots=True)
class PlayOutput:
    """A play's result for one tick."""

    commands: dict  #: robot id -> RobotCommand
    tactics: dict  #: robot id -> tactic name
    debug: list
    status: PlayStatus
    step: str  #: name of the current step (after this tick's transition)
    reason: str = ""  #: why the play failed or succeeded


@dataclass(slots=True)
class _StepClock:
    started: float | None = None


class Play(abc.ABC):
    """A team plan. Subclasses give roles, applicability, termination and the steps.

    Lifecycle: the selector asks ``applicable(world)``; the team assigns ``roles()`` to robots
    and calls ``begin(world, assignment)``; then ``tick(world, assignment)`` every frame until
    the status is not RUNNING. ``begin`` builds the steps (tactics carry the decision's
    parameters, e.g. the spots chosen at selection time).
    """

    name: ClassVar[str] = "play"

    def __init__(self) -> None:
        self._steps: list[PlayStep] = []
        self._index = 0
        self._clock = _StepClock()
        self._status = PlayStatus.RUNNING
        self._reason = ""

    # -- content hooks ------------------------------------------------------------------
    @abc.abstractmethod
    def roles(self) -> tuple[Role, ...]:
        """The roles, in order of importance (role assignment fills them in this order)."""

    def applicable(self, world: WorldState) -> bool:
        """Whether the play may start in ``world``."""
        return True

    @abc.abstractmethod
    def build_steps(self, world: WorldState, assignment: dict[str, int]) -> list[PlayStep]:
        """The play's steps, built when it starts."""

    def terminated(self, world: WorldState, step: PlayStep, assignment: dict[str, int]) -> str | None:
        """A reason to stop the play now (checked before every tick), or None."""
        return None

    # -- machinery ----------------------------------------------------------------------
    @property
    def status(self) -> PlayStatus:
        return self._status

    @property
    def reason(self) -> str:
        return self._reason

    @property
    def step(self) -> PlayStep | None:
        return self._steps[self._index] if self._index < len(self._steps) else None

    def begin(self, world: WorldState, assignment: dict[str, int]) -> None:
        """Start the play with ``assignment`` (role name -> robot id)."""
        missing = [r.name for r in self.roles() if r.name not in assignment]
        if missing:
            raise InputError(f"play {self.name!r}: roles {missing} are not assigned; the assignment names "
                             f"{sorted(assignment)}")
        self._steps = list(self.build_steps(world, assignment))
        if not self._steps:
            raise StateError(f"play {self.name!r} built no steps; a play needs at least one")
        self._index = 0
        self._clock = _StepClock(world.time)
        self._status = PlayStatus.RUNNING
        self._reason = ""

    def _finish(self, status: PlayStatus, reason: str) -> None:
        self._status = status
        self._reason = reason

    def tick(self, world: WorldState, assignment: dict[str, int]) -> PlayOutput:
        """Run the current step's tactics and advance the step when its roles have succeeded."""
        commands: dict[int, RobotCommand] = {}
        tactics: dict[int, str] = {}
        debug: list = []
        step = self.step
        if self._status is not PlayStatus.RUNNING or step is None:
            return PlayOutput(commands, tactics, debug, self._status, step.name if step else "done", self._reason)
        reason = self.terminated(world, step, assignment)
        if reason is None and self._clock.started is not None and world.time - self._clock.started > step.timeout:
            reason = f"step {step.name} took longer than {step.timeout:.2f} s"
        if reason is not None:
            self._finish(PlayStatus.FAILED, reason)
            return PlayOutput(commands, tactics, debug, self._status, step.name, reason)
        statuses: dict[str, TacticStatus] = {}
        for role, tactic in step.tactics.items():
            rid = assignment.get(role)
            robot = world.our(rid) if rid is not None else None
            if robot is None:
                self._finish(PlayStatus.FAILED, f"robot {rid} of role {role} is not seen")
                return PlayOutput(commands, tactics, debug, self._status, step.name, self._reason)
            out = tactic.tick(world, robot)
            commands[rid] = out.command
            tactics[rid] = tactic.name
            debug.extend(out.debug)
            statuses[role] = out.status
            if out.status is TacticStatus.FAILED and role in step.until:
                self._finish(PlayStatus.FAILED, f"{role}: {tactic.name} failed ({out.note})")
        if self._status is PlayStatus.RUNNING and step.until and all(
                statuses.get(r) is TacticStatus.SUCCEEDED for r in step.until):
            self._index += 1
            self._clock = _StepClock(world.time)
            if self._index >= len(self._steps):
                self._finish(PlayStatus.SUCCEEDED, f"{step.name} done")
        current = self.step
        return PlayOutput(commands, tactics, debug, self._status, current.name if current else step.name, self._reason)

