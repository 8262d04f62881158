"""The realism of the robots: lost and delayed commands, drive lag and drive error, the kicker's delay."""

import dataclasses
import math

import numpy as np
import pytest

from simkit import exact_profile
from sslcombo.errors import ConfigError
from sslcombo.frames import KickMode, RobotCommand
from sslcombo.geometry.field import load_field
from sslcombo.profiles import load_robot_profile, load_vision_profile
from sslcombo.sim import RobotSpec, SimConfig, Simulator

R_BALL = 0.0215
FACE = 0.08


def sim_with(profile, *, vision="ideal", blue=1, seed=0, field="div-b", **vis):
    """A simulator with ``blue`` robots of ``profile`` (a RobotProfile) and ``vision`` changed by ``vis``."""
    v = dataclasses.replace(load_vision_profile(vision), **vis)
    cfg = SimConfig(field=load_field(field), vision=v)
    sim = Simulator(cfg, [RobotSpec("blue", i, profile) for i in range(blue)], np.random.default_rng(seed))
    sim.place_ball(sim.field.half_length - 0.3, sim.field.half_width - 0.3)
    return sim


def exact(name="cmrd2006", **kw):
    return dataclasses.replace(exact_profile(load_robot_profile(name)), **kw)


def vel(sim, i=0):
    return sim.truth().robots[("blue", i)].vel


# -- the figures themselves ------------------------------------------------------------------
def test_profiles_carry_the_documented_figures():
    real, ideal = load_vision_profile("realistic"), load_vision_profile("ideal")
    assert (real.command_loss, real.command_delay) == (0.03, 0.010)
    assert (ideal.command_loss, ideal.command_delay) == (0.0, 0.0)
    old, new = load_robot_profile("cmrd2006"), load_robot_profile("modern")
    assert old.kick_delay > new.kick_delay > 0
    assert old.drive_time_constant > new.drive_time_constant > 0
    assert old.drive_noise > new.drive_noise > 0


@pytest.mark.parametrize("field,value", [("command_loss", 1.0), ("command_loss", -0.1), ("command_delay", -0.01),
                                         ("command_delay", math.nan)])
def test_bad_radio_figures_are_refused(field, value):
    with pytest.raises(ConfigError, match=field):
        dataclasses.replace(load_vision_profile("realistic"), **{field: value})


@pytest.mark.parametrize("field", ["kick_delay", "drive_time_constant", "drive_noise"])
def test_bad_robot_figures_are_refused(field):
    with pytest.raises(ConfigError, match=field):
        dataclasses.replace(load_robot_profile("cmrd2006"), **{field: -0.01})
    with pytest.raises(ConfigError, match="drive_noise_interval"):
        SimConfig.from_names(drive_noise_interval=0.0)


# -- the radio -----------------------------------------------------------------------------
def test_lost_commands_happen_at_the_configured_rate_and_the_robot_keeps_the_last_one():
    sim = sim_with(exact(), command_loss=0.2, blue=2)
    sim.arrange({("blue", 0): (0.0, 0.0, 0.0, 0.5, 0.0), ("blue", 1): (0.0, 1.0, 0.0, 0.5, 0.0)})
    held = changed = 0
    for k in range(800):
        want = 0.5 if k % 2 == 0 else 0.51  # alternate within the acceleration limit (0.02 m/s per step)
        before = vel(sim)[0]
        sim.step([RobotCommand("blue", 0, forward=want), RobotCommand("blue", 1, forward=want)])
        after = vel(sim)[0]
        if after == pytest.approx(want, abs=1e-9):
            changed += 1
        else:
            assert after == pytest.approx(before, abs=1e-9)  # lost: still executing the previous command
            held += 1
    assert sim.commands_sent == 1600
    assert sim.commands_lost / sim.commands_sent == pytest.approx(0.2, abs=0.03)  # 3 sigma = 0.03
    assert held / 800 == pytest.approx(0.2, abs=0.045)
    assert held + changed == 800


def test_realistic_profile_loses_three_percent():
    sim = sim_with(exact(), vision="realistic", blue=4)
    for _ in range(1500):
        sim.step()
    assert sim.commands_lost / sim.commands_sent == pytest.approx(0.03, abs=0.0125)  # 3 sigma over 6000


def test_a_lost_command_keeps_the_kicker_armed_as_it_was():
    sim = sim_with(exact(), command_loss=0.5, seed=4)
    for _ in range(200):
        sim.step([RobotCommand("blue", 0, kick_speed=2.0, kick_mode=KickMode.ON_CONTACT)])
        assert sim.commands_in_force.armed[0]  # once received, only a received command disarms it
    for _ in range(40):
        sim.step([RobotCommand("blue", 0)])
    assert not sim.commands_in_force.armed[0]


