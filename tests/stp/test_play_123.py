"""The 1-2-3 shoot on the simulator: it scores against a goalkeeper that stands still.

The standard arrangement is the shipped ``experiment-3`` (the paper's Fig. 10 situation: a 90
degree redirect at B, B in the improved ``perpendicular`` control, a stationary keeper, robots
at 1.0 m/s, realistic vision, jittered starts).
"""

from __future__ import annotations

from sslcombo.runner.episode import run_episode
from sslcombo.scenario import load_scenario, parse


def _sequence(frames, key: str) -> list[str]:
    """The tactics one robot ran, in order, without repeats."""
    out: list[str] = []
    for f in frames:
        name = f["tactics"].get(key)
        if name and (not out or out[-1] != name):
            out.append(name)
    return out


def test_the_123_shoot_scores_against_a_stationary_goalkeeper():
    s = load_scenario("experiment-3")
    results = [run_episode(s, seed, record=(seed == 0)) for seed in range(3)]
    goals = [r for r in results if r.outcome == "goal"]
    assert len(goals) >= 2, [(r.outcome, r.failure) for r in results]
    for r in goals:
        m = r.metrics
        assert r.play == "123" and m["scorer"] == "C"
        assert m["t_kick_A"] < m["t_kick_B"] < m["t_kick_C"] < r.duration  # A -> B -> C -> goal
        assert 0.3 < m["t_pass_ab"] < 1.5 and 0.2 < m["t_pass_bc"] < 1.5
        assert 60.0 < m["redirect_angle_deg"] < 130.0  # about the arrangement's 90 degrees
    frames = results[0].recording["frames"]
    assert _sequence(frames, "blue:0")[:3] == ["prepare-pass", "pass", "hold"]
    assert _sequence(frames, "blue:1")[:2] == ["position-for-redirect", "redirect"]
    assert _sequence(frames, "blue:2")[:2] == ["position-for-shot", "shoot"]
    steps = []
    for f in frames:
        if f["play"] == "123" and (not steps or steps[-1] != f["step"]):
            steps.append(f["step"])
    assert steps == ["setup", "pass", "redirect", "shoot"]
    assert results[0].metrics["decisions"][0]["c_finish"]["finish"] == "one-touch"  # the paper's play at C's ~90 deg


def test_c_receives_then_shoots_where_its_one_touch_turn_is_small():
    """A ball coming at C from its side (C's turn about 70 deg): the play's finish table picks
    receive-then-shoot; C receives, turns round the ball and scores."""
    s = parse({"name": "small-turn", "field": "div-a", "profile": "cmrd2006", "speed_limit": 1.0,
               "vision": "realistic", "b_control": "perpendicular", "play": "123", "positioning": "fixed",
               "robots": {"A": {"x": 1.23, "y": -0.69}, "B": {"x": 2.6, "y": 0.09}, "C": {"x": 3.34, "y": -0.89}},
               "opponents": [{"kind": "stationary-goalie", "x": 5.89, "y": 0.0}],
               "speeds": {"pass": 2.5, "redirect": 2.5, "shot": 4.0}, "trials": 1, "seed": 0, "jitter": 0.02,
               "timeout": 8.0})
    r = run_episode(s, 2, record=True)
    f = r.metrics["decisions"][0]["c_finish"]
    assert f["finish"] == "receive" and f["c_turn_deg"] < 85 and f["p_receive"] > f["p_one_touch"], f
    assert r.outcome == "goal" and r.metrics["scorer"] == "C", (r.outcome, r.failure)
    steps = []
    for fr in r.recording["frames"]:
        if fr["play"] == "123" and (not steps or steps[-1] != fr["step"]):
            steps.append(fr["step"])
    assert steps == ["setup", "pass", "redirect", "receive", "shoot"]


def test_the_play_places_b_and_c_itself_and_scores():
    """Forced 1-2-3 shoot with ``positioning = "play"``: C searches open space, B the vertex."""
    s = parse({"name": "placed", "field": "f180-2006", "profile": "cmrd2006", "speed_limit": 1.0,
               "vision": "realistic", "b_control": "perpendicular", "play": "123", "positioning": "play",
               "robots": {"A": {"x": 0.05, "y": -0.95}, "B": {"x": 0.4, "y": 0.9}, "C": {"x": 0.8, "y": 0.0}},
               "opponents": [{"kind": "stationary-goalie", "x": 2.33, "y": 0.0},
                             {"kind": "interceptor", "x": 0.8, "y": -0.6}],
               "speeds": {"pass": 2.5, "redirect": 2.5, "shot": 4.0}, "trials": 1, "seed": 0, "jitter": 0.02,
               "timeout": 8.0})
    r = run_episode(s, 1)
    d = r.metrics["decisions"][0]
    assert d["branch"] == "123"
    assert d["vertex"]["safe"] == 1.0 and d["vertex"]["margin_ab"] > 0 and d["vertex"]["margin_bc"] > 0
    assert r.outcome == "goal" and r.metrics["scorer"] == "C", (r.outcome, r.failure)
