"""Ball prediction against the two-phase model."""

import math

import numpy as np
import pytest

from sslcombo.errors import InputError
from sslcombo.world.ball_model import TwoPhaseBall
from sslcombo.world.prediction import ball_at, path, stop_point, stop_time, switch_speed_of, time_to_travel
from sslcombo.world.state import BallState

MODEL = TwoPhaseBall()


def kicked(pos=(0.0, 0.0), vel=(3.0, 0.0), switch=None):
    v = np.asarray(vel, float)
    sw = MODEL.k_switch * float(np.hypot(*v)) if switch is None else switch
    return BallState(np.asarray(pos, float), v, True, 0.0, switch_speed=sw)


def test_stop_point_and_time_follow_the_model():
    b = kicked(vel=(3.0, 4.0))
    d = float(MODEL.stop_distance(5.0))
    np.testing.assert_allclose(stop_point(b, MODEL), [0.6 * d, 0.8 * d])
    assert stop_time(b, MODEL) == pytest.approx(float(MODEL.stop_time(5.0)))
    p, v = ball_at(b, MODEL, stop_time(b, MODEL) + 1.0)
    np.testing.assert_allclose(p, stop_point(b, MODEL), atol=1e-9)
    np.testing.assert_allclose(v, 0.0, atol=1e-9)


def test_time_to_travel_inverts_ball_at():
    b = kicked(vel=(0.0, -2.5))
    for t in (0.05, 0.3, 1.0, 3.0):
        p, _ = ball_at(b, MODEL, t)
        assert time_to_travel(b, MODEL, np.hypot(*(p - b.pos))) == pytest.approx(t, rel=1e-9)
    assert time_to_travel(b, MODEL, 100.0) == math.inf


def test_unknown_phase_means_rolling():
    b = BallState(np.zeros(2), np.array([1.0, 0.0]), True, 0.0, switch_speed=None)
    assert switch_speed_of(b) == 1.0
    assert stop_point(b, MODEL)[0] == pytest.approx(1.0 / (2 * MODEL.acc_roll))


def test_path_samples_end_at_the_stop_point():
    b = kicked(vel=(1.0, 1.0))
    pts = path(b, MODEL, horizon=100.0, n=10)
    assert pts.shape == (10, 2)
    np.testing.assert_allclose(pts[-1], stop_point(b, MODEL), atol=1e-9)


def test_bad_prediction_time():
    with pytest.raises(InputError, match="prediction time"):
        ball_at(kicked(), MODEL, float("inf"))