@pytest.mark.parametrize("delay", [0.02, 0.005])
def test_commands_take_effect_after_the_delay(delay):
    sim = sim_with(exact(), command_delay=delay)
    sim.place_robot("blue", 0, 0.0, 0.0, 0.0)
    xs, vs = [], []
    for _ in range(5):
        obs = sim.step([RobotCommand("blue", 0, forward=0.02)])  # one acceleration step's worth
        r = obs.truth.robots[("blue", 0)]
        xs.append(r.pos[0])
        vs.append(r.vel[0])
    T = sim.config.control_dt
    arrival = round(delay / sim.config.physics_dt) * sim.config.physics_dt
    for k, (x, v) in enumerate(zip(xs, vs)):
        t_end = (k + 1) * T
        moving = max(0.0, t_end - arrival)
        assert x == pytest.approx(0.02 * moving, abs=1e-9), (k, x)
        assert v == pytest.approx(0.02 if t_end > arrival else 0.0, abs=1e-12)


# -- the drive -----------------------------------------------------------------------------
def test_a_step_command_follows_the_time_constant():
    tau = 0.05
    sim = sim_with(exact(drive_time_constant=tau))
    sim.place_robot("blue", 0, 0.0, 0.0, 0.0)
    T = sim.config.control_dt
    got = []
    for _ in range(20):
        sim.step([RobotCommand("blue", 0, forward=0.1)])  # small: the acceleration cap never binds
        got.append(vel(sim)[0])
    expect = 0.1 * (1.0 - np.exp(-T * np.arange(1, 21) / tau))
    assert np.allclose(got, expect, atol=1e-12)
    assert got[4] / 0.1 == pytest.approx(1 - math.exp(-1), abs=1e-9)  # 63 % after one time constant


def test_a_large_step_is_acceleration_limited_then_lags():
    p = exact(drive_time_constant=0.05)
    sim = sim_with(p, field="div-a")
    sim.place_robot("blue", 0, -5.0, 0.0, 0.0)
    v = [0.0]
    for _ in range(150):
        sim.step([RobotCommand("blue", 0, forward=1.0)])
        v.append(vel(sim)[0])
    dv = np.diff(v)
    T = sim.config.control_dt
    assert dv.max() <= p.acceleration * T + 1e-12
    assert dv[:20] == pytest.approx(p.acceleration * T)  # far from the target: the cap binds
    tail = 1.0 - np.array(v[-40:])  # near it: the error decays by exp(-T / tau) per step
    assert np.allclose(tail[1:] / tail[:-1], math.exp(-T / 0.05), rtol=1e-6)


def test_drive_error_has_the_profile_size_and_holds_for_the_interval():
    sigma = 0.05
    sim = sim_with(exact(drive_noise=sigma), field="div-a", seed=3)
    sim.place_robot("blue", 0, -5.5, 0.0, 0.0, vx=0.4)
    per_step = []
    for _ in range(2000):  # 20 s at 0.4 m/s (the wall is 11 m away)
        sim.step([RobotCommand("blue", 0, forward=0.4, angular=1.0)])
        r = sim.truth().robots[("blue", 0)]
        c, s = math.cos(r.theta), math.sin(r.theta)
        per_step.append((c * r.vel[0] + s * r.vel[1], -s * r.vel[0] + c * r.vel[1], r.omega))
    a = np.array(per_step)
    n_int = int(round(sim.config.drive_noise_interval / sim.config.control_dt))
    settled = a[n_int - 1::n_int]  # the last step of each interval: the drive has caught up
    speed_err = settled[:, 0] / 0.4 - 1.0
    side_err = settled[:, 1] / 0.4
    spin_err = settled[:, 2] / 1.0 - 1.0
    for e in (speed_err, side_err, spin_err):
        assert np.std(e) == pytest.approx(sigma, rel=0.25)  # 200 draws: 1-sigma of the estimate 5 %
        assert abs(np.mean(e)) < 3 * sigma / math.sqrt(len(e))
    # within an interval (once caught up) the error holds; across intervals it changes
    assert np.allclose(a[n_int - 3:n_int, 0], a[n_int - 1, 0], atol=1e-3)
    assert not np.allclose(settled[1:, 0], settled[:-1, 0], atol=1e-3)


@pytest.mark.parametrize("profile", ["cmrd2006", "modern"])
def test_limits_hold_with_the_realistic_drive(profile):
    p = load_robot_profile(profile)
    sim = sim_with(p, vision="realistic", field="div-a", seed=2)
    sim.place_robot("blue", 0, -5.5, 0.0, 0.0)
    v = [np.zeros(2)]
    for k in range(250):
        sim.step([RobotCommand("blue", 0, forward=10.0 if k < 150 else 0.0, left=3.0 if k < 150 else 0.0)])
        v.append(vel(sim).copy())
    v = np.array(v)
    T = sim.config.control_dt
    change = np.hypot(*np.diff(v, axis=0).T)
    assert np.hypot(*v.T).max() <= p.max_speed + 1e-9
    assert change.max() <= max(p.acceleration, p.braking) * T + 1e-9
    assert np.hypot(*v[-1]) < 1e-3  # stopped again (the stop command gets through within a few steps)


