"""The routine is deterministic for a seed, and its plan and budget are checked."""

import numpy as np
import pytest

from sslcombo.calibration.embedded import embedded_bed
from sslcombo.calibration.file import to_dict
from sslcombo.calibration.routine import Plan, calibrate
from sslcombo.errors import ConfigError
from sslcombo.profiles import load_robot_profile

TINY = Plan(step_speeds=(0.5,), kick_speeds=(2.0, 3.5), redirect_angles=(30.0, 60.0, 85.0), redirect_in_speeds=(1.5,),
            redirect_kicks=(2.0, 3.0), redirect_repeats=2, folds=3)


def run(seed):
    bed, _ = embedded_bed(plant="varied", plant_seed=8, robots=2, rng=np.random.default_rng(seed))
    seen = []
    cal = calibrate(bed, load_robot_profile("cmrd2006"), np.random.default_rng(seed), plan=TINY,
                    progress=lambda stage, done, total: seen.append(stage))
    d = to_dict(cal)
    for k in ("date", "wall_time_s"):
        d["measured"].pop(k)
    return d, seen


def test_same_seed_same_calibration():
    a, stages = run(4)
    b, _ = run(4)
    assert a == b
    assert {"response", "kicks", "redirects", "fit ball", "fit redirects"} <= set(stages)


def test_bad_plans_and_budgets():
    with pytest.raises(ConfigError, match="kick_repeats must be an integer >= 1"):
        Plan(kick_repeats=0)
    with pytest.raises(ConfigError, match=r"redirect_angles must be in \[5, 150\] deg"):
        Plan(redirect_angles=(170.0,))
    bed, _ = embedded_bed(plant="exact", robots=2, rng=np.random.default_rng(0))
    with pytest.raises(ConfigError, match="budget_s must be a finite number > 0 s"):
        calibrate(bed, load_robot_profile("cmrd2006"), np.random.default_rng(0), budget_s=float("nan"))
    with pytest.raises(ConfigError, match="rng must be a numpy.random.Generator"):
        calibrate(bed, load_robot_profile("cmrd2006"), 3)
