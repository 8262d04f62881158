"""rSim (rc-robosim) as a second engine: the real rSim, no mocks.

Skipped when rc-robosim is not installed (``make rsim``), unless SSLCOMBO_REQUIRE_RSIM=1 (CI):
then the missing engine fails the suite.
"""

import dataclasses
import math
import os
import sys

import numpy as np
import pytest

try:
    import robosim  # noqa: F401
except ImportError:
    if os.environ.get("SSLCOMBO_REQUIRE_RSIM") == "1":
        raise
    pytest.skip("rc-robosim is not installed (make rsim)", allow_module_level=True)

from sslcombo.errors import ConfigError, InputError
from sslcombo.frames import KickMode, RobotCommand
from sslcombo.geometry.field import load_field
from sslcombo.profiles import load_robot_profile, load_vision_profile
from sslcombo.runner.outcome import OUTCOMES, EpisodeReferee
from sslcombo.runner.setup import ROLE_IDS
from sslcombo.scenario import load_scenario
from sslcombo.sim import CommandArrays, RobotSpec, SimConfig
from sslcombo.sim.rsim_backend import RsimEngine
from sslcombo.sim.rsim_field import BALL_RADIUS, KICKER_OFFSET, map_field

AT_PLATE = KICKER_OFFSET + BALL_RADIUS + 0.002  #: [m] robot centre to a ball resting at its plate


def exact(prof):
    return dataclasses.replace(prof, kick_speed_sigma=0.0, kick_angle_sigma=0.0, kick_delay=0.0,
                               drive_time_constant=0.0, drive_noise=0.0)


def engine(blue=1, yellow=0, *, vision="ideal", field="f180-2006", seed=0, profile_exact=True, **cfg):
    prof = load_robot_profile("cmrd2006")
    prof = exact(prof) if profile_exact else prof
    specs = [RobotSpec("blue", i, prof) for i in range(blue)] + [RobotSpec("yellow", i, prof) for i in range(yellow)]
    vis = load_vision_profile(vision) if isinstance(vision, str) else vision
    return RsimEngine(SimConfig(field=load_field(field), vision=vis, **cfg), specs, np.random.default_rng(seed))


def run(sim, seconds, commands=lambda k: ()):
    """Step ``seconds``; returns the observations."""
    return [sim.step(list(commands(k))) for k in range(int(round(seconds / sim.config.control_dt)))]


def kicks(observations):
    return [e for o in observations for e in o.events if e.kind == "kick"]


def test_straight_kick_gives_a_kick_event_and_a_ball_that_moves_and_decelerates():
    sim = engine()
    sim.arrange({("blue", 0): (-1.5, 0.2, 0.0)}, ball=(-1.5 + AT_PLATE, 0.2))
    obs = run(sim, 1.5, lambda k: [RobotCommand("blue", 0, kick_speed=3.0, kick_mode=KickMode.IMMEDIATE)] if k == 0 else [])
    ks = kicks(obs)
    assert len(ks) == 1
    k = ks[0]
    assert (k.team, k.robot_id, k.detail["mode"]) == ("blue", 0, "immediate")
    assert k.detail["commanded_speed"] == 3.0
    assert k.detail["v_out"][0] == pytest.approx(3.0, abs=0.05) and abs(k.detail["v_out"][1]) < 1e-3
    assert obs[0].feedback[("blue", 0)].kicked
    speed = np.array([np.hypot(*o.truth.ball_vel) for o in obs])
    x = np.array([o.truth.ball_pos[0] for o in obs])
    assert x[-1] > -1.5 + 2.0  # it moved
    assert np.all(np.diff(speed[1:]) <= 1e-9)  # and only slowed down
    i01 = int(round(0.1 / sim.config.control_dt))
    assert 0.6 < speed[i01] / speed[0] < 0.85  # rSim's early drop (sliding at ~10 m/s^2)
    late = speed[int(0.5 / 0.01):]
    roll = -np.polyfit(np.arange(len(late)) * 0.01, late, 1)[0]
    assert roll == pytest.approx(0.70, abs=0.05)  # then rolling


