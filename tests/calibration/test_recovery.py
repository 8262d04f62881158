"""The calibration recovers the plant from vision alone, within the tolerances of docs/calibration.md.

Each plant is calibrated through a tripwire engine (the routine cannot read truth); the tests
then compare with the plant's drawn numbers and with a fresh truth engine on the same plant.
Tolerances are about twice the worst error measured over varied:0-5 and grsim-like:0
(``tests/calibration/survey.py --test-plan``), except where noted.
``SSLCOMBO_CALIBRATION_SWEEP=1 pytest -m slow tests/calibration`` adds four more varied plants.
"""

import math
import os

import numpy as np
import pytest

from conftest import PLANTS, SLOW_PLANTS
from truth import ball_prediction_errors, redirect_truth_errors, robot_truth, rolling_deceleration

SWEEP = pytest.mark.skipif(not os.environ.get("SSLCOMBO_CALIBRATION_SWEEP"),
                           reason="four more plants (~45 s): SSLCOMBO_CALIBRATION_SWEEP=1 pytest -m slow tests/calibration")
ALL = [*PLANTS, *(pytest.param(*p, marks=[pytest.mark.slow, SWEEP]) for p in SLOW_PLANTS)]


@pytest.mark.parametrize("name, seed", ALL)
def test_vision_and_response(plants, name, seed):
    c = plants(name, seed)
    v, p = c.cal.vision, c.plant.vision
    assert abs(v.delay - p.delay) < 0.001
    assert abs(v.frame_drop - p.frame_drop) < 0.04
    assert abs(v.ball_sigma / p.ball_sigma - 1) < 0.3
    for r in c.cal.response:
        tr = robot_truth(c.plant, r.key)
        assert abs(r.command_delay - p.command_delay) < 0.005, (r.key, r.command_delay, p.command_delay)
        assert abs(r.time_constant - tr.drive_time_constant) < 0.025, (r.key, r.time_constant, tr.drive_time_constant)
        assert abs(r.gain / tr.drive_gain - 1) < 0.04, (r.key, r.gain, tr.drive_gain)
        assert r.vision_delay == v.delay and r.latency == pytest.approx(r.command_delay + v.delay)


@pytest.mark.parametrize("name, seed", ALL)
def test_ball_and_kickers(plants, name, seed):
    c = plants(name, seed)
    b = c.cal.ball
    assert abs(b.model.acc_roll / rolling_deceleration(c) - 1) < 0.02
    assert b.early_drop == (name == "grsim-like")
    cal_err, nominal_err = ball_prediction_errors(c)
    # varied:1 (a long, soft slide) is the worst seen: 12.9 cm against the nominal models' 20.6 cm
    assert max(cal_err) < 0.15 and max(cal_err) < 0.7 * max(nominal_err), (cal_err, nominal_err)
    gains = np.array([k.gain for k in c.cal.kicker])
    truth = np.array([robot_truth(c.plant, k.key).kick_gain for k in c.cal.kicker])
    rel = gains / gains.mean() - truth / truth.mean()
    assert np.all(np.abs(rel) < 0.035), rel
    if name == "varied":  # grSim-like: the front-loaded drop goes into k_switch and the gain (docs)
        assert np.all(np.abs(gains / truth - 1) < 0.07), gains / truth
        assert abs(b.model.acc_roll / c.plant.ball.acc_roll - 1) < 0.02


@pytest.mark.parametrize("name, seed", ALL)
def test_redirect(plants, name, seed):
    c = plants(name, seed)
    r = c.cal.redirect
    assert r.redirects >= 15 and r.angle_min < 30 and r.angle_max > 85
    chosen = next(s for s in r.scores if s.name == r.chosen)
    assert chosen.rms_deg < 3.5 and chosen.p95_deg < 7.0, chosen
    assert (r.bend > 0.05) == c.plant.kick_keeps_spin, (r.bend, c.plant.kick_keeps_spin)
    if c.plant.kick_keeps_spin:
        immediate = next(s for s in r.scores if s.name == "immediate")
        assert immediate.rms_deg > 1.5 * chosen.rms_deg  # the bend is real and the settled model holds it
    shares = []
    err, nominal = redirect_truth_errors(c, shares=shares)
    assert len(err) >= 6
    rms = math.sqrt(float(np.mean(err ** 2)))
    assert rms < 3.5 and np.max(np.abs(err)) < 7.0, err
    assert rms < 0.6 * math.sqrt(float(np.mean(nominal ** 2))), (err, nominal)
    if c.plant.kick_keeps_spin and name == "varied":
        # the kept spin, in the AI's terms: the share that turns the true kicked ball into the true
        # settled direction (0.8-0.9 on MuJoCo's varied plants); the calibration found 0.6-0.7 when it
        # fitted the share to the whole track's shape (docs/calibration.md, "Spin-keeping plants")
        true = float(np.median([s for s in shares if s is not None]))
        assert abs(r.immediate.spin_kept - true) < 0.1 and abs(r.spin_kept - true) < 0.1, (r.immediate.spin_kept,
                                                                                            r.spin_kept, true)
