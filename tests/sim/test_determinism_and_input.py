"""Same seed -> bit-identical runs; bad input gets clear errors; nothing goes silently NaN."""

import dataclasses
import math

import numpy as np
import pytest

from simkit import make_sim
from sslcombo.errors import ConfigError, InputError
from sslcombo.frames import KickMode, RobotCommand
from sslcombo.profiles import load_robot_profile, load_vision_profile
from sslcombo.geometry.field import load_field
from sslcombo.sim import CommandArrays, RobotSpec, SimConfig, SimulationError, Simulator, robot_specs


def scripted_run(seed, steps=200, arrays=False):
    """A busy little scene: robots driving, a pass, kicks with errors, noisy vision (``arrays``: the
    commands sent as ``CommandArrays``)."""
    sim = make_sim(blue=2, yellow=1, vision="realistic", seed=seed, field="f180-2006")
    sim.arrange({("blue", 0): (-1.0, 0.0, 0.0), ("blue", 1): (1.0, 0.1, math.pi), ("yellow", 0): (0.0, 0.8, -1.0)},
                ball=(-1.0 + 0.08 + 0.0215 + 0.002, 0.0))
    rows, frames = [], []
    for k in range(steps):
        cmds = [RobotCommand("blue", 0, forward=0.3 * math.sin(k / 20), kick_speed=3.0,
                             kick_mode=KickMode.IMMEDIATE if k == 0 else KickMode.NONE),
                RobotCommand("blue", 1, left=0.2, angular=0.5, kick_speed=2.0, kick_mode=KickMode.ON_CONTACT),
                RobotCommand("yellow", 0, forward=0.5, angular=-0.3)]
        obs = sim.step(CommandArrays.of(cmds, sim.index) if arrays else cmds)
        t = obs.truth
        rows.append(np.concatenate([t.ball_pos, t.ball_vel, t.ball_spin,
                                    *[np.r_[r.pos, r.theta, r.vel, r.omega] for r in t.robots.values()]]))
        for f in obs.frames:
            frames.append([f.t_capture] + [c for b in f.balls for c in (b.x, b.y)] +
                          [c for r in f.robots_blue + f.robots_yellow for c in (r.x, r.y, r.orientation)])
    return np.array(rows), frames, [(e.t, e.kind, e.robot_id) for e in obs.events]


def test_same_seed_gives_bit_identical_trajectories_and_frames():
    a, fa, _ = scripted_run(7)
    b, fb, _ = scripted_run(7)
    assert np.array_equal(a, b)
    assert fa == fb
    c, fc, _ = scripted_run(8)
    assert not np.array_equal(a, c) or fa != fc  # the seed matters (kick errors, vision noise)


def test_command_arrays_give_the_same_run_as_robot_commands():
    a, fa, ea = scripted_run(7)
    b, fb, eb = scripted_run(7, arrays=True)
    assert np.array_equal(a, b) and fa == fb and ea == eb


def test_bad_command_arrays_are_refused_by_name():
    sim = make_sim(blue=2)
    ok = CommandArrays(np.zeros((2, 3)), np.zeros(2), np.zeros(2, dtype=np.int8))
    sim.step(ok)
    bad = [(ok._replace(motion=np.zeros((3, 3))), "motion"), (ok._replace(kick_mode=np.zeros(2)), "dtype"),
           (ok._replace(kick_mode=np.array([0, 3])), "kick_mode"),
           (ok._replace(motion=np.array([[0.0, math.nan, 0.0], [0.0, 0.0, 0.0]])), "finite"),
           (ok._replace(kick_speed=np.array([math.inf, 0.0])), "finite"),
           (ok._replace(kick_speed=np.array([-1.0, 0.0])), ">= 0")]
    for cmd, what in bad:
        with pytest.raises(InputError, match=what):
            sim.step(cmd)
    fast = ok._replace(kick_speed=np.array([9.0, 9.0]), kick_mode=np.array([2, 0]))
    with pytest.warns(UserWarning, match="blue 0 exceeds"):
        sim.step(fast)
    assert sim.commands_in_force.kick_speed.tolist() == [4.0, 0.0]  # clamped; no kick: 0, as RobotCommand


def test_control_dt_must_be_a_multiple_of_physics_dt():
    with pytest.raises(ConfigError, match="integer multiple"):
        SimConfig.from_names(control_dt=0.0105)
    with pytest.raises(ConfigError, match="physics_dt"):
        SimConfig.from_names(physics_dt=0.005, control_dt=0.01)
    assert SimConfig.from_names(physics_dt=0.001, control_dt=0.017).substeps == 17
    fast = dataclasses.replace(load_vision_profile("ideal"), rate=2000.0)
    with pytest.raises(ConfigError, match="2000"):
        SimConfig(field=load_field("div-b"), vision=fast)


@pytest.mark.parametrize("kind,name", [("field", "div-z"), ("vision", "blurry"), ("ball", "square")])
def test_unknown_preset_names_are_named(kind, name):
    with pytest.raises(ConfigError, match=name):
        SimConfig.from_names(**{kind: name})


