"""Plant profiles: the drawn truths cover the stated ranges, are reproducible from the plant seed,
and the simulator really runs on them (spin kept through a kick, drive and kick gains)."""

import dataclasses
import math

import numpy as np
import pytest

from simkit import exact_profile, make_sim
from sslcombo.errors import ConfigError
from sslcombo.frames import KickMode, RobotCommand
from sslcombo.profiles import load_robot_profile, load_vision_profile
from sslcombo.sim import RobotSpec
from sslcombo.sim.plant import (ROBOT_KEYS, draw_plant, load_plant_profile,
                                parse_plant_profile, plant_profile_names, plant_seed)
from sslcombo.world.ball_model import load_ball

N_PLANTS = 400


def nominal_specs():
    prof = load_robot_profile("cmrd2006")
    return [RobotSpec("blue", i, prof) for i in range(3)] + [RobotSpec("yellow", 0, prof)]


def draw(profile, seed):
    return draw_plant(profile, seed, ball=load_ball(), vision=load_vision_profile("realistic"), robots=nominal_specs())


def drawn_values(p) -> dict:
    """Every quantity of a plant by its profile key (robots: one value per robot)."""
    d = p.to_dict()
    world = {"normal_damping": d["redirect"]["normal_damping"], "tangential_keep": d["redirect"]["tangential_keep"],
             "acc_roll": d["ball"]["acc_roll"], "k_switch": d["ball"]["k_switch"],
             "vision_delay": d["vision"]["delay"], "command_delay": d["vision"]["command_delay"],
             "frame_drop": d["vision"]["frame_drop"], "keep_spin": float(d["redirect"]["keep_spin"])}
    robots = {k: [r[k] for r in d["robots"].values()] for k in ROBOT_KEYS}
    return {**world, **robots, "acc_slide_any": d["ball"]["acc_slide"]}


def test_shipped_profiles():
    assert plant_profile_names() == ["exact", "grsim-like", "latency", "rsim-like", "varied"]
    assert load_plant_profile("exact").is_exact


@pytest.mark.parametrize("name", ["varied", "grsim-like", "rsim-like", "latency"])
def test_drawn_truths_cover_the_stated_ranges(name):
    """Over many plant seeds each ranged quantity stays inside its range and reaches both ends
    (within 5 % of its span); fixed ones are exact; probabilities are met within 4 sigma."""
    prof = load_plant_profile(name)
    plants = [draw(prof, plant_seed(7, k)) for k in range(N_PLANTS)]
    values = [drawn_values(p) for p in plants]
    for key, spec in {**prof.world, **prof.robot}.items():
        if key in ("acc_slide", "early_drop_acc_slide"):
            continue  # checked below, split by the early drop
        got = np.ravel([v[key] for v in values])
        span = spec.hi - spec.lo
        assert got.min() >= spec.lo and got.max() <= spec.hi, key
        if span == 0:
            assert np.all(got == spec.lo), key
        else:
            assert got.min() < spec.lo + 0.05 * span and got.max() > spec.hi - 0.05 * span, (key, got.min(), got.max())
    p_spin = prof.chances["keep_spin"]
    share = np.mean([v["keep_spin"] for v in values])
    assert abs(share - p_spin) <= 4 * math.sqrt(max(p_spin * (1 - p_spin), 1e-12) / N_PLANTS) + 1e-12
    slide = np.array([v["acc_slide_any"] for v in values])
    early = prof.chances["early_drop"]
    ranges = [s for k, s in prof.world.items() if k in ("acc_slide", "early_drop_acc_slide")]
    if early in (0.0, 1.0):
        spec = prof.world.get("early_drop_acc_slide" if early == 1.0 else "acc_slide")
        if spec is not None:
            assert slide.min() >= spec.lo and slide.max() <= spec.hi
    assert ranges or np.all(slide == load_ball().acc_slide)


def test_varied_draws_per_robot_and_stays_fixed_for_a_seed():
    prof = load_plant_profile("varied")
    a, b = draw(prof, 12345), draw(prof, 12345)
    assert a == b and a.to_dict() == b.to_dict()
    assert draw(prof, 12346).to_dict() != a.to_dict()
    gains = [p.drive_gain for _, p in a.robots]
    assert len(set(gains)) == len(gains), "each robot draws its own drive"
    # a robot's draw depends on its own key, not on which other robots there are
    fewer = draw_plant(prof, 12345, ball=load_ball(), vision=load_vision_profile("realistic"),
                       robots=nominal_specs()[1:])
    assert dict(fewer.robots)[("blue", 1)] == dict(a.robots)[("blue", 1)]


def test_exact_is_the_nominal_plant():
    p = draw(load_plant_profile("exact"), None)
    assert p.ball == load_ball() and p.vision == load_vision_profile("realistic") and not p.kick_keeps_spin
    assert all(prof == load_robot_profile("cmrd2006") for _, prof in p.robots)
    assert p.redirect.normal_damping == 0.2 and p.redirect.tangential_keep == 0.9


def test_plant_seeds_are_reproducible_and_apart_from_trial_seeds():
    from sslcombo.experiments.trials import trial_seed

    assert plant_seed(3, 4) == plant_seed(3, 4)
    seeds = {plant_seed(3, k) for k in range(50)}
    assert len(seeds) == 50 and not seeds & {trial_seed(3, i) for i in range(50)}
    with pytest.raises(ConfigError, match="plant index"):
        plant_seed(3, -1)


