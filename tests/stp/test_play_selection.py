"""The selection procedure of sec. 4.4 on the simulator, in situations built for each branch.

Field f180-2006 (4.9 x 3.4 m, we attack the goal at x = +2.45), cmrd2006 robots at 1 m/s,
realistic vision, a goalkeeper standing still at (2.33, 0). C and B stay where they are
(``positioning = "fixed"``) so that each situation is exactly the one described.
"""

from __future__ import annotations

import pytest

from sslcombo.runner.episode import run_episode
from sslcombo.scenario import parse

GOALIE = [("stationary-goalie", 2.33, 0.0)]


def scenario(robots: dict, opponents, *, play="auto", positioning="fixed", timeout=4.0, **kw):
    d = {"name": "selection-test", "field": "f180-2006", "profile": "cmrd2006", "speed_limit": 1.0,
         "vision": "realistic", "b_control": "perpendicular", "play": play, "positioning": positioning,
         "robots": {k: {"x": x, "y": y} for k, (x, y) in robots.items()},
         "opponents": [{"kind": k, "x": x, "y": y} for k, x, y in opponents],
         "speeds": {"pass": 2.5, "redirect": 2.5, "shot": 4.0}, "trials": 1, "seed": 0, "jitter": 0.01,
         "timeout": timeout}
    d.update(kw)
    return parse(d)


def first_decision(result) -> dict:
    decisions = result.metrics["decisions"]
    assert decisions, "the selector made no decision"
    return decisions[0]


def test_a_with_an_open_goal_shoots():
    # A 1.3 m in front of the goal, the keeper in the middle: a wide interval beside it
    s = scenario({"A": (1.2, -0.4), "B": (0.0, -1.0), "C": (0.2, 1.0)}, GOALIE)
    r = run_episode(s, 11)
    d = first_decision(r)
    assert d["branch"] == "shoot" and d["open_angle"] > 0.06
    assert r.play == "shoot" and r.metrics.get("t_kick_A") is not None


def test_a_blocked_with_c_free_makes_the_direct_play():
    # A on the right wing, a defender right in front of it towards the goal; C at the top of the
    # area with a free line from A and a shot past the keeper
    s = scenario({"A": (1.6, -1.2), "B": (0.0, 0.8), "C": (1.2, 0.3)}, GOALIE + [("stationary", 1.9, -0.85)])
    r = run_episode(s, 12)
    d = first_decision(r)
    assert d["branch"] == "direct-pass", d
    assert d["a_to_c"]["ok"] and d["c_incidence"] < 1.2
    assert r.play == "direct-pass" and r.metrics.get("t_kick_A") is not None
    assert r.failure != "intercepted"


BLOCKED_123 = dict(robots={"A": (0.05, -0.95), "B": (1.35, -0.95), "C": (1.35, 0.35)},
                   # a defender in front of A (no shot), an interceptor on the middle of A->C
                   opponents=GOALIE + [("stationary", 0.45, -0.75), ("interceptor", 0.70, -0.30)])


@pytest.mark.parametrize("pass_test", ["ball-aware", "region"])
def test_an_interceptor_on_the_line_a_c_makes_the_selection_avoid_the_direct_pass(pass_test):
    s = scenario(timeout=0.6, extra={"team": {"pass_test": pass_test}}, **BLOCKED_123)
    r = run_episode(s, 13)
    branches = [d["branch"] for d in r.metrics["decisions"]]
    assert "direct-pass" not in branches and "shoot" not in branches, branches
    d = first_decision(r)
    assert d["a_to_c"]["ok"] is False
    assert d["branch"] in ("123", "reschedule")
    if pass_test == "ball-aware":  # B's lines go round the interceptor: the 1-2-3 shoot runs
        assert d["branch"] == "123" and d["a_to_b"]["ok"] and d["b_to_c"]["ok"]


def test_the_1_2_3_branch_runs_and_b_redirects_past_the_interceptor():
    r = run_episode(scenario(timeout=5.0, **BLOCKED_123), 14)
    assert first_decision(r)["branch"] == "123"
    assert r.play == "123"
    assert "t_kick_B" in r.metrics, r.metrics  # the ball got through to B, who redirected it
