"""Configuration of the embedded simulator: ``SimConfig`` (world, timing, contacts, kicker) and ``RobotSpec``.

All values in SI units (m, s, kg, rad). Both are frozen and validated when built: a bad value
raises ``ConfigError`` naming it and what was expected.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field as dc_field

import numpy as np

from ..errors import ConfigError
from ..frames import TEAMS
from ..geometry.field import Field, load_field
from ..kick_model import RedirectModel
from ..profiles import RobotProfile, VisionProfile, load_robot_profile, load_vision_profile
from ..world.ball_model import TwoPhaseBall, load_ball


@dataclass(frozen=True, slots=True)
class RobotSpec:
    """One simulated robot: its team, id and physical profile."""

    team: str  #: "blue" (our team in the embedded setting, attacks +x) or "yellow"
    robot_id: int  #: 0..15, unique within the team
    profile: RobotProfile

    def __post_init__(self) -> None:
        if self.team not in TEAMS:
            raise ConfigError(f"robot team must be one of {TEAMS}, got {self.team!r}")
        if isinstance(self.robot_id, bool) or not isinstance(self.robot_id, int) or not 0 <= self.robot_id < 16:
            raise ConfigError(f"robot_id must be an int in 0..15, got {self.robot_id!r}")
        if not isinstance(self.profile, RobotProfile):
            raise ConfigError(f"robot profile must be a RobotProfile, got {type(self.profile).__name__}")

    @property
    def key(self) -> tuple[str, int]:
        return (self.team, self.robot_id)


def _pair(name: str, value) -> tuple[float, float]:
    try:
        a, b = (float(v) for v in value)
    except (TypeError, ValueError) as exc:
        raise ConfigError(f"{name} must be two numbers (timeconst [s], damping ratio), got {value!r}") from exc
    if not (math.isfinite(a) and math.isfinite(b) and a > 0 and b > 0):
        raise ConfigError(f"{name} must be two finite numbers > 0, got {value!r}")
    return (a, b)


@dataclass(frozen=True, slots=True)
class SimConfig:
    """Everything the simulator needs besides the robots and the random generator."""

    field: Field
    vision: VisionProfile
    ball: TwoPhaseBall = dc_field(default_factory=TwoPhaseBall)  #: the ball the floor contact is calibrated to
    physics_dt: float = 0.001  #: [s] MuJoCo time step
    control_dt: float = 0.01  #: [s] one ``step()``; an integer multiple of physics_dt
    redirect: RedirectModel = dc_field(default_factory=RedirectModel)  #: kick on a moving ball
    #: a kick sets only the ball's linear velocity and keeps its spin (grSim and rSim do this: a
    #: redirected rolling ball then slides and bends towards its old direction); False: the kick
    #: zeroes the spin (the ball starts sliding straight)
    kick_keeps_spin: bool = False
    #: ball-floor MuJoCo friction (sliding [1], torsional [m], rolling [m]); None: calibrated to
    #: ``ball`` by ``sim.ball_physics.calibrate`` (docs/simulator.md). Setting it skips nothing else:
    #: the ball's inertia ratio still comes from the calibration.
    ball_floor_friction: tuple[float, float, float] | None = None
    ball_robot_solref: tuple[float, float] = (0.005, 0.3)  #: [s], [1] ball-robot contact softness (restitution)
    ball_wall_solref: tuple[float, float] = (0.005, 0.3)  #: [s], [1] ball-wall/goal contact softness
    ball_robot_friction: float = 0.2  #: [1] sliding friction of the ball on a robot's body
    #: [m] the kick plate's reach: a kick (IMMEDIATE, or a delayed ON_CONTACT one when it fires)
    #: hits the ball only if it is at most this far in front of the kicker face
    kick_reach: float = 0.01
    touch_tolerance: float = 0.002  #: [m] ball-to-robot gap counted as a touch (the infrared sensor's range)
    kick_cooldown: float = 0.1  #: [s] a kicker fires at most once in this time (recharge)
    #: [s] how long one draw of a robot's drive error (``RobotProfile.drive_noise``) holds
    drive_noise_interval: float = 0.1

    def __post_init__(self) -> None:
        if not isinstance(self.field, Field):
            raise ConfigError(f"SimConfig.field must be a Field, got {type(self.field).__name__}")
        if not isinstance(self.vision, VisionProfile):
            raise ConfigError(f"SimConfig.vision must be a VisionProfile, got {type(self.vision).__name__}")
        if not isinstance(self.ball, TwoPhaseBall):
            raise ConfigError(f"SimConfig.ball must be a TwoPhaseBall, got {type(self.ball).__name__}")
        if not isinstance(self.redirect, RedirectModel):
            raise ConfigError(f"SimConfig.redirect must be a RedirectModel, got {type(self.redirect).__name__}")
        if not isinstance(self.kick_keeps_spin, bool):
            raise ConfigError(f"SimConfig.kick_keeps_spin must be a bool, got {self.kick_keeps_spin!r}")
        for key in ("physics_dt", "control_dt"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"SimConfig.{key} must be a finite number > 0 s, got {v!r}")
        if self.physics_dt > 0.002:
            raise ConfigError(f"SimConfig.physics_dt must be <= 0.002 s (stiff ball contacts are unstable above), "
                              f"got {self.physics_dt!r}")
        ratio = self.control_dt / self.physics_dt
        if ratio < 1 - 1e-9 or abs(ratio - round(ratio)) > 1e-6:
            raise ConfigError(f"SimConfig.control_dt ({self.control_dt!r} s) must be an integer multiple of "
                              f"physics_dt ({self.physics_dt!r} s); the ratio is {ratio:.6g}")
        if self.vision.rate * self.physics_dt > 1.0 + 1e-9:
            raise ConfigError(f"vision rate {self.vision.rate!r} Hz is faster than the physics step "
                              f"({1.0 / self.physics_dt:.0f} Hz); expected at most one capture per physics step")
        v = self.drive_noise_interval
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ConfigError(f"SimConfig.drive_noise_interval must be a finite number > 0 s, got {v!r}")
        for key in ("kick_reach", "touch_tolerance", "kick_cooldown", "ball_robot_friction"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"SimConfig.{key} must be a finite number >= 0, got {v!r}")
        _pair("SimConfig.ball_robot_solref", self.ball_robot_solref)
        _pair("SimConfig.ball_wall_solref", self.ball_wall_solref)
        if self.ball_floor_friction is not None:
            try:
                vals = [float(v) for v in self.ball_floor_friction]
            except (TypeError, ValueError) as exc:
                raise ConfigError(f"SimConfig.ball_floor_friction must be 3 numbers, got {self.ball_floor_friction!r}") from exc
            if len(vals) != 3 or not all(math.isfinite(v) and v >= 0 for v in vals) or vals[0] <= 0:
                raise ConfigError(f"SimConfig.ball_floor_friction must be (sliding > 0, torsional >= 0, rolling >= 0), "
                                  f"got {self.ball_floor_friction!r}")

    @property
    def substeps(self) -> int:
        """Physics steps per control step."""
        return int(round(self.control_dt / self.physics_dt))

    @classmethod
    def from_names(cls, field: str = "f180-2006", vision: str = "realistic", ball: str = "default", **kw) -> "SimConfig":
        """Build from preset names (unknown names raise ConfigError listing the known ones)."""
        return cls(field=load_field(field), vision=load_vision_profile(vision), ball=load_ball(ball), **kw)


def robot_specs(profile: str | RobotProfile, blue: int = 0, yellow: int = 0) -> list[RobotSpec]:
    """``blue`` blue robots (ids 0..) and ``yellow`` yellow robots of one profile (a name or a profile)."""
    prof = load_robot_profile(profile) if isinstance(profile, str) else profile
    return [RobotSpec("blue", i, prof) for i in range(blue)] + [RobotSpec("yellow", i, prof) for i in range(yellow)]


def engine_inputs(config: SimConfig, robots, rng) -> tuple[RobotSpec, ...]:
    """The robots of an engine (``Simulator``, ``RsimEngine``) built from ``config``, ``robots`` and
    ``rng``, checked: a SimConfig, RobotSpecs with no (team, robot_id) twice, a numpy Generator."""
    if not isinstance(config, SimConfig):
        raise ConfigError(f"config must be a SimConfig, got {type(config).__name__}")
    if not isinstance(rng, np.random.Generator):
        raise ConfigError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    specs = tuple(robots)
    for s in specs:
        if not isinstance(s, RobotSpec):
            raise ConfigError(f"robots must be RobotSpec, got {type(s).__name__}")
    keys = [s.key for s in specs]
    dup = sorted({k for k in keys if keys.count(k) > 1})
    if dup:
        raise ConfigError(f"duplicate robots {dup}; each (team, robot_id) must appear once")
    return specs
