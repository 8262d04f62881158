"""Calibrations made on demand, as a team calibrates each field and set of robots before a match.

``calibration_for`` runs the routine on an embedded test bed (one of our engines on one hidden
plant: ``calibration.embedded``) and caches the result on disk, keyed by everything that makes
it: the engine, plant profile and plant seed, field, robot profile and count, the routine's
seed, the sslcombo version and a hash of the code of the routine and the simulator. Only the
bed's simulated time is capped (no wall budget), so the same key always gives the same file,
whatever the machine's load. The cache lives in ``$SSLCOMBO_CACHE/calibrations`` (default
``$XDG_CACHE_HOME/sslcombo`` or ``~/.cache/sslcombo``); a broken cached file is made again.
"""

from __future__ import annotations

import functools
import hashlib
import json
import os
from pathlib import Path

import numpy as np

from .. import __version__
from ..errors import ConfigError
from .model import Calibration

SIM_TIME_CAP = 1800.0  #: [s] the routine's cap on the bed's clock (its default plan uses ~170 s)
NO_WALL_BUDGET = 1e9  #: [s] results must not depend on the machine's speed
#: modules outside calibration/ and sim/ whose code decides a calibration's numbers (the ball and
#: redirect models the fits are made of, the spun path the redirect fit draws)
FITTED_WITH = ("kick_model.py", "world/ball_model.py", "stp/skills/spin_aim.py")


def cache_dir() -> Path:
    """Where made calibrations are kept."""
    root = os.environ.get("SSLCOMBO_CACHE") or os.path.join(
        os.environ.get("XDG_CACHE_HOME") or os.path.join(os.path.expanduser("~"), ".cache"), "sslcombo")
    return Path(root) / "calibrations"


@functools.lru_cache(maxsize=1)
def _code_hash() -> str:
    """A hash of the sources that decide a calibration (the routine, the simulator, the plant data,
    the models it fits: ``FITTED_WITH``)."""
    pkg = Path(__file__).resolve().parent.parent
    h = hashlib.sha256()
    for sub in ("calibration", "sim"):
        for f in sorted((pkg / sub).rglob("*.py")):
            h.update(f.relative_to(pkg).as_posix().encode())
            h.update(f.read_bytes())
    for f in sorted((pkg / "data").glob("*.toml")):
        h.update(f.read_bytes())
    for rel in FITTED_WITH:  # the models the fits are made of, outside the two packages
        h.update(rel.encode())
        h.update((pkg / rel).read_bytes())
    return h.hexdigest()[:16]


@functools.lru_cache(maxsize=64)
def calibration_for(*, engine: str, plant: str, plant_seed: int | None, field: str, profile: str,
                    robots: int = 3, seed: int = 0) -> Calibration:
    """The calibration of plant ``plant_seed`` of ``plant`` on ``engine`` (made once, then cached)."""
    from .file import load_calibration, save_calibration

    key = {"engine": engine, "plant": plant, "plant_seed": plant_seed, "field": field, "profile": profile,
           "robots": robots, "seed": seed, "version": __version__, "code": _code_hash()}
    digest = hashlib.sha256(json.dumps(key, sort_keys=True).encode()).hexdigest()[:20]
    path = cache_dir() / f"{engine}-{plant}-{digest}.toml"
    if path.exists():
        try:
            return load_calibration(path)
        except ConfigError:
            path.unlink(missing_ok=True)  # a broken or stale file: make it again
    from ..profiles import load_robot_profile
    from .embedded import embedded_bed
    from .routine import calibrate

    engine_rng, routine_rng = np.random.default_rng(seed).spawn(2)
    bed, _ = embedded_bed(engine=engine, plant=plant, plant_seed=plant_seed, field=field, profile=profile,
                          robots=robots, rng=engine_rng)
    info = {"plant": plant, "plant_seed": plant_seed, "field": field, "robot_profile": profile, "seed": seed}
    cal = calibrate(bed, load_robot_profile(profile), routine_rng, budget_s=NO_WALL_BUDGET,
                    sim_time_cap=SIM_TIME_CAP, info=info)
    save_calibration(cal, path)
    return cal