@pytest.mark.parametrize("table,match", [
    ({"normal_damping": [0.5, 0.2]}, "normal_damping"),
    ({"tangential_keep": 1.5}, "tangential_keep"),
    ({"keep_spin": 2}, "keep_spin"),
    ({"keep_spin": "yes"}, "keep_spin"),
    ({"wheel_slip": 0.1}, "unknown keys"),
    ({"early_drop": 0.5}, "early_drop_acc_slide"),
    ({"drive_gain": [0.9, float("nan")]}, "drive_gain"),
])
def test_bad_profiles_are_refused_by_name(table, match):
    with pytest.raises(ConfigError, match=match):
        parse_plant_profile("mine", table)


def test_a_plant_seed_is_required_to_draw():
    with pytest.raises(ConfigError, match="plant seed"):
        draw(load_plant_profile("varied"), None)


def _redirect_bend(keep_spin: bool) -> tuple[float, float]:
    """(bend [deg] of the ball's direction from 0.02 s to 0.3 s after a 90 deg redirect of a
    rolling ball, speed at 0.3 s / speed at 0.02 s)."""
    sim = make_sim(exact=True, kick_keeps_spin=keep_spin)
    sim.place_robot("blue", 0, 0.0, 0.0, math.pi / 2)  # kicks towards +y
    face = np.array([0.0, 0.08 + 0.0215])
    sim.place_ball(face[0] - 1.2, face[1], 2.5, 0.0)  # comes from -x, rolls by the time it arrives
    armed = RobotCommand("blue", 0, kick_speed=3.0, kick_mode=KickMode.ON_CONTACT)
    for _ in range(200):
        if any(e.kind == "kick" for e in sim.step([armed]).events):
            break
    else:
        pytest.fail("the kicker did not fire")
    v0 = sim.step([RobotCommand("blue", 0)]).truth.ball_vel.copy()
    for _ in range(28):
        obs = sim.step([RobotCommand("blue", 0)])
    v1 = obs.truth.ball_vel
    bend = math.degrees(math.atan2(v1[0], v1[1]) - math.atan2(v0[0], v0[1]))
    return bend, float(np.linalg.norm(v1) / np.linalg.norm(v0))


def test_a_kick_that_keeps_the_spin_bends_the_ball_towards_its_old_direction():
    """grSim and rSim keep the rolling spin through a kick: the redirected ball bends a further few
    degrees towards where it came from (+x here); without the spin it goes straight. Both slide
    after the kick, so both lose speed quickly (the kept spin turns part of the friction sideways)."""
    bend_spin, ratio_spin = _redirect_bend(True)
    bend_plain, ratio_plain = _redirect_bend(False)
    assert abs(bend_plain) < 0.5
    assert 4.0 < bend_spin < 25.0, bend_spin
    assert ratio_spin < 0.85 and ratio_plain < 0.85


def test_drive_gain_scales_the_achieved_speed():
    fast = make_sim(exact=True, profile="cmrd2006")
    slow_prof = dataclasses.replace(exact_profile(load_robot_profile("cmrd2006")), drive_gain=0.9)
    from sslcombo.sim import SimConfig, Simulator

    slow = Simulator(SimConfig.from_names("div-b", "ideal"), [RobotSpec("blue", 0, slow_prof)], np.random.default_rng(0))
    speeds = []
    for sim in (fast, slow):
        sim.place_ball(2.0, 2.0)
        sim.place_robot("blue", 0, -1.0, 0.0, 0.0)
        for _ in range(100):
            obs = sim.step([RobotCommand("blue", 0, forward=1.0)])
        speeds.append(float(np.linalg.norm(obs.truth.robots[("blue", 0)].vel)))
    assert speeds[0] == pytest.approx(1.0, abs=0.01)
    assert speeds[1] == pytest.approx(0.9, abs=0.01)


def test_kick_gain_scales_the_kick_speed():
    from sslcombo.sim import SimConfig, Simulator

    prof = dataclasses.replace(exact_profile(load_robot_profile("cmrd2006")), kick_gain=0.8)
    sim = Simulator(SimConfig.from_names("div-b", "ideal"), [RobotSpec("blue", 0, prof)], np.random.default_rng(0))
    sim.arrange({("blue", 0): (0.0, 0.0, 0.0)}, ball=(0.08 + 0.0215 + 0.001, 0.0))
    obs = sim.step([RobotCommand("blue", 0, kick_speed=3.0, kick_mode=KickMode.IMMEDIATE)])
    for _ in range(3):
        if any(e.kind == "kick" for e in obs.events):
            break
        obs = sim.step([RobotCommand("blue", 0)])
    kick = next(e for e in obs.events if e.kind == "kick")
    assert kick.detail["speed"] == pytest.approx(2.4, abs=1e-9)
    assert kick.detail["commanded_speed"] == pytest.approx(3.0)


@pytest.mark.parametrize("key", ["drive_gain", "kick_gain"])
def test_bad_gains_are_refused(key):
    with pytest.raises(ConfigError, match=key):
        dataclasses.replace(load_robot_profile("cmrd2006"), **{key: 0.0})

