"""From what the AI wants its robots to do to what it must send them: the calibrated actuators.

The skills think in *achieved* figures: the ball's launch speed, the robot's velocity. A team's
robots do not achieve what they are told: a kicker launches ``gain * commanded + offset``, a
drive runs at ``gain`` times its command. ``Actuation`` holds those figures per robot (from a
calibration, ``calibration.Calibration``) and turns each wanted command into the one to send;
a robot it does not know is sent what it was meant to get. Kicks stay within the robot's
``max_kick_speed``, velocities within its ``max_speed``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

from ..errors import ConfigError
from ..frames import KickMode, RobotCommand


@dataclass(frozen=True, slots=True)
class RobotActuation:
    """One robot's kicker and drive."""

    kick_gain: float = 1.0  #: [1] launch speed per commanded kick speed
    kick_offset: float = 0.0  #: [m/s] launch speed at a commanded 0+
    drive_gain: float = 1.0  #: [1] achieved / commanded velocity (forward, left and turning)

    def __post_init__(self) -> None:
        for key in ("kick_gain", "drive_gain"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and 0.2 <= v <= 5.0):
                raise ConfigError(f"actuation {key} must be in [0.2, 5], got {v!r}")
        if not (isinstance(self.kick_offset, (int, float)) and math.isfinite(self.kick_offset)
                and abs(self.kick_offset) <= 2.0):
            raise ConfigError(f"actuation kick_offset must be within +-2 m/s, got {self.kick_offset!r}")


@dataclass(frozen=True, slots=True)
class Actuation:
    """The actuators of our robots, by robot id."""

    robots: dict = field(default_factory=dict)  #: robot id -> RobotActuation
    max_kick_speed: float = math.inf  #: [m/s] the kicker's cap (the robot profile's)
    max_speed: float = math.inf  #: [m/s] the drive's cap (the robot profile's, or the speed limit)

    def command(self, c: RobotCommand) -> RobotCommand:
        """The command to send for the wanted command ``c``."""
        a = self.robots.get(c.robot_id)
        if a is None:
            return c
        kick = c.kick_speed
        if c.kick_mode is not KickMode.NONE and kick > 0:
            kick = min(max((kick - a.kick_offset) / a.kick_gain, 0.0), self.max_kick_speed)
        g = a.drive_gain
        fwd, left = c.forward / g, c.left / g
        sp = math.hypot(fwd, left)
        if sp > self.max_speed:  # a slow drive cannot be sped up beyond what the robot is allowed
            fwd, left = fwd * self.max_speed / sp, left * self.max_speed / sp
        return replace(c, forward=fwd, left=left, angular=c.angular / g, kick_speed=kick)
