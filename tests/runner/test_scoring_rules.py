"""The scoring rules of issue 14, each on a constructed episode the referee must classify.

- C's kick counts as a 1-2-3 only if B's kicker fired on the ball first;
- a ball that bounced off B's body (a touch, no kick) is its own failure class, ``body_bounce``;
- "held" is measured from the shooter's kicker face, not from its centre;
- per pass, the league's criteria (ball within one robot radius of the receiver's kicker,
  receiver within 0.5 m of the planned target, arrival within 0.35 s of the planned time).
"""

from __future__ import annotations

import math

import numpy as np
import pytest

from sslcombo.experiments.results import pass_criteria
from sslcombo.sim.observation import RobotTruth, SimEvent, TruthState
from sslcombo.runner.outcome import (BALL_RADIUS, FAILURE_CLASSES, HELD_REACH, ON_TARGET, ON_TIME, EpisodeReferee,
                                     PassPlan, Stage)

KO = 0.08  #: [m] kicker offset of the constructed robots
ROLES = {"A": 0, "B": 1, "C": 2}


def Robot(pos, theta):
    """A still robot of the constructed episodes."""
    return RobotTruth(np.asarray(pos, dtype=float), theta, np.zeros(2), 0.0)


def referee(play="123") -> EpisodeReferee:
    r = EpisodeReferee(timeout=5.0, kicker_offset=KO, ball_radius=BALL_RADIUS, robot_radius=0.09)
    r.set_play(play, ROLES)
    return r


def step(ref, t, ball=(0.5, 0.0), vel=(2.0, 0.0), events=(), robots=None) -> bool:
    return ref.observe(TruthState(t, np.array(ball, dtype=float), np.array(vel, dtype=float), robots or {}), list(events))


def kick(t, rid):
    return SimEvent(t, "kick", "blue", rid, {"commanded_speed": 2.5})


def touch(t, rid, face=False):
    return SimEvent(t, "touch", "blue", rid, {"face": face})


def goal(t):
    return SimEvent(t, "goal", "blue", None, {"scoring_team": "blue"})


def test_there_is_a_body_bounce_class():
    assert "body_bounce" in FAILURE_CLASSES


def test_cs_goal_without_bs_kick_is_not_a_123():
    """A -> (bounce off B's body) -> C kicks -> goal: a goal, but a body bounce, not a success."""
    ref = referee()
    step(ref, 0.1, events=[kick(0.1, 0)])
    step(ref, 0.6, events=[touch(0.6, 1)])
    step(ref, 1.1, events=[kick(1.1, 2)])
    assert ref.stage is Stage.TO_REDIRECT and ref.metrics["shooter_kicked_before_redirect"] == 1.1
    step(ref, 1.5, events=[goal(1.5)])
    assert ref.outcome == "goal" and ref.failure == "body_bounce" and not ref.verdict.success


def test_cs_kick_without_any_touch_of_b_is_a_missed_redirect():
    """A's pass passes B untouched, C kicks it in: not a 1-2-3, and not a bounce either."""
    ref = referee()
    step(ref, 0.1, events=[kick(0.1, 0)])
    step(ref, 1.1, events=[kick(1.1, 2)])
    step(ref, 1.5, events=[goal(1.5)])
    assert (ref.outcome, ref.failure) == ("goal", "missed_redirect")


def test_a_body_bounce_that_rolls_out_is_a_body_bounce():
    ref = referee()
    step(ref, 0.1, events=[kick(0.1, 0)])
    step(ref, 0.6, events=[touch(0.6, 1, face=False)])
    step(ref, 1.2, events=[SimEvent(1.2, "out", "blue", 1, {})])
    assert (ref.outcome, ref.failure) == ("out_of_field", "body_bounce")
    assert ref.metrics["touch_B_face"] is False and ref.summary()["t_touch_B"] == 0.6


def test_a_touch_followed_by_bs_kick_is_a_redirect():
    """The ball sensor's touch, then the kicker fires: the redirect counts, C's goal is a success."""
    ref = referee()
    step(ref, 0.1, events=[kick(0.1, 0)])
    step(ref, 0.6, events=[touch(0.6, 1, face=True)])
    step(ref, 0.61, events=[kick(0.61, 1)])
    step(ref, 1.1, events=[kick(1.1, 2)])
    step(ref, 1.5, events=[goal(1.5)])
    assert ref.verdict.success


