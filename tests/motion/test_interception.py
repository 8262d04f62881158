"""Earliest interception against the two-phase ball and the bang-bang model, checked by brute force."""

import numpy as np
import pytest

from sslcombo.errors import InputError
from sslcombo.motion.bangbang import time_to_reach
from sslcombo.motion.interception import earliest_interception
from sslcombo.profiles import load_robot_profile
from sslcombo.world.ball_model import TwoPhaseBall
from sslcombo.world.prediction import ball_at, stop_point, stop_time
from sslcombo.world.state import BallState, RobotState

MODEL = TwoPhaseBall()
PROFILE = load_robot_profile("modern")


def kicked(pos=(0.0, 0.0), vel=(3.0, 0.0), switch=None):
    v = np.asarray(vel, float)
    sw = MODEL.k_switch * float(np.hypot(*v)) if switch is None else switch
    return BallState(np.asarray(pos, float), v, True, 0.0, switch_speed=sw)


def robot(pos, vel=(0.0, 0.0)):
    return RobotState(0, True, np.asarray(pos, float), 0.0, np.asarray(vel, float))


def brute_force(ball, rb, offset, horizon=5.0):
    ts = np.arange(0.0, min(horizon, stop_time(ball, MODEL)), 1e-4)
    p, _ = ball_at(ball, MODEL, ts)
    d = ball.vel / ball.speed
    tr = time_to_reach(rb.pos, rb.vel, p + d * offset, PROFILE.max_speed, PROFILE.acceleration, PROFILE.braking)
    i = np.argmax(tr <= ts)
    return ts[i] if (tr <= ts).any() else None


@pytest.mark.parametrize("rpos, rvel, offset", [
    ((2.0, 1.0), (0.0, 0.0), 0.0),
    ((2.0, 1.0), (0.0, 0.0), 0.1),
    ((1.0, -0.6), (1.0, 0.5), 0.1),
    ((4.0, 0.05), (-1.0, 0.0), 0.1),
    ((-0.5, 0.8), (0.0, 0.0), 0.0),
])
def test_earliest_interception_matches_brute_force(rpos, rvel, offset):
    ball = kicked(vel=(3.0, 0.0))
    rb = robot(rpos, rvel)
    it = earliest_interception(ball, MODEL, rb, PROFILE, offset=offset)
    t_bf = brute_force(ball, rb, offset)
    assert it is not None and t_bf is not None
    assert it.t_ball == pytest.approx(t_bf, abs=2.5e-3)  # refined to 0.04 s / 21
    assert it.t_robot <= it.t_ball + 1e-12 and it.slack >= 0
    np.testing.assert_allclose(it.point, ball_at(ball, MODEL, it.t_ball)[0], atol=1e-9)
    np.testing.assert_allclose(it.robot_point, it.point + np.array([offset, 0.0]), atol=1e-9)


def test_interception_at_the_stop_point_and_none():
    ball = kicked(vel=(1.0, 0.0))  # stops after ~1.4 m
    rb = robot((5.0, 3.0))  # too far to meet it while it rolls (it stops after 2.06 s)
    it = earliest_interception(ball, MODEL, rb, PROFILE, horizon=10.0)
    assert it is not None
    np.testing.assert_allclose(it.point, stop_point(ball, MODEL), atol=1e-9)
    assert it.t_ball == pytest.approx(stop_time(ball, MODEL)) and it.t_robot > it.t_ball
    assert earliest_interception(ball, MODEL, robot((30.0, 25.0)), PROFILE, horizon=2.0) is None


def test_ball_at_rest_interception():
    ball = BallState(np.array([1.0, 0.0]), np.zeros(2), True, 0.0)
    it = earliest_interception(ball, MODEL, robot((0.0, 0.0)), PROFILE, offset=0.1)
    np.testing.assert_allclose(it.robot_point, [0.9, 0.0])
    assert it.t_robot == it.t_ball > 0


def test_bad_arguments():
    with pytest.raises(InputError, match="horizon"):
        earliest_interception(kicked(), MODEL, robot((1, 1)), PROFILE, horizon=float("nan"))
