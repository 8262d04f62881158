"""The plant: what the simulated world *is* (ball, kicker, robots, camera), drawn from a profile.

The AI never sees a ``Plant``: it is built from nominal models or a calibration. A plant
profile (``data/plants.toml``) gives, per quantity, a fixed value, a uniform range, or nothing
(the nominal value: the scenario's ball, vision profile and robot profile). ``draw_plant`` turns
a profile and a *plant seed* into one concrete plant: one ball, one kicker law, one camera and
radio, and per robot its own drive lag, drive gain and kicker gain. A team's field and robots
stay the same through a match, so a plant is drawn once per plant seed and kept across the
trials run on it (``plant_seed``); the per-trial noise is the episode's own generator.

Draws come from their own generators (``SeedSequence(seed)`` for the world, one per robot from
``(seed, team, id)``), never from the episode's: the ``exact`` profile draws nothing and gives
the nominal models, so today's episodes are reproduced bit for bit.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, replace
from typing import Sequence

import numpy as np

from ..data import load_table
from ..errors import ConfigError
from ..kick_model import RedirectModel
from ..profiles import RobotProfile, VisionProfile
from ..world.ball_model import TwoPhaseBall
from .config import RobotSpec

#: world quantities: key -> (what it sets, unit, allowed lo, allowed hi)
WORLD_KEYS = {
    "normal_damping": ("redirect", "1", 0.0, 1.0),
    "tangential_keep": ("redirect", "1", 0.0, 1.0),
    "acc_slide": ("ball", "m/s^2", 0.1, 50.0),
    "acc_roll": ("ball", "m/s^2", 0.01, 5.0),
    "k_switch": ("ball", "1", 0.3, 0.95),
    "early_drop_acc_slide": ("ball", "m/s^2", 0.1, 50.0),
    "vision_delay": ("vision", "s", 0.0, 1.0),
    "command_delay": ("vision", "s", 0.0, 1.0),
    "frame_drop": ("vision", "1", 0.0, 0.95),
}
PROBABILITY_KEYS = ("keep_spin", "early_drop")
#: per-robot quantities: key -> (unit, allowed lo, allowed hi)
ROBOT_KEYS = {
    "drive_time_constant": ("s", 0.0, 1.0),
    "drive_gain": ("1", 0.3, 2.0),
    "kick_gain": ("1", 0.3, 2.0),
}
PLANT_TAG = 0x706C616E74  #: spawn-key tag of plant seeds ("plant"), apart from the trials' keys
TEAM_INDEX = {"blue": 1, "yellow": 2}


@dataclass(frozen=True, slots=True)
class Spec:
    """One quantity of a profile: fixed (lo == hi) or uniform on [lo, hi]."""

    lo: float
    hi: float

    def draw(self, u: float) -> float:
        return self.lo if self.lo == self.hi else self.lo + (self.hi - self.lo) * u


@dataclass(frozen=True, slots=True)
class PlantProfile:
    """A named family of plants (``data/plants.toml``)."""

    name: str
    source: str
    world: dict  #: WORLD_KEYS key -> Spec (absent: nominal)
    chances: dict  #: PROBABILITY_KEYS key -> probability in [0, 1]
    robot: dict  #: ROBOT_KEYS key -> Spec (absent: nominal)

    @property
    def is_exact(self) -> bool:
        """True when every plant of this profile is the nominal one (nothing drawn)."""
        return not self.world and not self.robot and not any(self.chances.values())

    def ranges(self) -> dict:
        """Every quantity's stated range as {key: [lo, hi]} (probabilities as [p, p])."""
        out = {k: [s.lo, s.hi] for k, s in {**self.world, **self.robot}.items()}
        out.update({k: [p, p] for k, p in self.chances.items()})
        return out


def _spec(where: str, value, lo: float, hi: float) -> Spec:
    vals = value if isinstance(value, list) else [value, value]
    if len(vals) != 2 or not all(isinstance(v, (int, float)) and not isinstance(v, bool) for v in vals):
        raise ConfigError(f"{where} must be a number or [lo, hi], got {value!r}")
    a, b = float(vals[0]), float(vals[1])
    if not (math.isfinite(a) and math.isfinite(b) and lo <= a <= b <= hi):
        raise ConfigError(f"{where} must satisfy {lo} <= lo <= hi <= {hi}, got {value!r}")
    return Spec(a, b)


def parse_plant_profile(name: str, table: dict) -> PlantProfile:
    """Build a profile from its TOML table; unknown keys and out-of-range values raise ConfigError."""
    if not isinstance(table, dict):
        raise ConfigError(f"plant profile {name!r} must be a table, got {table!r}")
    known = {"source", *WORLD_KEYS, *PROBABILITY_KEYS, *ROBOT_KEYS}
    unknown = sorted(set(table) - known)
    if unknown:
        raise ConfigError(f"plant profile {name!r}: unknown keys {unknown}; expected some of {sorted(known)}")
    world = {k: _spec(f"plant profile {name!r}: {k}", table[k], lo, hi)
             for k, (_, _, lo, hi) in WORLD_KEYS.items() if k in table}
    robot = {k: _spec(f"plant profile {name!r}: {k}", table[k], lo, hi)
             for k, (_, lo, hi) in ROBOT_KEYS.items() if k in table}
    chances = {}
    for k in PROBABILITY_KEYS:
        v = table.get(k, 0.0)
        p = float(v) if isinstance(v, (bool, int, float)) else math.nan
        if not 0.0 <= p <= 1.0:
            raise ConfigError(f"plant profile {name!r}: {k} must be a probability in [0, 1] or a bool, got {v!r}")
        chances[k] = p
    if chances["early_drop"] > 0 and "early_drop_acc_slide" not in world:
        raise ConfigError(f"plant profile {name!r}: early_drop needs early_drop_acc_slide [m/s^2]")
    return PlantProfile(name, str(table.get("source", "")), world, chances, robot)


