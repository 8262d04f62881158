"""The adaptive play selector (stp.adaptive): it converges on synthetic outcome streams, tracks a
switch, keeps classes apart, and its file reloads to the same learner."""

from __future__ import annotations

import json

import numpy as np
import pytest

from sslcombo.errors import ConfigError, StateError
from sslcombo.geometry.field import load_field
from sslcombo.stp.adaptive import ARMS, LearnerConfig, PlayLearner, class_name, situation_class
from sslcombo.world.state import BallState, RobotState, WorldState


def stream(learner: PlayLearner, rates: dict, n: int, rng, cls: str = "line-1") -> list[str]:
    """Feed ``n`` synthetic outcomes (arm scores with its rate); the arms chosen."""
    picks = []
    for _ in range(n):
        arm = learner.choose(cls, rng)
        learner.update(cls, arm, bool(rng.random() < rates[arm]))
        picks.append(arm)
    return picks


@pytest.mark.parametrize("rule", ["thompson", "stp"])
@pytest.mark.parametrize("best", ARMS)
def test_a_learner_fed_a_synthetic_stream_converges_to_its_best_arm(rule, best):
    rates = {a: 0.15 for a in ARMS}
    rates[best] = 0.45
    hits = 0
    for seed in range(5):
        picks = stream(PlayLearner(LearnerConfig(rule=rule)), rates, 300, np.random.default_rng(seed))
        hits += sum(p == best for p in picks[200:])
    assert hits / (5 * 100) > 0.7, (rule, best, hits)


def test_thompson_tracks_an_outcome_stream_that_switches_its_best_arm():
    a = {"shoot": 0.6, "direct-pass": 0.1, "123": 0.1}
    b = {"shoot": 0.05, "direct-pass": 0.1, "123": 0.5}
    before = after = 0
    for seed in range(5):
        learner, rng = PlayLearner(), np.random.default_rng(seed)
        picks = stream(learner, a, 100, rng) + stream(learner, b, 100, rng)
        before += sum(p == "shoot" for p in picks[60:100])
        after += sum(p == "123" for p in picks[160:200])  # 60 attacks after the switch
    assert before / 200 > 0.75 and after / 200 > 0.7, (before, after)


def test_classes_learn_apart():
    learner, rng = PlayLearner(), np.random.default_rng(4)
    for _ in range(150):
        stream(learner, {"shoot": 0.7, "direct-pass": 0.0, "123": 0.0}, 1, rng, "line-0")
        stream(learner, {"shoot": 0.0, "direct-pass": 0.0, "123": 0.7}, 1, rng, "noline-2")
    assert max(learner.values("line-0"), key=learner.values("line-0").get) == "shoot"
    assert max(learner.values("noline-2"), key=learner.values("noline-2").get) == "123"


@pytest.mark.parametrize("rule", ["thompson", "stp"])
def test_persisted_weights_reload_identically(tmp_path, rule):
    learner = PlayLearner(LearnerConfig(rule=rule))
    stream(learner, {"shoot": 0.3, "direct-pass": 0.2, "123": 0.5}, 40, np.random.default_rng(5))
    path = learner.save(tmp_path / "adapt.json")
    again = PlayLearner.load(path)
    assert again.to_dict() == learner.to_dict()
    assert json.loads(path.read_text()) == learner.to_dict()
    # the same generator state picks the same plays from both from now on
    r1, r2 = np.random.default_rng(9), np.random.default_rng(9)
    assert [learner.choose("line-1", r1) for _ in range(20)] == [again.choose("line-1", r2) for _ in range(20)]
    assert not list(tmp_path.glob(".adapt.json.*"))  # no temporary file left behind


def test_bad_files_and_settings_are_refused(tmp_path):
    with pytest.raises(ConfigError, match="does not exist"):
        PlayLearner.load(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ConfigError, match="not valid JSON"):
        PlayLearner.load(tmp_path / "bad.json")
    doc = PlayLearner().to_dict()
    doc["classes"] = {"line-0": {"a": [1.0, -2.0, 1.0], "b": [1.0, 1.0, 1.0]}}
    with pytest.raises(ConfigError, match="positive numbers"):
        PlayLearner.from_dict(doc)
    with pytest.raises(ConfigError, match="rule"):
        LearnerConfig(rule="greedy")
    with pytest.raises(ConfigError, match="unknown play"):
        PlayLearner().update("line-0", "dribble", True)


def test_the_class_is_what_the_team_sees():
    fld = load_field("div-b")
    mk = lambda i, p, mine: RobotState(i, mine, np.array(p, dtype=float), 0.0, np.zeros(2))  # noqa: E731
    w = WorldState(0.0, fld, BallState(np.zeros(2), np.zeros(2), True, 0.0), (mk(0, (0.0, 0.0), True),),
                   (mk(0, (4.3, 0.0), False), mk(1, (2.0, 1.0), False), mk(2, (1.0, -1.0), False)))
    assert situation_class(w, True) == "line-2"  # the keeper in its defence area does not count
    assert situation_class(w, False) == class_name(False, 2) == "noline-2"
    assert class_name(True, 7) == "line-3"


def test_the_adaptive_selector_needs_a_learner():
    from sslcombo.profiles import load_robot_profile
    from sslcombo.stp.params import PlayParams
    from sslcombo.stp.team import TeamAI
    from sslcombo.world.ball_model import load_ball

    with pytest.raises(StateError, match="PlayLearner"):
        TeamAI(load_field("div-b"), load_robot_profile("modern"), load_ball(), params=PlayParams(selector="adaptive"))