def test_unknown_profile_is_named():
    with pytest.raises(ConfigError, match="cmrd2099"):
        robot_specs("cmrd2099", 1)


def test_duplicate_robots_and_bad_specs():
    prof = load_robot_profile("cmrd2006")
    cfg = SimConfig.from_names()
    with pytest.raises(ConfigError, match="duplicate"):
        Simulator(cfg, [RobotSpec("blue", 1, prof), RobotSpec("blue", 1, prof)], np.random.default_rng(0))
    with pytest.raises(ConfigError, match="team"):
        RobotSpec("red", 0, prof)
    with pytest.raises(ConfigError, match="robot_id"):
        RobotSpec("blue", 16, prof)
    with pytest.raises(ConfigError, match="Generator"):
        Simulator(cfg, [], 42)


def test_robots_outside_the_field_or_overlapping_are_refused():
    sim = make_sim(blue=2, field="f180-2006")
    with pytest.raises(InputError, match=r"\(3\.000, 0\.000\) m is outside the field"):
        sim.place_robot("blue", 0, 3.0, 0.0, 0.0)
    sim.place_robot("blue", 0, 0.0, 0.0, 0.0)
    with pytest.raises(InputError, match="overlaps blue 0"):
        sim.place_robot("blue", 1, 0.1, 0.0, 0.0)
    with pytest.raises(InputError, match="overlaps blue 0"):
        sim.place_ball(0.05, 0.0)
    with pytest.raises(InputError, match="outside the walls"):
        sim.place_ball(0.0, 5.0)
    # arrange checks the new poses against each other, so robots can swap places
    sim.place_robot("blue", 1, 0.5, 0.0, 0.0)
    sim.arrange({("blue", 0): (0.5, 0.0, 0.0), ("blue", 1): (0.0, 0.0, 0.0)})
    assert sim.truth().robots[("blue", 1)].pos == pytest.approx([0.0, 0.0])


@pytest.mark.parametrize("bad", [math.nan, math.inf, -math.inf])
def test_nan_and_inf_placements_are_refused(bad):
    sim = make_sim()
    with pytest.raises(InputError, match="x"):
        sim.place_robot("blue", 0, bad, 0.0, 0.0)
    with pytest.raises(InputError, match="theta"):
        sim.place_robot("blue", 0, 0.0, 0.0, bad)
    with pytest.raises(InputError, match="ball vy"):
        sim.place_ball(0.0, 0.0, 0.0, bad)
    with pytest.raises(InputError, match="finite"):
        RobotCommand("blue", 0, forward=bad)
    assert np.isfinite(sim.data.qpos).all()


def test_unknown_robot_ids_are_named():
    sim = make_sim(blue=1)
    with pytest.raises(InputError, match="'yellow' 3"):
        sim.step([RobotCommand("yellow", 3, forward=1.0)])
    with pytest.raises(InputError, match="unknown robot 'blue' 5"):
        sim.place_robot("blue", 5, 0.0, 0.0, 0.0)
    with pytest.raises(InputError, match="two commands"):
        sim.step([RobotCommand("blue", 0), RobotCommand("blue", 0)])
    with pytest.raises(InputError, match="RobotCommand"):
        sim.step([("blue", 0, 1.0)])


def test_too_fast_placements_are_refused():
    sim = make_sim()
    with pytest.raises(InputError, match="max_speed"):
        sim.place_robot("blue", 0, 0.0, 0.0, 0.0, vx=5.0)
    with pytest.raises(InputError, match="plausible"):
        sim.place_ball(0.0, 0.5, 50.0, 0.0)


def test_unstable_physics_raises_instead_of_going_nan():
    sim = make_sim()
    sim.place_ball(0.0, 0.5)
    sim.data.qvel[2] = 1e12  # what a broken contact would do
    with pytest.raises(SimulationError):
        for _ in range(10):
            sim.step()


def test_violent_pile_up_stays_finite():
    """Six robots drive into the ball from all sides at full speed for 2 s."""
    sim = make_sim(blue=3, yellow=3, profile="modern", field="div-b")
    poses = {}
    for k, s in enumerate(sim.specs):
        a = 2 * math.pi * k / 6
        poses[s.key] = (0.6 * math.cos(a), 0.6 * math.sin(a), a + math.pi)
    sim.arrange(poses, ball=(0.0, 0.0))
    for _ in range(200):
        obs = sim.step([RobotCommand(s.team, s.robot_id, forward=3.0, kick_speed=6.5, kick_mode=KickMode.ON_CONTACT)
                        for s in sim.specs])
    t = obs.truth
    assert np.isfinite(t.ball_pos).all() and np.isfinite(t.ball_vel).all()
    assert all(np.isfinite(r.pos).all() for r in t.robots.values())
    assert sim.field.in_walls(t.ball_pos)
