"""The test bed: the narrow interface through which the calibration routine drives a field.

A team calibrating its robots sees what any team sees -- vision frames, its robots' own feedback
(ball sensor, kicker fired) -- and can place its robots and the ball (by hand, or with the
simulation protocol's teleport). ``TestBed`` is exactly that and nothing more: the routine never
reads a simulator's truth, config or events. ``EngineBed`` adapts an in-process engine
(``sslcombo.sim.Simulator``, ``sslcombo.sim.rsim_backend.RsimEngine``: anything with
``arrange(robots, ball)`` and ``step(commands) -> Observation``) to it; it keeps the engine only
inside two closures and hands out new ``BedObservation`` objects, never the engine's own. A
network bed (grSim, ER-Force simulator: ssl-vision frames in, commands and teleports out) can
implement the same protocol later.

The ball is only ever placed at rest: rSim cannot give a placed ball a velocity, and a moving
ball comes from a robot's pass on every engine.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Callable, Mapping, Protocol, Sequence

from ..errors import ConfigError
from ..frames import RobotCommand, VisionFrame
from ..geometry.field import Field

RobotKey = tuple[str, int]


@dataclass(frozen=True, slots=True)
class Feedback:
    """What one robot's own sensors reported for the last control step."""

    ball_contact: bool  #: the ball sensor felt the ball at the kicker face during the step
    kicked: bool  #: the kicker fired during the step, or (a bed that infers kicks) the bed learnt of a kick
    #: [s] (t0, t1) when the kick happened, on the bed's clock (None: during the step that reports it)
    kick_window: tuple[float, float] | None = None


@dataclass(frozen=True, slots=True)
class BedObservation:
    """What one control step of a test bed delivers."""

    time: float  #: [s] the bed's clock at the end of the step (commands passed to the next step are sent then)
    frames: tuple[VisionFrame, ...]  #: vision frames delivered during the step, oldest first
    feedback: Mapping[RobotKey, Feedback]  #: our robots' feedback for the step


class TestBed(Protocol):
    """A field the routine can drive: place, command, observe."""

    __test__ = False  # not a pytest class

    name: str  #: what the bed is ("mujoco", "rsim", later "grsim", "erforce"), for the file's provenance
    field: Field  #: the field's geometry (a team knows it; on the network from the geometry packet)
    robots: tuple[RobotKey, ...]  #: the robots the routine may use
    control_dt: float  #: [s] one ``step``
    feedback_delay: float  #: [s] how late ``kicked`` may come after the kick (0: in the same step)

    @property
    def time(self) -> float:
        """[s] the bed's clock now."""

    def place(self, robots: Mapping[RobotKey, Sequence[float]], ball: Sequence[float] | None = None,
              ball_velocity: Sequence[float] | None = None) -> None:
        """Teleport robots to (x, y [m], theta [rad]) at rest, and the ball to (x, y) [m], at rest or
        rolling in without spin at ``ball_velocity`` (vx, vy) [m/s]."""

    def step(self, commands: Sequence[RobotCommand] = ()) -> BedObservation:
        """Send one command per robot (others stop) and advance one control step."""


class EngineBed:
    """``TestBed`` over an in-process engine; it exposes nothing of the engine but frames and feedback."""

    __slots__ = ("name", "field", "robots", "control_dt", "feedback_delay", "_place", "_step", "_clock")

    def __init__(self, engine, *, name: str, field: Field, robots: Sequence[RobotKey], control_dt: float) -> None:
        for what in ("arrange", "step"):
            if not callable(getattr(engine, what, None)):
                raise ConfigError(f"engine must have a callable {what}(); got {type(engine).__name__}")
        if not isinstance(field, Field):
            raise ConfigError(f"bed field must be a Field, got {type(field).__name__}")
        if not (isinstance(control_dt, (int, float)) and control_dt > 0):
            raise ConfigError(f"bed control_dt must be > 0 s, got {control_dt!r}")
        keys = tuple((str(t), int(i)) for t, i in robots)
        if not keys:
            raise ConfigError("a test bed needs at least one robot")
        self.name = str(name)
        self.field = field
        self.robots = keys
        self.control_dt = float(control_dt)
        self.feedback_delay = 0.0  #: an engine's sensors report a kick in its step
        self._place, self._step, self._clock = _link(engine, keys)

    @property
    def time(self) -> float:
        """[s] the bed's clock now."""
        return self._clock()

    def place(self, robots: Mapping[RobotKey, Sequence[float]], ball: Sequence[float] | None = None,
              ball_velocity: Sequence[float] | None = None) -> None:
        """Teleport robots (x, y, theta) at rest and the ball (x, y), at rest or moving at ``ball_velocity``."""
        poses = {}
        for key, pose in robots.items():
            if key not in self.robots:
                raise ConfigError(f"robot {key} is not one of the bed's robots {list(self.robots)}")
            x, y, th = (float(v) for v in pose)
            poses[key] = (x, y, th)
        if ball is None:
            if ball_velocity is not None:
                raise ConfigError("a ball velocity needs a ball position")
            self._place(poses, None)
        elif ball_velocity is None:
            self._place(poses, (float(ball[0]), float(ball[1])))
        else:
            self._place(poses, (float(ball[0]), float(ball[1]), float(ball_velocity[0]), float(ball_velocity[1])))

    def step(self, commands: Sequence[RobotCommand] = ()) -> BedObservation:
        """One control step; only our robots' feedback and the delivered frames come back."""
        return self._step(list(commands))


def _link(engine, keys: tuple[RobotKey, ...]) -> tuple[Callable, Callable, Callable]:
    """Closures over the engine: place, step (frames and feedback only) and the clock."""
    state = {"time": float(getattr(engine, "time", 0.0))}
    arrange, step = engine.arrange, engine.step

    def place(poses, ball) -> None:
        arrange(poses, ball=ball)

    def advance(commands) -> BedObservation:
        obs = step(commands)
        fb = obs.feedback
        feedback = {k: Feedback(bool(fb[k].ball_contact), bool(fb[k].kicked)) for k in keys if k in fb}
        state["time"] = float(obs.time)
        return BedObservation(float(obs.time), tuple(obs.frames), feedback)

    def clock() -> float:
        return state["time"]

    return place, advance, clock
