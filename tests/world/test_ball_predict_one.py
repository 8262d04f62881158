"""``TwoPhaseBall.predict_one`` (the world model's scalar path) is bit for bit ``predict``."""

import numpy as np
from hypothesis import given
from hypothesis import strategies as st

from sslcombo.world.ball_model import load_ball

BALL = load_ball()
coord = st.floats(-6.0, 6.0, allow_nan=False)
speed = st.floats(-8.0, 8.0, allow_nan=False)


@given(coord, coord, speed, speed, st.floats(-0.5, 5.0, allow_nan=False),
       st.one_of(st.none(), st.floats(-1.0, 8.0, allow_nan=False)))
def test_predict_one_equals_predict(x, y, vx, vy, t, sw):
    p, v = BALL.predict((x, y), (vx, vy), t, sw)
    assert BALL.predict_one(x, y, vx, vy, t, sw) == (p[0], p[1], v[0], v[1])


def test_predict_one_at_rest_and_tiny_speeds():
    for vx, vy in ((0.0, 0.0), (1e-13, 0.0), (0.0, -3e-12), (2.0, 0.0)):
        for t in (0.0, 0.01, 0.3, 10.0):
            p, v = BALL.predict(np.array([1.0, -2.0]), np.array([vx, vy]), t)
            assert BALL.predict_one(1.0, -2.0, vx, vy, t) == (p[0], p[1], v[0], v[1])