def load_plant_profile(name: str) -> PlantProfile:
    """A shipped plant profile ('exact', 'varied', 'grsim-like', 'rsim-like')."""
    tables = load_table("plants.toml")
    if name not in tables:
        raise ConfigError(f"unknown plant profile {name!r}; expected one of {sorted(tables)}")
    return parse_plant_profile(name, tables[name])


def plant_profile_names() -> list[str]:
    return sorted(load_table("plants.toml"))


def plant_seed(scenario_seed: int, plant_index: int) -> int:
    """The seed of plant ``plant_index`` of a scenario seeded ``scenario_seed`` (a 63-bit integer)."""
    for what, v in (("scenario seed", scenario_seed), ("plant index", plant_index)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ConfigError(f"{what} must be an integer >= 0, got {v!r}")
    state = np.random.SeedSequence(int(scenario_seed), spawn_key=(PLANT_TAG, int(plant_index))).generate_state(1, np.uint64)
    return int(state[0] >> np.uint64(1))


@dataclass(frozen=True, slots=True)
class Plant:
    """One concrete plant: the truths the simulator runs on."""

    profile: str
    seed: int | None  #: the plant seed it was drawn from (None: nominal, nothing drawn)
    ball: TwoPhaseBall  #: the ball the floor is calibrated to
    redirect: RedirectModel  #: the kick on a moving ball
    kick_keeps_spin: bool  #: a kick keeps the ball's spin (grSim/rSim) instead of zeroing it
    vision: VisionProfile  #: the camera and radio
    robots: tuple  #: ((team, id), RobotProfile) per robot, in the specs' order

    def specs(self) -> list[RobotSpec]:
        """The simulator's robots, each with its own drawn profile."""
        return [RobotSpec(team, rid, prof) for (team, rid), prof in self.robots]

    def to_dict(self) -> dict:
        """The drawn truths, JSON-able (for result files)."""
        robots = {f"{t}:{i}": {"drive_time_constant": p.drive_time_constant, "drive_gain": p.drive_gain,
                               "kick_gain": p.kick_gain} for (t, i), p in self.robots}
        b, r, v = self.ball, self.redirect, self.vision
        return {"profile": self.profile, "seed": self.seed,
                "ball": {"acc_slide": b.acc_slide, "acc_roll": b.acc_roll, "k_switch": b.k_switch},
                "redirect": {"normal_damping": r.normal_damping, "tangential_keep": r.tangential_keep,
                             "keep_spin": self.kick_keeps_spin},
                "vision": {"delay": v.delay, "command_delay": v.command_delay, "frame_drop": v.frame_drop},
                "robots": robots}


def nominal_plant(ball: TwoPhaseBall, vision: VisionProfile, robots: Sequence[RobotSpec],
                  redirect: RedirectModel | None = None) -> Plant:
    """The plant that equals the nominal models (the ``exact`` profile)."""
    return Plant("exact", None, ball, redirect or RedirectModel(), False, vision,
                 tuple((s.key, s.profile) for s in robots))


def draw_plant(profile: PlantProfile, seed: int | None, *, ball: TwoPhaseBall, vision: VisionProfile,
               robots: Sequence[RobotSpec]) -> Plant:
    """One plant of ``profile`` from ``seed`` around the nominal ``ball``, ``vision`` and robots.

    Every quantity gets one uniform draw in a fixed order, used or not, so that changing one
    range of a profile does not change the draws of the others.
    """
    if not isinstance(profile, PlantProfile):
        raise ConfigError(f"profile must be a PlantProfile, got {type(profile).__name__}")
    specs = list(robots)
    if profile.is_exact:
        return replace(nominal_plant(ball, vision, specs), profile=profile.name)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ConfigError(f"plant seed must be an integer >= 0, got {seed!r}")
    rng = np.random.default_rng(np.random.SeedSequence(int(seed)))
    u = dict(zip([*WORLD_KEYS, *PROBABILITY_KEYS], rng.random(len(WORLD_KEYS) + len(PROBABILITY_KEYS))))

    def world(key: str, nominal: float) -> float:
        s = profile.world.get(key)
        return nominal if s is None else s.draw(float(u[key]))

    def chance(key: str) -> bool:
        return bool(u[key] < profile.chances[key])

    nominal = RedirectModel()
    redirect = RedirectModel(world("normal_damping", nominal.normal_damping),
                             world("tangential_keep", nominal.tangential_keep))
    early = chance("early_drop")
    slide = world("early_drop_acc_slide", ball.acc_slide) if early else world("acc_slide", ball.acc_slide)
    drawn_ball = replace(ball, name=f"{profile.name}-{seed}", acc_slide=slide,
                         acc_roll=world("acc_roll", ball.acc_roll), k_switch=world("k_switch", ball.k_switch))
    drawn_vision = replace(vision, name=f"{vision.name}+{profile.name}-{seed}",
                           delay=world("vision_delay", vision.delay),
                           command_delay=world("command_delay", vision.command_delay),
                           frame_drop=world("frame_drop", vision.frame_drop))
    drawn = []
    for s in specs:
        r_rng = np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(TEAM_INDEX[s.team], s.robot_id)))
        ur = dict(zip(ROBOT_KEYS, r_rng.random(len(ROBOT_KEYS))))
        vals = {k: (getattr(s.profile, k) if k not in profile.robot else profile.robot[k].draw(float(ur[k])))
                for k in ROBOT_KEYS}
        drawn.append((s.key, replace(s.profile, **vals)))
    return Plant(profile.name, int(seed), drawn_ball, redirect, chance("keep_spin"), drawn_vision, tuple(drawn))
