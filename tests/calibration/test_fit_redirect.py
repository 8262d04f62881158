"""The outgoing-ball fit of a redirect: the kept spin from the settled direction, and balls from rest.

The MuJoCo side of it (the share against the truth engine's redirects) is in ``test_recovery.py``;
these are the fit's own cases on tracks drawn with the model itself (``spin_aim.spin_positions``).
"""

import math
from dataclasses import replace

import numpy as np
import pytest

from sslcombo.calibration.fit_redirect import fit_outgoing, spin_from_direction
from sslcombo.stp.skills.spin_aim import spin_positions
from sslcombo.world.ball_model import load_ball

BALL = replace(load_ball(), acc_slide=4.6, acc_roll=0.34, k_switch=0.57)


def _settled(v_out, share, v_in, k=BALL.k_switch):
    return k * np.asarray(v_out) + (1.0 - k) * share * np.asarray(v_in)


@pytest.mark.parametrize("share", [0.0, 0.4, 0.85, 1.2])
def test_spin_from_direction_inverts_the_settled_velocity(share):
    v_in, v_out = np.array([0.1, 1.6]), np.array([2.8, -0.9])
    s = _settled(v_out, share, v_in)
    assert spin_from_direction(BALL.k_switch, v_out, v_in, math.atan2(s[1], s[0])) == pytest.approx(share, abs=1e-9)


def test_spin_from_direction_refuses_what_it_cannot_tell():
    assert spin_from_direction(BALL.k_switch, [2.0, 0.0], [0.0, 0.0], 0.1) is None  # a kick from rest
    assert spin_from_direction(BALL.k_switch, [2.0, 0.0], [-1.5, 0.05], 0.0) is None  # straight back along the pass


def _track(share, v_in, v_out, rng, duration=1.1, sigma=0.0015):
    t = np.arange(0.015, duration, 1 / 60)
    xy = spin_positions(BALL, np.zeros(2), v_out, share * np.asarray(v_in), t)
    return t, xy + rng.normal(0.0, sigma, xy.shape)


def test_fit_outgoing_finds_the_share_and_the_kick_on_a_spun_track():
    rng = np.random.default_rng(4)
    v_in, v_out = np.array([0.05, 1.5]), np.array([2.9, -0.6])
    shares = []
    for _ in range(6):
        t, xy = _track(0.85, v_in, v_out, rng)
        o = fit_outgoing(BALL, t, xy, np.zeros(2), v_in)
        assert np.linalg.norm(o.v_out - v_out) < 0.12, o.v_out
        assert math.isfinite(o.tail_angle)
        settled = _settled(v_out, 0.85, v_in)
        assert abs(math.remainder(o.tail_angle - math.atan2(settled[1], settled[0]), 2 * math.pi)) < math.radians(1.0)
        shares.append(o.spin)
    assert abs(float(np.median(shares)) - 0.85) < 0.08, shares


def test_fit_outgoing_of_a_kick_from_rest():
    # the online observer fits kicks from rest too (no incoming ball, no spin to tell)
    t, xy = _track(0.0, [0.0, 0.0], np.array([3.0, 0.4]), np.random.default_rng(5))
    o = fit_outgoing(BALL, t, xy, np.zeros(2), np.zeros(2))
    assert np.all(np.isfinite(o.v_out)) and np.linalg.norm(o.v_out - [3.0, 0.4]) < 0.1
