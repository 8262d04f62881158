"""Scenario episodes over UDP: the runner's result type, reproducible, with the transport counted;
an adapting AI (``sslcombo ai --adapt``) learns into its file, and the next one starts from it."""

import json

import pytest

from sslcombo.adapt import store
from sslcombo.kick_model import RedirectModel

from sslcombo.runner.outcome import FAILURES, OUTCOMES


@pytest.mark.slow
def test_an_episode_over_udp_is_an_episode_result_and_reproducible(tmp_path):
    from sslcombo.protocol.netrun import run_episode_over_udp
    from sslcombo.runner.episode import EpisodeResult
    from sslcombo.scenario import load_scenario

    s = load_scenario("experiment-2").with_(plant="varied")  # a plant off nominal
    path = tmp_path / "adapt.json"
    a = run_episode_over_udp(s, 1, plant_seed=5, adapt=path)  # learning: it plays on what it started with
    b = run_episode_over_udp(s, 1, plant_seed=5)
    assert isinstance(a, EpisodeResult)
    assert a.outcome in OUTCOMES and a.failure in FAILURES and a.play == "123"
    assert a.scenario == "experiment-2" and a.seed == 1
    t = a.metrics["transport"]
    assert t["server"]["lockstep_timeouts"] == 0
    assert t["server"]["dropped"] == {} and t["ai"]["input"]["dropped"] == {}
    # one answer per vision frame (60 Hz over the episode), plus the AI's hello packets; the answer
    # to the frame of the episode's last step may come after the server stopped counting
    assert t["ai"]["ticks"] >= 50 * a.duration and t["ai"]["hellos"] >= 1
    hello_and_ticks = t["ai"]["hellos"] + t["ai"]["ticks"]
    assert hello_and_ticks - 1 <= t["server"]["accepted"]["robot_control"] <= hello_and_ticks
    assert (a.outcome, a.failure, a.duration, a.events) == (b.outcome, b.failure, b.duration, b.events)
    learnt_into_the_file_and_reloaded(a.metrics["adapt"], path, s)


def learnt_into_the_file_and_reloaded(a: dict, path, s) -> None:
    """The episode's kicks are in the file, under the bed the embedded runner names; the next AI on
    that bed rebuilds its beliefs from them; another bed in the same file is kept apart."""
    from sslcombo.protocol.team_process import team_adaptation, team_beliefs

    bed = store.bed_key("mujoco", "varied", 5)
    assert a["bed"] == bed and a["episodes"] == 1 and a["loaded"] is None
    assert a["kicks"] >= 2, a  # A's pass and B's redirect, at least
    doc = json.loads(path.read_text())
    assert doc["format"] == "sslcombo-adapt" and list(doc["beds"]) == [bed]
    saved = store.load(path)[bed]
    assert (saved.accepted, saved.rejected) == (a["kicks"], a["rejected"]) and saved.summary() == a["learnt"]
    nxt = team_adaptation(path, bed, "blue", scenario=s)
    base = team_beliefs("blue", scenario=s)
    beliefs = nxt.beliefs(base)
    assert nxt.loaded == saved.summary()
    assert beliefs.redirect == saved.redirect() and beliefs.redirect != RedirectModel()
    assert beliefs.actuation.robots[0].kick_gain == saved.gain(0) != 1.0
    other = team_adaptation(path, "grsim", "blue", scenario=s)
    other.beliefs(base)
    other.save()
    assert set(json.loads(path.read_text())["beds"]) == {bed, "grsim"}
    assert store.load(path)[bed].to_dict() == saved.to_dict()
