"""The paper-2006 AI (ai_presets): B turns to C (its heading at contact is the direction to C),
the preset parses and refuses bad names, and our AI is not it."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sslcombo.ai_presets import IMPROVEMENTS, PAPER_2006, parse_ai
from sslcombo.errors import ConfigError
from sslcombo.runner.episode import run_episode
from sslcombo.runner.setup import play_params
from sslcombo.scenario import load_scenario

HEADING_TOL = math.radians(2.0)  #: [rad] B's heading tracks its command to within this at contact


def b_heading_error(ai: str, seed: int = 1) -> float:
    """[rad] B's true heading at its kick minus the direction from the ball to C's kicker."""
    s = load_scenario("experiment-2").with_(ai=ai, vision="ideal", jitter=0.0)
    res = run_episode(s, seed, record=True)
    kick = next(e for e in res.events if e["kind"] == "kick" and e.get("id") == 1)
    frame = next(f for f in res.recording["frames"] if f["t"] >= kick["t"] - 1e-9)
    robots = {r["id"]: r for r in frame["robots"] if r["team"] == "blue"}
    b, c = robots[1], robots[2]
    reach = 0.081 + 0.0215  # cmrd2006 kicker offset + ball radius: C's contact point
    cx, cy = c["x"] + reach * math.cos(c["theta"]), c["y"] + reach * math.sin(c["theta"])
    to_c = math.atan2(cy - frame["ball"]["y"], cx - frame["ball"]["x"])
    return math.remainder(b["theta"] - to_c, 2 * math.pi)


def test_the_paper_presets_b_faces_c_at_contact_and_ours_does_not():
    assert abs(b_heading_error("paper-2006")) < HEADING_TOL
    # ours turns B further (it compensates for the incoming ball): the test can tell them apart
    assert abs(b_heading_error("ours")) > 2 * HEADING_TOL


def test_the_preset_sets_the_papers_play_parameters():
    p = play_params(load_scenario("experiment-1").with_(ai="paper-2006"))
    assert (p.kick_aim, p.meeting_rule, p.pass_test, p.region_model, p.c_finish) == (
        "face-target", "geometric", "region", "paper", "one-touch")
    ours = play_params(load_scenario("experiment-1"))
    assert (ours.kick_aim, ours.meeting_rule, ours.pass_test) == ("redirect-model", "search", "ball-aware")
    assert not parse_ai("paper-2006").predict_response and parse_ai("ours").predict_response
    assert not parse_ai("paper-2006").predict_kicks and parse_ai("ours").predict_kicks


def test_improvements_switch_one_setting_each():
    for imp, (params, resp) in IMPROVEMENTS.items():
        a = parse_ai(f"paper-2006+{imp}")
        changed = {k for k in PAPER_2006 if a.params[k] != PAPER_2006[k]}
        assert changed == set(params)
        assert (a.predict_response, a.predict_kicks) == (resp == "predict_response", resp == "predict_kicks")


@pytest.mark.parametrize("bad", ["paper-2007", "ours+response-model", "paper-2006+wings", "",
                                 "paper-2006+meeting-search+meeting-search"])
def test_bad_ai_names_are_refused(bad):
    with pytest.raises(ConfigError, match="ai"):
        load_scenario("experiment-1").with_(ai=bad)