# -- the kicker's delay --------------------------------------------------------------------------
def shoot_at_face(sim, heading, incoming_deg, lateral, speed=3.0, kick=3.0, steps=60):
    """Ball rolled at the kicker face of blue 0 (at the origin, facing ``heading``) from direction
    ``incoming_deg`` (world), aimed to touch the face ``lateral`` [m] off its centre; the kicker armed."""
    sim.place_robot("blue", 0, 0.0, 0.0, heading)
    n = np.array([math.cos(heading), math.sin(heading)])
    t = np.array([-n[1], n[0]])
    touch = n * (FACE + R_BALL) + lateral * t
    d = np.array([math.cos(math.radians(incoming_deg)), math.sin(math.radians(incoming_deg))])
    sim.place_ball(*(touch - 0.4 * d), *(speed * d))
    events = []
    for _ in range(steps):
        events += sim.step([RobotCommand("blue", 0, kick_speed=kick, kick_mode=KickMode.ON_CONTACT)]).events
    return events


@pytest.mark.parametrize("delay", [0.0, 0.005])
def test_head_on_ball_is_kicked_with_the_delay(delay):
    sim = sim_with(exact(kick_delay=delay))
    events = shoot_at_face(sim, math.pi, 0.0, 0.0)
    kicks = [e for e in events if e.kind == "kick"]
    assert len(kicks) == 1
    k = kicks[0]
    if delay:
        assert k.t - k.detail["t_trigger"] == pytest.approx(delay, abs=1e-9)
    assert not [e for e in events if e.kind == "touch" and e.detail.get("kick_missed")]
    out = np.array(k.detail["v_out"])
    assert math.degrees(abs(math.atan2(out[1], -out[0]))) < 1.0  # sent back along the heading
    assert np.linalg.norm(out) == pytest.approx(3.0 + 0.2 * 3.0 * 0.85, rel=0.1)  # kick + damped rebound


def test_a_glancing_ball_slides_off_the_face_before_a_delayed_kick_fires():
    """The same glancing ball: kicked by an instant kicker and by a 2 ms one, missed (a touch) by a 5 ms one."""
    # facing -x; the ball comes in 70 deg off the face normal at 3 m/s and meets the face 3.8 cm off
    # its centre (the face is 4.1 cm wide each side), moving towards that edge along it
    geometry = dict(heading=math.pi, incoming_deg=70.0, lateral=-0.038)
    for delay in (0.0, 0.002):
        events = shoot_at_face(sim_with(exact(kick_delay=delay)), **geometry)
        assert [e.kind for e in events if e.kind == "kick"] == ["kick"], delay
    delayed = shoot_at_face(sim_with(exact(kick_delay=0.005)), **geometry)
    assert "kick" not in [e.kind for e in delayed]
    missed = [e for e in delayed if e.kind == "touch" and e.detail.get("kick_missed")]
    assert len(missed) == 1
    assert missed[0].t - missed[0].detail["t_trigger"] == pytest.approx(0.005, abs=1e-9)


def test_immediate_kick_waits_for_the_plate():
    sim = sim_with(exact(kick_delay=0.005))
    sim.arrange({("blue", 0): (0.0, 0.0, 0.0)}, ball=(FACE + R_BALL + 0.002, 0.0))
    obs = sim.step([RobotCommand("blue", 0, kick_speed=3.0, kick_mode=KickMode.IMMEDIATE)])
    kick = next(e for e in obs.events if e.kind == "kick")
    assert kick.t == pytest.approx(0.005, abs=1e-9) and kick.detail["t_trigger"] == 0.0
    assert obs.feedback[("blue", 0)].kicked
    assert obs.truth.ball_vel[0] == pytest.approx(3.0, abs=0.08)


def test_realistic_runs_are_deterministic():
    def run(seed):
        sim = sim_with(load_robot_profile("cmrd2006"), vision="realistic", blue=2, seed=seed, field="f180-2006")
        sim.arrange({("blue", 0): (-1.0, 0.0, 0.0), ("blue", 1): (1.0, 0.0, math.pi)},
                    ball=(-1.0 + FACE + R_BALL + 0.002, 0.0))
        rows = []
        for k in range(150):
            obs = sim.step([RobotCommand("blue", 0, forward=0.3, angular=0.2, kick_speed=3.0,
                                         kick_mode=KickMode.IMMEDIATE if k < 3 else KickMode.NONE),
                            RobotCommand("blue", 1, left=0.3, kick_speed=2.0, kick_mode=KickMode.ON_CONTACT)])
            t = obs.truth
            rows.append(np.concatenate([t.ball_pos, t.ball_vel, *[np.r_[r.pos, r.theta, r.vel, r.omega]
                                                                  for r in t.robots.values()]]))
        return np.array(rows), sim.commands_lost
    a, la = run(5)
    b, lb = run(5)
    assert np.array_equal(a, b) and la == lb
    c, _ = run(6)
    assert not np.array_equal(a, c)
