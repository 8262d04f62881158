"""The episode runner: outcomes and failure classes, bounded runs, bad input, replays, the CLI."""

from __future__ import annotations

import json
import math
from dataclasses import dataclass, field

import numpy as np
import pytest
from click.testing import CliRunner

from sslcombo import recording
from sslcombo.errors import ConfigError, InputError
from sslcombo.profiles import load_robot_profile
from sslcombo.runner.cli import episode as episode_cmd
from sslcombo.runner.episode import run_episode
from sslcombo.runner.outcome import FAILURES, OUTCOMES, EpisodeReferee, Verdict, trial_class
from sslcombo.runner.replay import compare, replay, scenario_of
from sslcombo.runner.setup import start_poses
from sslcombo.scenario import load_scenario, parse, scenario_table
from sslcombo.world.ball_model import load_ball


def table(**kw) -> dict:
    d = {"name": "runner-test", "field": "f180-2006", "profile": "cmrd2006", "speed_limit": 1.0,
         "vision": "realistic", "b_control": "perpendicular", "play": "123", "positioning": "fixed",
         "robots": {"A": {"x": 0.05, "y": -0.95}, "B": {"x": 1.35, "y": -0.95}, "C": {"x": 1.35, "y": 0.35}},
         "opponents": [{"kind": "stationary-goalie", "x": 2.33, "y": 0.0}],
         "speeds": {"pass": 2.5, "redirect": 2.5, "shot": 4.0}, "trials": 1, "seed": 5, "jitter": 0.02,
         "timeout": 6.0}
    d.update(kw)
    return d


# -- the referee on synthetic truth ---------------------------------------------------------------
@dataclass
class Truth:
    time: float
    ball_pos: np.ndarray
    ball_vel: np.ndarray
    robots: dict = field(default_factory=dict)


@dataclass
class Ev:
    t: float
    kind: str
    team: str | None
    robot_id: int | None
    detail: dict = field(default_factory=dict)


ROLES = {"A": 0, "B": 1, "C": 2}


def referee(play="123") -> EpisodeReferee:
    r = EpisodeReferee(timeout=5.0, kicker_offset=0.08)
    r.set_play(play, ROLES)
    return r


def feed(ref: EpisodeReferee, script) -> None:
    """``script``: (t, ball speed, events) triples."""
    for t, speed, events in script:
        if ref.observe(Truth(t, np.array([0.5, 0.0]), np.array([speed, 0.0])), events):
            return


def kick(t, rid, team="blue"):
    return Ev(t, "kick", team, rid)


@pytest.mark.parametrize("script, outcome, failure", [
    # A -> B -> C -> goal
    ([(0.1, 2.0, [kick(0.1, 0)]), (0.6, 2.0, [kick(0.6, 1)]), (1.1, 3.0, [kick(1.1, 2)]),
      (1.5, 3.0, [Ev(1.5, "goal", "blue", 2)])], "goal", None),
    # an opponent touches the pass A -> B
    ([(0.1, 2.0, [kick(0.1, 0)]), (0.4, 1.5, [Ev(0.4, "touch", "yellow", 0)])], "intercepted", "intercepted"),
    # the keeper stops C's shot
    ([(0.1, 2.0, [kick(0.1, 0)]), (0.6, 2.0, [kick(0.6, 1)]), (1.1, 3.0, [kick(1.1, 2)]),
      (1.3, 1.0, [Ev(1.3, "touch", "yellow", 0)])], "intercepted", "saved"),
    # C's shot leaves the field beside the goal
    ([(0.1, 2.0, [kick(0.1, 0)]), (0.6, 2.0, [kick(0.6, 1)]), (1.1, 3.0, [kick(1.1, 2)]),
      (1.6, 3.0, [Ev(1.6, "out", "blue", 2)])], "out_of_field", "wide"),
    # B misses: the pass rolls out
    ([(0.1, 2.0, [kick(0.1, 0)]), (1.2, 1.0, [Ev(1.2, "out", "blue", 0)])], "out_of_field", "missed_redirect"),
    # B's redirect never reaches C: the ball stops
    ([(0.1, 2.0, [kick(0.1, 0)]), (0.6, 2.0, [kick(0.6, 1)])] + [(0.7 + 0.01 * i, 0.0, []) for i in range(40)],
     "ball_stopped", "missed_redirect"),
    # nobody kicks: time runs out (a ball at rest before the first kick is not "stopped")
    ([(0.01 * i, 0.0, []) for i in range(1, 520)], "timeout", "timeout"),
])
def test_the_referee_classifies_every_ending(script, outcome, failure):
    ref = referee()
    feed(ref, script)
    assert (ref.outcome, ref.failure) == (outcome, failure)
    assert ref.outcome in OUTCOMES and ref.failure in FAILURES