def test_the_bounce_class_needs_the_redirector():
    """In the direct play there is no B: a touch of C that ends out is a missed redirect."""
    ref = referee("direct-pass")
    step(ref, 0.1, events=[kick(0.1, 0)])
    step(ref, 0.6, events=[touch(0.6, 2)])
    step(ref, 1.2, events=[SimEvent(1.2, "out", "blue", 2, {})])
    assert ref.failure == "missed_redirect"


def _stopped_ball_at(offset_along: float, offset_side: float, theta: float = 0.0):
    """The ball stops near C (at the origin, heading ``theta``) after B's redirect: the failure,
    or None while the play goes on (the ball is held)."""
    ref = referee()
    c = Robot(np.zeros(2), theta)
    robots = {("blue", 2): c}
    u = np.array([math.cos(theta), math.sin(theta)])
    v = np.array([-u[1], u[0]])
    ball = c.pos + offset_along * u + offset_side * v
    step(ref, 0.1, ball=ball, events=[kick(0.1, 0)], robots=robots)
    step(ref, 0.6, ball=ball, events=[kick(0.6, 1)], robots=robots)
    for i in range(40):
        if step(ref, 0.7 + 0.01 * i, ball=ball, vel=(0.0, 0.0), robots=robots):
            break
    return ref.failure


@pytest.mark.parametrize("theta", [0.0, 2.0])
def test_held_is_measured_from_the_kicker_face(theta):
    rest = KO + BALL_RADIUS
    assert _stopped_ball_at(rest, 0.0, theta) is None  # resting on the face: held
    assert _stopped_ball_at(rest + 0.5 * HELD_REACH, 0.5 * HELD_REACH, theta) is None
    # as near C's centre, but at its side or back: not held (the old rule, from the centre, held both)
    assert _stopped_ball_at(0.0, rest, theta) == "missed_redirect"
    assert _stopped_ball_at(-rest, 0.0, theta) == "missed_redirect"


def _pass_episode(receiver_offset: float, ball_miss: float, late: float) -> dict:
    """A -> B with a plan (B's contact point at (1, 0), 0.5 s); B's kicker ends ``receiver_offset``
    [m] off the target, the ball passes ``ball_miss`` [m] from B's kicker, ``late`` [s] after plan."""
    ref = referee()
    target = (1.0, 0.0)
    ref.set_plan({("A", "B"): PassPlan(target, 0.5)})
    b = Robot(np.array([1.0 + KO + BALL_RADIUS, receiver_offset]), math.pi)  # facing A, contact point offset in y
    robots = {("blue", 1): b}
    step(ref, 0.1, ball=(0.0, 0.0), events=[kick(0.1, 0)], robots=robots)
    ref.set_plan({("A", "B"): PassPlan((9.0, 9.0), 9.0)})  # after A's kick the plan is frozen
    kicker = b.pos + KO * np.array([-1.0, 0.0])
    t_arr = 0.6 + late
    for t in np.arange(0.11, t_arr + 0.2, 0.01):
        # the ball runs along y = kicker y + ball_miss and is nearest the kicker at t_arr
        x = kicker[0] + 2.0 * (t - t_arr)
        step(ref, float(t), ball=(x, kicker[1] + ball_miss), robots=robots)
    return ref.summary()["passes"][0]


def test_the_league_pass_criteria_are_measured_per_pass():
    good = _pass_episode(0.1, 0.02, 0.1)
    assert good["pass"] == "A-B" and good["target"] == [1.0, 0.0] and good["t_planned"] == pytest.approx(0.6)
    assert good["ball_at_kicker"] and good["receiver_on_target"] and good["on_time"]
    assert good["receiver_offset"] == pytest.approx(0.1, abs=1e-9)
    assert not _pass_episode(ON_TARGET + 0.05, 0.02, 0.0)["receiver_on_target"]
    assert not _pass_episode(0.0, 0.12, 0.0)["ball_at_kicker"]  # more than one robot radius (0.09 m)
    assert not _pass_episode(0.0, 0.0, ON_TIME + 0.05)["on_time"]
    assert _pass_episode(0.0, 0.0, -(ON_TIME - 0.05))["on_time"]


def test_result_files_get_the_rates_of_the_pass_criteria():
    recs = [{"metrics": {"passes": [_pass_episode(0.1, 0.02, 0.1)]}},
            {"metrics": {"passes": [_pass_episode(0.0, 0.0, 1.0)]}}, {"metrics": {}}]
    pc = pass_criteria(recs)
    assert pc["A-B"]["kicked"] == 2
    assert pc["A-B"]["on_time"]["rate"] == 0.5 and pc["A-B"]["ball_at_kicker"]["rate"] == 1.0
