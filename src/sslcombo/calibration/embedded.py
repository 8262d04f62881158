"""The embedded test bed: one of our in-process engines on a hidden plant, behind ``EngineBed``.

Built exactly as ``runner.episode.build`` builds an episode's engine (``sim.plant.draw_plant``
around the nominal ball, vision profile and robot profile, then ``SimConfig`` and the engine), so
the same plant profile and plant seed give the same plant, robot for robot (blue ids 0.. are the
roles A, B, C of the scenarios). Only the bed goes to the routine; the plant is returned for the
caller (tests compare the calibration with it; the CLI never prints it).
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..geometry.field import load_field
from ..profiles import load_robot_profile, load_vision_profile
from ..sim.engines import CONTROL_DT, PHYSICS_DT, make_engine
from ..sim.config import RobotSpec, SimConfig
from ..sim.plant import Plant, draw_plant, load_plant_profile
from ..world.ball_model import load_ball
from .bed import EngineBed


def embedded_bed(*, engine: str = "mujoco", plant: str = "exact", plant_seed: int | None = 0,
                 field: str = "f180-2006", profile: str = "cmrd2006", robots: int = 3, vision: str = "realistic",
                 rng: np.random.Generator) -> tuple[EngineBed, Plant]:
    """A test bed of ``robots`` blue robots of ``profile`` on ``field``, on plant ``plant_seed`` of ``plant``.

    ``rng`` drives the engine's own noise (kick errors, vision noise, lost packets).
    """
    sim, drawn = plant_engine(engine=engine, plant=plant, plant_seed=plant_seed, field=field, profile=profile,
                              robots=robots, vision=vision, rng=rng)
    bed = EngineBed(sim, name=engine, field=sim.field, robots=[s.key for s in sim.specs], control_dt=CONTROL_DT)
    return bed, drawn


def plant_engine(*, engine: str = "mujoco", plant: str = "exact", plant_seed: int | None = 0,
                 field: str = "f180-2006", profile: str = "cmrd2006", robots: int = 3, vision: str = "realistic",
                 rng: np.random.Generator):
    """(engine, plant): the engine of ``embedded_bed`` itself, e.g. to serve it on the network
    (``protocol.server.SimServer``) as a test bed for ``protocol.network_bed``."""
    if isinstance(robots, bool) or not isinstance(robots, int) or not 2 <= robots <= 8:
        raise ConfigError(f"robots must be an integer in 2..8 (a pass needs two), got {robots!r}")
    fld = load_field(field)
    nominal = [RobotSpec("blue", i, load_robot_profile(profile)) for i in range(robots)]
    drawn = draw_plant(load_plant_profile(plant), plant_seed, ball=load_ball(), vision=load_vision_profile(vision),
                       robots=nominal)
    cfg = SimConfig(field=fld, vision=drawn.vision, ball=drawn.ball, physics_dt=PHYSICS_DT, control_dt=CONTROL_DT,
                    redirect=drawn.redirect, kick_keeps_spin=drawn.kick_keeps_spin)
    try:
        sim = make_engine(engine, cfg, drawn.specs(), rng)
    except ImportError as exc:
        raise ConfigError(f"engine {engine!r} is not available in this build ({exc}); rSim needs `make rsim`") from exc
    return sim, drawn
