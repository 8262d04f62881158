"""Filtered world state: what the AI believes, in our team's frame (we attack +x), SI units.

Produced by the world model from vision frames; consumed by analysis, plays, tactics and
skills. State types are frozen; commands are a different type (``sslcombo.frames``).
"""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np

from ..geometry.field import Field


@dataclass(frozen=True, slots=True)
class BallState:
    """The filtered ball."""

    pos: np.ndarray  #: [m] (2,) position, predicted to the state's time
    vel: np.ndarray  #: [m/s] (2,) velocity
    visible: bool  #: seen in a recent frame (False: coasting on the model)
    t_seen: float  #: [s] capture time of the last accepted detection
    switch_speed: float | None = None  #: [m/s] speed below which it rolls (from the last kick), None: unknown
    kicked_at: float | None = None  #: [s] time of the last detected kick or collision
    status: str = "tracking"  #: "tracking", "coasting", "lost" or "reset"
    #: the state is predicted through a kick by this robot of ours that vision does not show yet
    #: (``world.own_kicks``); None: what vision has shown, predicted to now
    predicted_kick_by: int | None = None
    seen: "BallState | None" = None  #: with a predicted kick: the ball without it (what vision has shown)
    #: the accepted detections since ``kicked_at`` ((t [s], x [m], y [m]), oldest first, the first
    #: 0.75 s): a skill that knows more of the kick than the filter's straight two-phase ball (the
    #: spin it kept) fits its own path to them
    since_kick: tuple = ()

    @property
    def kick_predicted(self) -> bool:
        return self.predicted_kick_by is not None

    @property
    def speed(self) -> float:
        """[m/s]"""
        return float(np.hypot(self.vel[0], self.vel[1]))


@dataclass(frozen=True, slots=True)
class ControlState:
    """Our robot as the next command will find it: predicted through the commands already sent to
    the moment a command sent at the state's time takes effect (the world model's robot response)."""

    lead: float  #: [s] from the state's time to then (the command delay)
    pos: np.ndarray  #: [m] (2,)
    theta: float  #: [rad]
    vel: np.ndarray  #: [m/s] (2,) world-frame velocity just before the command takes effect
    omega: float  #: [rad/s]
    time_constant: float  #: [s] the first-order drive lag the prediction assumed (0: none)
    #: [m/s] (2,) the part of ``vel`` the commands do not explain (drive error seen by vision)
    drift: np.ndarray = field(default_factory=lambda: np.zeros(2))


@dataclass(frozen=True, slots=True)
class RobotState:
    """One filtered robot."""

    robot_id: int
    ours: bool  #: our team (True) or the opponents' (False)
    pos: np.ndarray  #: [m] (2,)
    theta: float  #: [rad] heading, counter-clockwise from +x
    vel: np.ndarray  #: [m/s] (2,) world-frame velocity
    omega: float = 0.0  #: [rad/s]
    visible: bool = True
    t_seen: float = 0.0  #: [s] capture time of the last accepted detection
    #: our robots, when the world model has their response model: the state a command sent now starts from
    control: ControlState | None = None

    @property
    def heading(self) -> np.ndarray:
        """Unit vector of the heading."""
        return np.array([np.cos(self.theta), np.sin(self.theta)])


@dataclass(frozen=True, slots=True)
class WorldState:
    """Everything the AI knows at ``time``."""

    time: float  #: [s] the time the state is predicted to
    field: Field
    ball: BallState
    ours: tuple[RobotState, ...]
    theirs: tuple[RobotState, ...]
    notes: tuple[str, ...] = field(default=())  #: what the world model rejected, coasted or reset
    #: [s] how old the newest vision is when the AI acts on it, as the world model has seen it
    #: (median over its last states of their time minus the newest capture time: the vision
    #: latency plus the wait for the next frame and dropped frames); 0 before any frame
    vision_age: float = 0.0

    def our(self, robot_id: int) -> RobotState | None:
        """Our robot with this id, or None when it is not seen."""
        for r in self.ours:
            if r.robot_id == robot_id:
                return r
        return None

    def their(self, robot_id: int) -> RobotState | None:
        for r in self.theirs:
            if r.robot_id == robot_id:
                return r
        return None
