"""The AI's model of how one of our robots follows its velocity commands (the robot response).

A command sent at ``t`` reaches the robot ``command_delay`` later (the radio). The robot's drive
then moves its velocity towards the command -- turned into the world frame at the heading the
robot has when the packet arrives, capped at ``max_speed`` -- by the fraction
``k = 1 - exp(-period / time_constant)`` of the difference (a first-order lag, sampled at the
command period), that change capped at ``acceleration``/``braking`` times the period (braking
when the change points against the velocity), and holds it in the world frame until the next
packet. The heading rate follows the same lag within ``angular_acceleration``. With
``time_constant`` 0 and no limits the robot does what it is told at once.

These are nominal figures a team measures on its own robots (a step response, a radio round
trip): ``RobotResponse.of`` takes them from a ``RobotProfile`` and a ``VisionProfile``. The
random parts of a real drive (per-robot speed errors, lost packets) are not in it; the world
model's vision updates correct them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

from ..errors import ConfigError

_INF = math.inf


@dataclass(frozen=True, slots=True)
class RobotResponse:
    """Nominal response of one robot to its commands. SI units (s, m/s, m/s^2, rad/s, rad/s^2)."""

    time_constant: float = 0.0  #: [s] first-order lag of the achieved velocity behind the command; 0: none
    command_delay: float = 0.0  #: [s] from sending a command to the robot acting on it
    period: float = 0.01  #: [s] how long the robot holds each command (the AI's control period)
    max_speed: float = _INF  #: [m/s] the robot caps the commanded velocity here
    acceleration: float = _INF  #: [m/s^2] speeding-up limit of the drive
    braking: float = _INF  #: [m/s^2] slowing-down limit
    max_angular_speed: float = _INF  #: [rad/s]
    angular_acceleration: float = _INF  #: [rad/s^2]
    #: ``gain``, computed once (``respond`` runs for every command of every robot in every state)
    _k: float = field(init=False, repr=False, compare=False)

    def __post_init__(self) -> None:
        for name in ("time_constant", "command_delay"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"robot response {name} must be a finite number >= 0 s, got {v!r}")
        if not (isinstance(self.period, (int, float)) and math.isfinite(self.period) and self.period > 0):
            raise ConfigError(f"robot response period must be a finite number > 0 s, got {self.period!r}")
        for name in ("max_speed", "acceleration", "braking", "max_angular_speed", "angular_acceleration"):
            v = getattr(self, name)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and v > 0 and not math.isnan(v)):
                raise ConfigError(f"robot response {name} must be a number > 0 (inf: no limit), got {v!r}")
        object.__setattr__(self, "_k", lag_gain(self.period, self.time_constant))

    @classmethod
    def of(cls, profile, vision=None, *, period: float, command_delay: float | None = None) -> "RobotResponse":
        """The response of a robot of ``profile`` (``RobotProfile``) commanded every ``period`` [s].

        ``command_delay`` [s] defaults to ``vision.command_delay`` (the radio of a ``VisionProfile``),
        or 0 without one.
        """
        if command_delay is None:
            command_delay = float(getattr(vision, "command_delay", 0.0)) if vision is not None else 0.0
        return cls(time_constant=float(profile.drive_time_constant), command_delay=float(command_delay),
                   period=float(period), max_speed=float(profile.max_speed),
                   acceleration=float(profile.acceleration), braking=float(profile.braking),
                   max_angular_speed=float(profile.max_angular_speed),
                   angular_acceleration=float(profile.angular_acceleration))

    @property
    def gain(self) -> float:
        """[1] the lag's fraction ``k`` of the difference to the command taken per period."""
        return self._k

    def respond(self, vx: float, vy: float, w: float, theta: float, forward: float, left: float,
                angular: float) -> tuple[float, float, float]:
        """The velocity (vx, vy [m/s], w [rad/s]) after a command (robot frame) arrives at heading ``theta``."""
        c, s = math.cos(theta), math.sin(theta)
        tx = c * forward - s * left
        ty = s * forward + c * left
        sp = math.hypot(tx, ty)
        if sp > self.max_speed:
            tx *= self.max_speed / sp
            ty *= self.max_speed / sp
        k = self._k
        dx = (tx - vx) * k
        dy = (ty - vy) * k
        cap = (self.braking if dx * vx + dy * vy < 0.0 else self.acceleration) * self.period
        n = math.hypot(dx, dy)
        if n > cap:
            dx *= cap / n
            dy *= cap / n
        wt = min(max(angular, -self.max_angular_speed), self.max_angular_speed)
        step = self.angular_acceleration * self.period
        dw = min(max((wt - w) * k, -step), step)
        return vx + dx, vy + dy, w + dw


def lag_gain(period: float, time_constant: float) -> float:
    """[1] ``1 - exp(-period / time_constant)`` (1 without a lag)."""
    if time_constant <= 0.0:
        return 1.0
    return -math.expm1(-period / time_constant)
