"""The selection study's parts: seeded situations, paired summaries, the replay, and an adaptive
episode that is the forced episode of its pick, bit for bit."""

from __future__ import annotations

import numpy as np
import pytest

from sslcombo.errors import ConfigError
from sslcombo.experiments.adaptive_runs import fixed, replay, switching, windows
from sslcombo.experiments.selection import summarise
from sslcombo.experiments.situations import DEFENCES, draw_spots, situation, situation_rng
from sslcombo.experiments.trials import trial_seed
from sslcombo.runner.episode import run_episode
from sslcombo.stp.adaptive import ARMS, LearnerConfig, PlayLearner


def test_situations_are_seeded_and_every_defence_meets_the_same_one():
    a = draw_spots(situation_rng(16, 3))
    b = draw_spots(situation_rng(16, 3))
    assert all(np.array_equal(a[k], b[k]) for k in "ABC")
    assert not np.array_equal(draw_spots(situation_rng(16, 4))["A"], a["A"])
    s1 = situation(16, 3, "keeper + 1 interceptor", "auto")
    s3 = situation(16, 3, "keeper + 3 interceptors", "123")
    assert s1.attackers == s3.attackers and s1.opponents[1].start == s3.opponents[1].start
    assert [o.kind for o in situation(16, 3, "keeper + marker + blocker + interceptor", "auto").opponents] == [
        "active-goalie", "man-marker", "pass-blocker", "interceptor"]
    assert s1.opponent_profile == "modern" and s1.positioning == "play"
    with pytest.raises(ConfigError, match="unknown defence"):
        situation(16, 0, "a wall", "auto")


def test_an_adaptive_episode_is_the_forced_episode_of_its_pick():
    learner = PlayLearner(LearnerConfig(rule="stp"), {"line-0": {"w": [100.0, 0.01, 0.01]},
                                                      "noline-0": {"w": [100.0, 0.01, 0.01]}})
    s = situation(16, 1, "stationary keeper", "auto", extra_team={"selector": "adaptive"})
    seed = trial_seed(16, 1)
    r = run_episode(s, seed, learner=learner, record=True)
    a = r.metrics["adaptive"]
    assert r.recording["meta"]["adaptive"] == a  # what the viewer shows
    assert a["play"] == "shoot" and learner.episodes == 1 and learner.classes[a["class"]]["n"] == 1
    f = run_episode(situation(16, 1, "stationary keeper", "shoot"), seed)
    assert (r.trial_class, r.duration, r.play) == (f.trial_class, f.duration, f.play)
    with pytest.raises(ConfigError, match="PlayLearner"):
        run_episode(s, seed)


def rec(cls: str, play: str) -> dict:
    return {"cls": cls, "play": play, "metrics": {"stage": "shot" if cls in ("success", "saved") else "held",
                                                  "decisions": [{"branch": "shoot" if play == "shoot" else "open-space"}]}}


def test_the_summary_pairs_auto_with_the_forced_plays_situation_by_situation():
    d = "active keeper"
    cells = {(d, "auto"): [rec("saved", "shoot"), rec("success", "123"), rec("saved", "shoot")],
             (d, "shoot"): [rec("saved", "shoot")] * 3,
             (d, "direct-pass"): [rec("intercepted", "direct-pass")] * 3,
             (d, "123"): [rec("success", "123"), rec("success", "123"), rec("wide", "123")]}
    e = summarise(cells, d)
    assert e["plays"]["auto"]["goals"]["count"] == 1 and e["best_forced"] == "123"
    assert e["oracle"]["count"] == 2
    assert e["auto_picked_a_best_play"]["count"] == 2  # situation 0: shot where 123 scored; 2: nothing scored
    assert e["regret_vs_oracle"]["mean"] == pytest.approx(1 / 3)
    assert e["plays"]["123"]["goals_per_shot"]["rate"] == pytest.approx(1.0)  # two shots, both goals
    assert e["plays"]["auto"]["shots"]["count"] == 3


def test_a_replay_on_a_table_where_one_play_always_scores_learns_it():
    table = [{"shoot": False, "direct-pass": False, "123": True}] * 10
    tables = {"keeper + 1 interceptor": (table, [True] * 10), "active keeper": (
        [{"shoot": True, "direct-pass": False, "123": False}] * 10, [True] * 10)}
    recs = replay(tables, fixed("keeper + 1 interceptor", 200), PlayLearner(), np.random.default_rng(0))
    assert all(r["class"] == "line-1" for r in recs)
    assert windows(recs)[-1]["rate"] > 0.9 and len(windows(recs)) == 8
    sw = replay(tables, switching(["active keeper", "keeper + 1 interceptor"], 200, 50), PlayLearner(),
                np.random.default_rng(1))
    assert [w["defence"] for w in windows(sw, 50)] == ["active keeper", "keeper + 1 interceptor"] * 2
    assert set(DEFENCES) >= {"stationary keeper", "active keeper"} and set(ARMS) == {"shoot", "direct-pass", "123"}
