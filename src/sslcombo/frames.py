"""Messages that cross the pipe's ends: vision frames in, robot commands out.

Both the embedded simulator and the network protocol layer produce ``VisionFrame`` and consume
``RobotCommand``; the AI does not know which one it talks to. SI units, world frame of the
producer (the protocol layer converts mm and flips sides at its boundary).
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

from .errors import InputError

TEAMS = ("blue", "yellow")


class KickMode(enum.Enum):
    """What the kicker does with a command's ``kick_speed``."""

    NONE = "none"  #: do not kick
    IMMEDIATE = "immediate"  #: kick now if the ball is at the kicker, else never this cycle
    ON_CONTACT = "on_contact"  #: arm the kicker: fire the moment the ball sensor feels the ball


_NUMBERS = ("forward", "left", "angular", "kick_speed", "dribbler")  #: a RobotCommand's number fields


@dataclass(frozen=True, slots=True)
class RobotCommand:
    """One robot's command for one control cycle, in the robot's own frame."""

    team: str  #: "blue" or "yellow"
    robot_id: int  #: id within the team, 0..15
    forward: float = 0.0  #: [m/s] velocity along the heading
    left: float = 0.0  #: [m/s] velocity to the robot's left
    angular: float = 0.0  #: [rad/s] counter-clockwise
    kick_speed: float = 0.0  #: [m/s] flat kick speed, used per ``kick_mode``
    kick_mode: KickMode = KickMode.NONE
    dribbler: float = 0.0  #: [1] dribbler power, 0..1

    def __post_init__(self) -> None:
        if self.team not in TEAMS:
            raise InputError(f"command team must be one of {TEAMS}, got {self.team!r}")
        if not isinstance(self.robot_id, int) or not 0 <= self.robot_id < 16:
            raise InputError(f"command robot_id must be an int in 0..15, got {self.robot_id!r}")
        for key, v in zip(_NUMBERS, (self.forward, self.left, self.angular, self.kick_speed, self.dribbler)):
            if not ((type(v) is float or isinstance(v, (int, float))) and math.isfinite(v)):
                raise InputError(f"command {key} for {self.team} {self.robot_id} must be finite, got {v!r}")
        if self.kick_speed < 0:
            raise InputError(f"command kick_speed must be >= 0 m/s, got {self.kick_speed!r}")
        if not isinstance(self.kick_mode, KickMode):
            raise InputError(f"command kick_mode must be a KickMode, got {self.kick_mode!r}")


@dataclass(frozen=True, slots=True)
class BallDetection:
    """One ball seen by the camera. [m]"""

    x: float
    y: float
    confidence: float = 1.0


@dataclass(frozen=True, slots=True)
class RobotDetection:
    """One robot seen by the camera."""

    robot_id: int
    x: float  #: [m]
    y: float  #: [m]
    orientation: float  #: [rad] heading, counter-clockwise from +x
    confidence: float = 1.0


@dataclass(frozen=True, slots=True)
class VisionFrame:
    """The content of an SSL detection frame, in SI units."""

    frame_number: int
    t_capture: float  #: [s] when the image was taken (simulation clock)
    t_sent: float  #: [s] when the frame was delivered (t_capture + processing delay)
    camera_id: int
    balls: tuple[BallDetection, ...]
    robots_blue: tuple[RobotDetection, ...]
    robots_yellow: tuple[RobotDetection, ...]