def test_on_contact_fires_once_while_the_kicker_stays_armed():
    sim = engine(blue=2)
    # robot 1 faces -x and waits; robot 0 passes along +x; robot 1 stays armed for the whole run
    sim.arrange({("blue", 0): (-1.5, 0.0, 0.0), ("blue", 1): (0.5, 0.0, math.pi)}, ball=(-1.5 + AT_PLATE, 0.0))

    def cmds(k):
        out = [RobotCommand("blue", 1, kick_speed=2.0, kick_mode=KickMode.ON_CONTACT)]
        if k == 0:
            out.append(RobotCommand("blue", 0, kick_speed=2.5, kick_mode=KickMode.IMMEDIATE))
        return out

    obs = run(sim, 2.5, cmds)
    ks = [(e.robot_id, e.detail["mode"]) for e in kicks(obs)]
    assert ks == [(0, "immediate"), (1, "on_contact")]
    k1 = kicks(obs)[1]
    assert k1.detail["v_in"][0] > 0.5  # the ball before the plate, moving at robot 1
    assert k1.detail["v_out"][0] < -2.0  # sent back: kick 2.0 plus 0.2 of the incoming normal component
    assert sum(o.feedback[("blue", 1)].kicked for o in obs) == 1


def test_a_ball_resting_at_an_armed_plate_is_kicked_once():
    sim = engine()
    sim.arrange({("blue", 0): (0.0, 0.0, 0.5)}, ball=(AT_PLATE * math.cos(0.5), AT_PLATE * math.sin(0.5)))
    obs = run(sim, 1.0, lambda k: [RobotCommand("blue", 0, kick_speed=1.5, kick_mode=KickMode.ON_CONTACT)])
    assert len(kicks(obs)) == 1
    assert kicks(obs)[0].detail["direction"] == pytest.approx(0.5, abs=0.01)


def test_frames_have_the_profiles_delay_and_show_the_state_at_capture():
    vis = dataclasses.replace(load_vision_profile("ideal"), delay=0.035)
    sim = engine(vision=vis)
    sim.arrange({("blue", 0): (-1.0, 0.3, 0.0)}, ball=(0.5, -0.2, 1.0, 0.5))
    truths, frames = {}, []
    for o in run(sim, 1.0, lambda k: [RobotCommand("blue", 0, forward=0.5)]):
        truths[round(o.time, 6)] = o.truth
        for f in o.frames:
            assert f.t_sent == pytest.approx(f.t_capture + 0.035)
            assert o.time - sim.config.control_dt < f.t_sent <= o.time + 0.002 + 1e-9
            frames.append(f)
    assert 55 <= len(frames) <= 60  # 60 Hz, the first 35 ms not yet delivered
    gaps = np.diff([f.t_capture for f in frames])
    assert np.all(np.abs(gaps - 1 / 60) <= 0.002 + 1e-9)  # on rSim's 2 ms steps
    for f in frames:
        t = round(f.t_capture, 6)
        if t in truths:  # captured at the end of a control step: compare with that step's truth
            tr = truths[t]
            assert (f.balls[0].x, f.balls[0].y) == pytest.approx(tuple(tr.ball_pos), abs=1e-9)
            r = f.robots_blue[0]
            assert (r.x, r.y) == pytest.approx(tuple(tr.robots[("blue", 0)].pos), abs=1e-9)


def test_realistic_frames_carry_the_realistic_delay():
    sim = engine(vision="realistic")
    frames = [f for o in run(sim, 0.5) for f in o.frames]
    assert frames and all(f.t_sent - f.t_capture == pytest.approx(0.035) for f in frames)


def test_positions_are_reported_in_our_fields_coordinates():
    mapping = map_field(load_field("f180-2006"))
    assert mapping.rsim.name == "Division B" and mapping.dx == pytest.approx(4.5 - 2.45)
    assert map_field(load_field("div-b")).dx == 0.0 and map_field(load_field("div-a")).rsim.name == "Division A"
    sim = engine(blue=1, yellow=1, vision="ideal")
    sim.arrange({("blue", 0): (1.2, -0.7, 0.3), ("yellow", 0): (-2.2, 1.5, -2.0)}, ball=(-0.4, 0.9))
    obs = run(sim, 0.1)[-1]
    tr = obs.truth
    assert tuple(tr.robots[("blue", 0)].pos) == pytest.approx((1.2, -0.7), abs=2e-3)
    assert tr.robots[("blue", 0)].theta == pytest.approx(0.3, abs=2e-3)
    assert tuple(tr.robots[("yellow", 0)].pos) == pytest.approx((-2.2, 1.5), abs=2e-3)
    assert tr.robots[("yellow", 0)].theta == pytest.approx(-2.0, abs=2e-3)
    assert tuple(tr.ball_pos) == pytest.approx((-0.4, 0.9), abs=1e-6)
    f = obs.frames[-1]
    assert (f.robots_blue[0].x, f.robots_blue[0].y) == pytest.approx((1.2, -0.7), abs=2e-3)
    assert (f.robots_yellow[0].x, f.robots_yellow[0].y) == pytest.approx((-2.2, 1.5), abs=2e-3)