@pytest.mark.parametrize("play, kicks, scorer, failure, cls", [
    ("123", (0, 1, 2), "C", None, "success"),
    ("123", (0, 1), "B", "missed_redirect", "missed_redirect"),  # B's redirect went straight in
    ("direct-pass", (0,), "A", "missed_redirect", "missed_redirect"),  # A's pass went straight in
    ("shoot", (0,), "A", None, "success"),  # A's shot is the shot in the shoot play
])
def test_only_the_shooters_goal_is_a_success(play, kicks, scorer, failure, cls):
    ref = referee(play)
    script = [(0.1 + 0.5 * i, 2.0, [kick(0.1 + 0.5 * i, rid)]) for i, rid in enumerate(kicks)]
    t_goal = 0.2 + 0.5 * len(kicks)
    feed(ref, script + [(t_goal, 3.0, [Ev(t_goal, "goal", "blue", kicks[-1])])])
    assert ref.verdict == Verdict("goal", failure, t_goal) and ref.metrics["scorer"] == scorer
    assert ref.verdict.trial_class == cls and ref.verdict.success == (cls == "success")


def test_a_verdict_is_consistent_and_the_timeout_ends_once():
    assert trial_class("intercepted", "saved") == "saved"
    with pytest.raises(InputError, match="must end in a goal"):
        Verdict("timeout", None, 1.0)
    with pytest.raises(InputError, match="strange"):
        trial_class("timeout", "strange")
    with pytest.raises(InputError, match="outcome"):
        Verdict("lost", "timeout", 1.0)
    ref = referee()
    feed(ref, [(0.1, 2.0, [kick(0.1, 0)]), (0.4, 1.5, [Ev(0.4, "touch", "yellow", 0)])])
    assert ref.time_out(3.0) == Verdict("intercepted", "intercepted", 0.4)  # already over: unchanged
    ref = referee()
    assert ref.verdict is None and ref.outcome is None
    assert ref.time_out(3.0) == Verdict("timeout", "timeout", 3.0) and ref.end_time == 3.0


def test_an_own_goal_is_not_a_goal_and_a_direct_play_shot_is_cs_kick():
    ref = referee("direct-pass")
    feed(ref, [(0.1, 2.0, [kick(0.1, 0)]), (0.8, 3.0, [kick(0.8, 2)]), (1.2, 3.0, [Ev(1.2, "goal", "yellow", 2)])])
    assert (ref.outcome, ref.failure) == ("out_of_field", "wide") and ref.metrics["own_goal"]
    ref = referee("shoot")
    feed(ref, [(0.1, 4.0, [kick(0.1, 0)]), (0.5, 3.0, [Ev(0.5, "touch", "yellow", 0)])])
    assert ref.failure == "saved"  # A's shot is the shot in the shoot play


# -- whole episodes ---------------------------------------------------------------------------------
def test_an_episode_is_bounded_by_its_timeout():
    s = parse(table(timeout=0.3))
    r = run_episode(s, 1, record=True)
    assert r.outcome == "timeout" and r.failure == "timeout"
    assert r.duration == pytest.approx(0.3, abs=0.011)
    assert len(r.recording["frames"]) <= 31


