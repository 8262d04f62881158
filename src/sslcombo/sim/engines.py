"""The physics engines an episode (or a calibration's test bed) can run on, by name.

``mujoco`` is our own simulator (``sim.Simulator``); ``rsim`` is rc-robosim behind the same
interface (``sim.rsim_backend.RsimEngine``, built by ``make rsim``). Both take a ``SimConfig``, the
robots and one random generator; the control period and physics step of an episode are here so
that every caller builds its engine the same way.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from .config import SimConfig
from .simulator import Simulator

ENGINES = ("mujoco", "rsim")  #: engine names
CONTROL_DT = 0.01  #: [s] control period of an episode (10 physics steps of 1 ms)
PHYSICS_DT = 0.001  #: [s]


def make_engine(name: str, cfg: SimConfig, specs, rng: np.random.Generator):
    """The physics engine ``name`` ("mujoco" or "rsim") on ``cfg`` and ``specs``."""
    if name == "mujoco":
        return Simulator(cfg, specs, rng)
    if name == "rsim":
        from .rsim_backend import RsimEngine  # needs rc-robosim (make rsim)

        return RsimEngine(cfg, specs, rng)
    raise ConfigError(f"unknown engine {name!r}; expected one of {list(ENGINES)}")
