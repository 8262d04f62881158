"""What one ``Simulator.step`` returns: ground truth, delivered vision frames, robot feedback, events.

All values in SI units, in the simulator's world frame (blue attacks +x).
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from ..frames import VisionFrame

EVENT_KINDS = ("kick", "touch", "goal", "out")


@dataclass(frozen=True, slots=True)
class RobotTruth:
    """One robot's true state."""

    pos: np.ndarray  #: [m] (2,)
    theta: float  #: [rad] heading in (-pi, pi], counter-clockwise from +x
    vel: np.ndarray  #: [m/s] (2,) world frame
    omega: float  #: [rad/s]


class RobotTruths(Mapping):
    """(team, robot_id) -> RobotTruth, read only, built on first access from one snapshot of the state.

    Behaves as a dict (``[key]``, ``get``, ``items``, ``values``, ``len``, iteration in the
    simulator's robot order); ``dict(truths)`` makes a plain one.
    """

    __slots__ = ("_keys", "_index", "_q", "_v", "_q0", "_v0", "_cache")

    def __init__(self, keys: list, index: dict, q: np.ndarray, v: np.ndarray, q0: int = 0, v0: int = 0) -> None:
        self._keys = keys  #: robot keys in order
        self._index = index  #: key -> robot number i; its pose is q[q0 + 3 i : q0 + 3 i + 3]
        self._q = q  #: x, y [m], theta [rad] per robot, from q0 on (a private copy)
        self._v = v  #: vx, vy [m/s], omega [rad/s] per robot, from v0 on (a private copy)
        self._q0, self._v0 = q0, v0
        self._cache: dict = {}

    def __getitem__(self, key) -> "RobotTruth":
        r = self._cache.get(key)
        if r is None:
            i = self._index[key]
            a, b = self._q0 + 3 * i, self._v0 + 3 * i
            q, v = self._q, self._v
            r = RobotTruth(q[a:a + 2], math.remainder(q[a + 2], 2.0 * math.pi), v[b:b + 2], v[b + 2])
            self._cache[key] = r
        return r

    def __iter__(self):
        return iter(self._keys)

    def __len__(self) -> int:
        return len(self._keys)

    def __contains__(self, key) -> bool:
        return key in self._index

    def __repr__(self) -> str:
        return f"RobotTruths({dict(self.items())!r})"


@dataclass(frozen=True, slots=True)
class TruthState:
    """The simulator's true state at ``time``."""

    time: float  #: [s]
    ball_pos: np.ndarray  #: [m] (2,)
    ball_vel: np.ndarray  #: [m/s] (2,)
    robots: Mapping  #: (team, robot_id) -> RobotTruth (a dict, or the simulator's lazy ``RobotTruths``)
    ball_height: float = 0.0  #: [m] height of the ball's centre above the floor
    ball_spin: np.ndarray = field(default_factory=lambda: np.zeros(3))  #: [rad/s] (3,) angular velocity, world frame

    @property
    def ball_slip(self) -> np.ndarray:
        """[m/s] (2,) velocity of the ball's contact point on the floor (zero: rolling)."""
        r = self.ball_height
        return np.array([self.ball_vel[0] - r * self.ball_spin[1], self.ball_vel[1] + r * self.ball_spin[0]])


_SPIN = TruthState.__dict__["ball_spin"]  # the field's slot, under SimTruth's property


class SimTruth(TruthState):
    """The embedded simulator's ``TruthState``: the same fields, but ``ball_spin`` is computed when
    first read, from the ball's quaternion and body-frame angular velocity in the state snapshot
    (only the kicker and ``ball_slip`` read it, and it costs a few microseconds per step)."""

    __slots__ = ("_qp", "_qv")

    @property
    def ball_spin(self) -> np.ndarray:
        """[rad/s] (3,) angular velocity, world frame."""
        spin = _SPIN.__get__(self)
        if spin is None:
            # the free joint's angular velocity is in the ball's frame: rotate it by the ball's
            # quaternion (w, x, y, z): v + 2 w (u x v) + 2 u x (u x v), u = (x, y, z)
            w, x, y, z = self._qp[3:7].tolist()
            a, b, c = self._qv[3:6].tolist()
            tx, ty, tz = 2.0 * (y * c - z * b), 2.0 * (z * a - x * c), 2.0 * (x * b - y * a)
            spin = np.array([a + w * tx + (y * tz - z * ty), b + w * ty + (z * tx - x * tz),
                             c + w * tz + (x * ty - y * tx)])
            _SPIN.__set__(self, spin)
        return spin

    @ball_spin.setter
    def ball_spin(self, value) -> None:  # the dataclass's __init__, replace and unpickling set it
        _SPIN.__set__(self, value)


_TRUTH_SLOTS = (tuple(TruthState.__dict__[k].__set__ for k in ("time", "ball_pos", "ball_vel", "robots", "ball_height"))
                + (_SPIN.__set__, SimTruth.__dict__["_qp"].__set__, SimTruth.__dict__["_qv"].__set__))


def sim_truth(time: float, qp: np.ndarray, qv: np.ndarray, robots: Mapping, _new=object.__new__,
              _s=_TRUTH_SLOTS) -> SimTruth:
    """The ``SimTruth`` of a snapshot ``qp``/``qv`` (copies of MuJoCo's qpos/qvel, the ball's free
    joint first), built by its slots (no dataclass ``__init__``: one per step)."""
    o = _new(SimTruth)
    _s[0](o, time)
    _s[1](o, qp[0:2])
    _s[2](o, qv[0:2])
    _s[3](o, robots)
    _s[4](o, float(qp[2]))
    _s[5](o, None)
    _s[6](o, qp)
    _s[7](o, qv)
    return o


@dataclass(frozen=True, slots=True)
class RobotFeedback:
    """What a robot's own sensors report for the last step."""

    ball_contact: bool  #: the ball sensor felt the ball at the kicker face at some time during the step
    kicked: bool  #: the kicker fired during the step


@dataclass(frozen=True, slots=True)
class SimEvent:
    """Something the referee or the kicker noticed."""

    t: float  #: [s] simulation time
    kind: str  #: one of EVENT_KINDS
    team: str | None  #: kick/touch: the robot's team; goal: the scoring team; out: the last team to touch
    robot_id: int | None  #: kick/touch: the robot; out/goal: the last robot to touch (if any)
    detail: dict  #: kind-specific data (see docs/simulator.md)


@dataclass(frozen=True, slots=True)
class Observation:
    """The result of one control step."""

    time: float  #: [s] simulation time at the end of the step
    frames: tuple[VisionFrame, ...]  #: vision frames delivered (t_sent) during this step, oldest first
    truth: TruthState
    feedback: dict  #: (team, robot_id) -> RobotFeedback
    events: tuple[SimEvent, ...]