def test_start_poses_are_seeded_jittered_and_put_the_ball_at_as_kicker():
    s = parse(table(jitter=0.02))
    prof, ball = load_robot_profile("cmrd2006"), load_ball()
    p1 = start_poses(s, np.random.default_rng(3), prof, ball)
    p2 = start_poses(s, np.random.default_rng(3), prof, ball)
    p3 = start_poses(s, np.random.default_rng(4), prof, ball)
    assert p1 == p2 and p1 != p3
    a = p1.attackers["A"]
    d = math.hypot(p1.ball[0] - a.x, p1.ball[1] - a.y)
    assert d == pytest.approx(prof.kicker_offset + ball.radius + 0.001)
    b = p1.attackers["B"]
    assert math.atan2(b.y - a.y, b.x - a.x) == pytest.approx(a.theta)  # A faces B in the 1-2-3 shoot
    for r in ("A", "B", "C"):
        assert abs(p1.attackers[r].x - s.attackers[r].x) <= 3 * s.jitter + 1e-12


@pytest.mark.parametrize("change, match", [
    ({"robots": {"A": {"x": 0.0, "y": 0.0}, "B": {"x": 0.1, "y": 0.0}, "C": {"x": 1.0, "y": 0.0}}}, "overlap"),
    ({"robots": {"A": {"x": 9.0, "y": 0.0}, "B": {"x": 1.0, "y": 0.0}, "C": {"x": 1.0, "y": 1.0}}}, "outside"),
    ({"robots": {"A": {"x": 0.0, "y": 0.0}, "B": {"x": 1.0, "y": 0.0}}}, "missing attacker roles"),
    ({"opponents": [{"kind": "ninja", "x": 2.0, "y": 0.0}]}, "ninja"),
])
def test_bad_scenarios_are_refused_before_the_run(change, match):
    with pytest.raises(ConfigError, match=match):
        parse(table(**change))


def test_unknown_team_parameters_are_refused():
    with pytest.raises(ConfigError, match="unknown play parameters"):
        run_episode(parse(table(extra={"team": {"telepathy": True}})), 0)


def test_a_recorded_episode_replays_identically(tmp_path):
    s = load_scenario("experiment-1")
    r = run_episode(s, 7, record=True)
    assert r.outcome in OUTCOMES and r.recording["meta"]["outcome"] == r.outcome
    path = recording.save(r.recording, tmp_path / "ep.json.gz")
    doc = recording.load(path)
    assert scenario_of(doc) == s or scenario_table(scenario_of(doc)) == scenario_table(s)
    again, check = replay(path)
    assert check.identical, check.detail
    assert (again.outcome, again.failure, again.duration) == (r.outcome, r.failure, r.duration)
    frame = doc["frames"][len(doc["frames"]) // 2]
    assert {"t", "ball", "robots", "play", "tactics", "commands", "debug"} <= set(frame)
    assert any(f["debug"] for f in doc["frames"])
    # a recording that differs is caught, frame and key named
    tampered = json.loads(json.dumps(doc))
    tampered["frames"][5]["ball"]["x"] += 1e-9
    bad = compare(tampered, doc)
    assert not bad.identical and bad.first_difference == 5 and "ball" in bad.detail


def test_the_episode_command_saves_and_replays_a_recording(tmp_path):
    out = tmp_path / "one.json"
    res = CliRunner().invoke(episode_cmd, ["experiment-2", "--seed", "3", "--out", str(out), "--json"])
    assert res.exit_code == 0, res.output
    summary = json.loads(res.output)
    assert summary["outcome"] in OUTCOMES and summary["decisions"] == ["123"]
    assert recording.load(out)["meta"]["seed"] == 3
    res = CliRunner().invoke(episode_cmd, ["--replay", str(out)])
    assert res.exit_code == 0 and "identical" in res.output
    res = CliRunner().invoke(episode_cmd, ["no-such-scenario"])
    assert res.exit_code != 0 and "does not exist" in res.output
