"""The routine's test bed exposes only what a team sees: frames and feedback, never the engine's truth."""

import numpy as np
import pytest

from truth import TruthTouched, TruthlessEngine, engine_on

from sslcombo.calibration.bed import BedObservation, EngineBed, Feedback
from sslcombo.calibration.embedded import embedded_bed
from sslcombo.errors import ConfigError
from sslcombo.frames import KickMode, RobotCommand
from sslcombo.runner.episode import build
from sslcombo.scenario import load_scenario


def walk(root):
    """Every object reachable from ``root`` through attributes, slots and containers."""
    seen, out, stack = set(), [], [root]
    while stack:
        o = stack.pop()
        if id(o) in seen or o is None or isinstance(o, (str, bytes, bool, int, float, type)):
            continue
        seen.add(id(o))
        out.append(o)
        if isinstance(o, dict):
            stack.extend(o.keys())
            stack.extend(o.values())
        elif isinstance(o, (list, tuple, set, frozenset)):
            stack.extend(o)
        elif not isinstance(o, np.ndarray):
            stack.extend(getattr(o, "__dict__", {}).values())
            for cls in type(o).__mro__:
                for name in getattr(cls, "__slots__", ()):
                    if hasattr(o, name):
                        stack.append(getattr(o, name))
    return out


def test_the_adapter_and_its_observations_hold_nothing_of_the_engine():
    bed, plant = embedded_bed(plant="varied", plant_seed=2, rng=np.random.default_rng(0))
    seen = walk(bed)
    obs = [bed.step([RobotCommand("blue", 0, forward=0.3)]) for _ in range(30)]
    for o in obs:
        assert type(o) is BedObservation and all(type(f) is Feedback for f in o.feedback.values())
        seen += walk(o)
    leaked = sorted({type(o).__module__ + "." + type(o).__name__ for o in seen
                     if type(o).__module__.startswith(("sslcombo.sim", "mujoco"))})
    assert not leaked, f"the bed reaches {leaked}"
    assert not any(o is plant or o is plant.ball or o is plant.redirect for o in seen)
    assert not hasattr(bed, "engine") and not hasattr(bed, "config") and not hasattr(bed, "truth")
    assert sum(len(o.frames) for o in obs) > 0


def test_the_tripwire_catches_a_look_at_the_truth():
    bed, plant = embedded_bed(plant="varied", plant_seed=2, rng=np.random.default_rng(0))
    trip = TruthlessEngine(engine_on(plant, 0))
    with pytest.raises(TruthTouched, match="engine.config"):
        trip.config
    obs = trip.step()
    with pytest.raises(TruthTouched, match="observation.truth"):
        obs.truth
    with pytest.raises(TruthTouched, match="observation.events"):
        obs.events


def test_the_routine_never_touches_the_truth(plants):
    """Every calibration of these tests runs on a tripwire engine (truth.calibrated): it completes."""
    c = plants("varied", 0)
    assert c.cal.measured.complete and c.cal.redirect.redirects >= 8


def test_feedback_and_placement():
    bed, _ = embedded_bed(plant="exact", rng=np.random.default_rng(0))
    bed.place({("blue", 0): (0.0, 0.0, 0.0)}, ball=(0.08 + 0.0215 + 0.002, 0.0))
    kicked = []
    for _ in range(5):
        o = bed.step([RobotCommand("blue", 0, kick_speed=2.0, kick_mode=KickMode.IMMEDIATE)])
        kicked.append(o.feedback[("blue", 0)].kicked)
    assert any(kicked)
    bed.place({("blue", 0): (0.0, 0.0, 0.0)}, ball=(-1.0, 0.5), ball_velocity=(1.5, 0.0))  # a ball rolling in
    seen = [b.x for _ in range(30) for f in bed.step().frames for b in f.balls]
    assert seen and seen[-1] > -1.0 + 0.2
    with pytest.raises(ConfigError, match="a ball velocity needs a ball position"):
        bed.place({}, ball_velocity=(1.0, 0.0))
    with pytest.raises(ConfigError, match="not one of the bed's robots"):
        bed.place({("yellow", 0): (0.0, 0.0, 0.0)})
    with pytest.raises(ConfigError, match="callable arrange"):
        EngineBed(object(), name="x", field=bed.field, robots=bed.robots, control_dt=0.01)


def test_the_embedded_bed_runs_the_plant_of_the_episodes():
    """The same plant profile and seed give the same plant as an episode (robot ids 0..2 = A, B, C)."""
    s = load_scenario("experiment-3").with_(plant="varied")
    ep = build(s, 1, 17).plant
    _, mine = embedded_bed(plant="varied", plant_seed=17, rng=np.random.default_rng(0))
    assert mine.ball == ep.ball and mine.redirect == ep.redirect and mine.kick_keeps_spin == ep.kick_keeps_spin
    assert mine.vision == ep.vision
    ours = dict(mine.robots)
    for key, prof in ep.robots:
        if key[0] == "blue":
            for f in ("drive_time_constant", "drive_gain", "kick_gain"):
                assert getattr(ours[key], f) == getattr(prof, f), (key, f)
