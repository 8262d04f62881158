"""Robot profiles and vision profiles, loaded from data/robots.toml and data/vision.toml."""

from __future__ import annotations

import math
from dataclasses import dataclass, replace

from ._config import load_named, names
from .errors import ConfigError


@dataclass(frozen=True, slots=True)
class RobotProfile:
    """Physical and motion limits of one robot type. SI units."""

    name: str
    source: str
    radius: float  #: [m] body radius
    height: float  #: [m]
    kicker_offset: float  #: [m] distance from the centre to the flat front (kicker face)
    mass: float  #: [kg]
    wheels: int  #: number of omni wheels
    max_speed: float  #: [m/s] translational speed cap
    acceleration: float  #: [m/s^2] speeding-up limit
    braking: float  #: [m/s^2] slowing-down limit
    max_angular_speed: float  #: [rad/s]
    angular_acceleration: float  #: [rad/s^2]
    max_kick_speed: float  #: [m/s] flat kick cap (commands above are clamped with a warning)
    kick_speed_sigma: float  #: [1] relative 1-sigma kick speed error
    kick_angle_sigma: float  #: [rad] 1-sigma kick direction error
    ball_sensor: str  #: "infrared" or "light-barrier": fires on ball contact with the kicker
    #: [s] first-order time constant of the achieved velocity following the commanded one (motor
    #: and wheel response, inside the acceleration limits); 0: follows at once
    drive_time_constant: float = 0.0
    #: [1] relative 1-sigma error of the achieved velocity (wheel slip, motor spread): each of
    #: forward and left gets an error of this size times the commanded forward and left speeds
    #: (so speed and direction errors), angular times the commanded angular speed; redrawn per
    #: robot every ``SimConfig.drive_noise_interval``
    drive_noise: float = 0.0
    #: [s] from the trigger (ball sensor, or an IMMEDIATE command's arrival) to the kick plate
    #: reaching the ball; the kick happens only if the ball is still in the plate's reach then
    kick_delay: float = 0.0
    #: [1] achieved / commanded velocity of this robot's drive, persistent (a robot 5 % slow stays
    #: slow); applied before the speed cap. The nominal profiles have 1; a plant draws it per robot
    drive_gain: float = 1.0
    #: [1] achieved / commanded kick speed of this robot's kicker, before the per-kick noise
    kick_gain: float = 1.0

    def __post_init__(self) -> None:
        for key in ("drive_gain", "kick_gain"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v > 0):
                raise ConfigError(f"robot profile {self.name!r}: {key} must be a finite number > 0, got {v!r}")
        for key in ("radius", "height", "kicker_offset", "mass", "max_speed", "acceleration", "braking",
                    "max_angular_speed", "angular_acceleration", "max_kick_speed"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and v > 0):
                raise ConfigError(f"robot profile {self.name!r}: {key} must be > 0, got {v!r}")
        for key in ("drive_time_constant", "drive_noise", "kick_delay"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"robot profile {self.name!r}: {key} must be a finite number >= 0, got {v!r}")
        for key in ("kick_speed_sigma", "kick_angle_sigma"):
            if not getattr(self, key) >= 0:
                raise ConfigError(f"robot profile {self.name!r}: {key} must be >= 0, got {getattr(self, key)!r}")
        if self.kicker_offset > self.radius:
            raise ConfigError(f"robot profile {self.name!r}: kicker_offset must be <= radius")

    def limited(self, max_speed: float | None) -> "RobotProfile":
        """This profile with the speed cap lowered to ``max_speed`` [m/s] (e.g. 1.0 in the paper)."""
        if max_speed is None:
            return self
        if not (max_speed > 0):
            raise ConfigError(f"speed limit must be > 0 m/s, got {max_speed!r}")
        return replace(self, max_speed=min(self.max_speed, float(max_speed)))


@dataclass(frozen=True, slots=True)
class VisionProfile:
    """What the embedded simulator's camera and radio get wrong (the realism profile). SI units."""

    name: str
    source: str
    rate: float  #: [Hz] frames per second
    ball_sigma: float  #: [m] 1-sigma ball position noise
    robot_sigma: float  #: [m] 1-sigma robot position noise
    robot_angle_sigma: float  #: [rad] 1-sigma robot orientation noise
    delay: float  #: [s] capture to delivery
    ball_miss: float  #: [1] probability a ball detection is missing
    robot_miss: float  #: [1] probability a robot detection is missing
    frame_drop: float  #: [1] probability a whole frame is lost
    #: [s] from the AI sending a command to the robot receiving it (radio link; the robot acts on it then)
    command_delay: float = 0.0
    #: [1] probability that one robot's command of one control step is lost (the robot keeps the last one)
    command_loss: float = 0.0

    def __post_init__(self) -> None:
        if not self.rate > 0:
            raise ConfigError(f"vision profile {self.name!r}: rate must be > 0 Hz, got {self.rate!r}")
        if not (isinstance(self.command_delay, (int, float)) and math.isfinite(self.command_delay)
                and self.command_delay >= 0):
            raise ConfigError(f"vision profile {self.name!r}: command_delay must be a finite number >= 0 s, "
                              f"got {self.command_delay!r}")
        if not (isinstance(self.command_loss, (int, float)) and 0 <= self.command_loss < 1):
            raise ConfigError(f"vision profile {self.name!r}: command_loss must be in [0, 1), got {self.command_loss!r}")
        for key in ("ball_sigma", "robot_sigma", "robot_angle_sigma", "delay"):
            if not getattr(self, key) >= 0:
                raise ConfigError(f"vision profile {self.name!r}: {key} must be >= 0, got {getattr(self, key)!r}")
        for key in ("ball_miss", "robot_miss", "frame_drop"):
            if not 0 <= getattr(self, key) < 1:
                raise ConfigError(f"vision profile {self.name!r}: {key} must be in [0, 1), got {getattr(self, key)!r}")


def load_robot_profile(name: str) -> RobotProfile:
    """Load a robot profile ('cmrd2006', 'modern'); unknown names raise ConfigError."""
    return load_named(RobotProfile, "robots.toml", name, "robot profile")


def load_vision_profile(name: str) -> VisionProfile:
    """Load a vision profile ('realistic', 'ideal'); unknown names raise ConfigError."""
    return load_named(VisionProfile, "vision.toml", name, "vision profile")


def robot_profile_names() -> list[str]:
    return names("robots.toml")


def vision_profile_names() -> list[str]:
    return names("vision.toml")