@pytest.mark.parametrize("y, kind, line", [(0.2, "goal", None), (0.45, "out", "goal line")])
def test_goals_are_decided_on_our_field_not_on_rsims(y, kind, line):
    # the 2006 goal is 0.7 m wide at x = 2.45; rSim's is 1.0 m wide at x = 4.5 (ours + 2.05)
    sim = engine()
    sim.place_ball(1.9, y, 3.0, 0.0)
    events = [e for o in run(sim, 1.0) for e in o.events]
    assert [e.kind for e in events] == [kind]
    e = events[0]
    assert e.detail["pos"][0] == pytest.approx(2.45 + BALL_RADIUS, abs=0.04)
    if kind == "goal":
        assert (e.team, e.detail["side"]) == ("blue", "+x")
    else:
        assert e.detail["line"] == line


def test_a_placed_ball_moves_at_its_velocity_and_robot_velocities_are_refused():
    sim = engine()
    sim.place_ball(0.0, 0.0, 1.5, -0.5)
    v = run(sim, 0.01)[-1].truth.ball_vel
    assert tuple(v) == pytest.approx((1.5, -0.5), abs=0.15)  # sliding off from the placed velocity
    with pytest.raises(InputError, match=r"velocity \(0\.300, 0\.000\) m/s: rSim cannot set a robot's velocity"):
        sim.arrange({("blue", 0): (0.0, 1.0, 0.0, 0.3, 0.0)})
    with pytest.raises(InputError, match="ball speed 25.00 m/s"):
        sim.place_ball(0.0, 0.0, 25.0, 0.0)


def test_bad_input_names_the_value():
    sim = engine(blue=2)
    with pytest.raises(InputError, match="unknown robot 'yellow' 3"):
        sim.step([RobotCommand("yellow", 3)])
    with pytest.raises(InputError, match="two commands for blue 1"):
        sim.step([RobotCommand("blue", 1), RobotCommand("blue", 1, forward=1.0)])
    with pytest.raises(InputError, match=r"blue 0 at \(2\.900, 0\.000\) m is outside the field"):
        sim.arrange({("blue", 0): (2.9, 0.0, 0.0)})
    with pytest.raises(InputError, match="overlaps blue 1"):
        sim.arrange({("blue", 0): (0.0, 0.0, 0.0), ("blue", 1): (0.1, 0.0, 0.0)})
    with pytest.raises(InputError, match="ball at .* overlaps blue 0"):
        sim.arrange({("blue", 0): (0.0, 0.0, 0.0), ("blue", 1): (1.0, 0.0, 0.0)}, ball=(0.05, 0.0))
    with pytest.raises(InputError, match="ball x must be a finite number"):
        sim.place_ball(float("nan"), 0.0)
    with pytest.raises(ConfigError, match="whole number of milliseconds"):
        RsimEngine(SimConfig.from_names(), [], np.random.default_rng(0), physics_dt=0.0015)
    with pytest.raises(ConfigError, match="integer multiple of rSim's physics_dt"):
        RsimEngine(SimConfig.from_names(control_dt=0.015, physics_dt=0.001), [], np.random.default_rng(0))
    wide = dataclasses.replace(load_field("div-a"), boundary=0.5)
    with pytest.raises(ConfigError, match="fits on none of rSim's fields"):
        map_field(wide)


def test_without_rsim_the_engine_says_how_to_install_it(monkeypatch):
    monkeypatch.setitem(sys.modules, "robosim", None)  # import robosim now raises ImportError
    with pytest.raises(ConfigError, match="make rsim"):
        engine()


