"""Scenario episodes over UDP: the runner's result type, reproducible, with the transport counted."""

import pytest

from sslcombo.runner.outcome import FAILURES, OUTCOMES


@pytest.mark.slow
def test_an_episode_over_udp_is_an_episode_result_and_reproducible():
    from sslcombo.protocol.netrun import run_episode_over_udp
    from sslcombo.runner.episode import EpisodeResult

    a = run_episode_over_udp("experiment-2", 1)
    b = run_episode_over_udp("experiment-2", 1)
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