def test_same_seed_same_run():
    def one(arrays=False):
        sim = engine(blue=1, yellow=1, vision="realistic", profile_exact=False, seed=5)
        sim.arrange({("blue", 0): (-1.0, 0.0, 0.0), ("yellow", 0): (1.0, 0.3, math.pi)}, ball=(-1.0 + AT_PLATE, 0.0))
        cmds = [RobotCommand("blue", 0, forward=0.3, kick_speed=2.0, kick_mode=KickMode.ON_CONTACT),
                RobotCommand("yellow", 0, left=0.2)]
        obs = [sim.step(CommandArrays.of(cmds, sim.index) if arrays else cmds) for _ in range(80)]  # 0.8 s
        return ([(f.t_capture, f.balls, f.robots_blue, f.robots_yellow) for o in obs for f in o.frames],
                [tuple(o.truth.ball_pos) for o in obs], sim.commands_lost, [e.kind for o in obs for e in o.events])

    first = one()
    assert first == one() == one(arrays=True)  # CommandArrays: the same run
    assert "kick" in first[3]


def test_pass_redirect_and_shot_are_kick_events_of_the_right_robots():
    """A (blue 0) passes, B (1) redirects, C (2) shoots, all seen by the runner's referee; C stands
    where a dry run without it says B's redirect takes the ball (rSim's ball bends: see the docs)."""
    hb = 2.4  # B turned so that the redirect goes up and back; the pass along y = -0.6 meets its plate
    a, b = (-1.6, -0.6, 0.0), (0.0, -0.6 - (KICKER_OFFSET + BALL_RADIUS) * math.sin(hb), hb)
    ball = (a[0] + AT_PLATE, a[1])
    park_c = (-2.0, 1.4, 0.0)

    def script(c_armed):
        def cmds(k):
            out = [RobotCommand("blue", 1, kick_speed=2.0, kick_mode=KickMode.ON_CONTACT)]
            if k == 0:
                out.append(RobotCommand("blue", 0, kick_speed=2.5, kick_mode=KickMode.IMMEDIATE))
            if c_armed:
                out.append(RobotCommand("blue", 2, kick_speed=3.0, kick_mode=KickMode.ON_CONTACT))
            return out
        return cmds

    # dry run: where B's redirect takes the ball 1.0 m after B
    dry = engine(blue=3)
    dry.arrange({("blue", 0): a, ("blue", 1): b, ("blue", 2): park_c}, ball=ball)
    path = [tuple(o.truth.ball_pos) for o in run(dry, 3.0, script(False))]
    bk = next(i for i, p in enumerate(path) if math.hypot(p[0] - b[0], p[1] - b[1]) < 0.15)
    far = next(p for p in path[bk:] if math.hypot(p[0] - b[0], p[1] - b[1]) > 1.0)
    i_far = path.index(far)
    d = np.subtract(path[i_far], path[i_far - 1])
    heading = math.atan2(-d[1], -d[0])  # C faces the ball coming at it
    reach = KICKER_OFFSET + BALL_RADIUS + 0.002  # C's centre behind the point where the ball meets its plate
    c = (far[0] - reach * math.cos(heading), far[1] - reach * math.sin(heading))
    sim = engine(blue=3)
    sim.arrange({("blue", 0): a, ("blue", 1): b, ("blue", 2): (c[0], c[1], heading)}, ball=ball)
    ref = EpisodeReferee(timeout=5.0, kicker_offset=KICKER_OFFSET, team="blue")
    ref.set_play("123", {"A": 0, "B": 1, "C": 2})
    obs = run(sim, 3.0, script(True))
    for o in obs:
        ref.observe(o.truth, o.events)
    assert [(e.robot_id, e.detail["mode"]) for e in kicks(obs)] == [(0, "immediate"), (1, "on_contact"),
                                                                    (2, "on_contact")]
    assert [k.robot_id for k in ref.kicks] == [0, 1, 2]
    assert ref.stage.value == "shot"


def test_an_episode_of_experiment_3_runs_on_rsim_end_to_end():
    from sslcombo.runner.episode import run_episode
    import sslcombo.scenarios
    from pathlib import Path

    s = load_scenario(Path(sslcombo.scenarios.__file__).parent / "experiment-3.toml")
    s = dataclasses.replace(s, engine="rsim", timeout=3.0)
    r = run_episode(s, 1)
    assert r.outcome in OUTCOMES and r.metrics["engine"] == "rsim"
    kicks_ = [e for e in r.events if e["kind"] == "kick"]
    assert kicks_ and kicks_[0]["team"] == "blue" and kicks_[0]["id"] == ROLE_IDS["A"]
    assert kicks_[0]["detail"]["commanded_speed"] == pytest.approx(s.speeds.pass_)
