"""Online adaptation: the filter converges on a plant that differs from nominal, rejects an outlier,
keeps its bounds, and its state reloads identically (synthetic kicks: fast)."""

import json
import math

import numpy as np
import pytest

from sslcombo.adapt import store
from sslcombo.adapt.learner import GAIN_RANGE, Adaptation
from sslcombo.adapt.observer import KickObservation
from sslcombo.errors import ConfigError
from sslcombo.kick_model import RedirectModel

TRUE = RedirectModel(0.45, 0.55)  # far from the nominal 0.2 / 0.9
GAINS = {0: 0.9, 1: 1.08, 2: 1.0, 5: 1.0}


def kick(rng, robot, moving=True, law=TRUE, gains=GAINS, noise=0.03):
    """One synthetic kick: a redirect of a ball coming in at 1-3 m/s, or a pass from rest."""
    phi = rng.uniform(-math.pi, math.pi)
    n = np.array([math.cos(phi), math.sin(phi)])
    k = rng.uniform(1.5, 4.0)
    v_in = np.zeros(2)
    if moving:
        inc = rng.uniform(-1.2, 1.2)  # incoming ball within +-70 deg of the kicker normal
        back = np.array([math.cos(phi + inc), math.sin(phi + inc)])
        v_in = -rng.uniform(1.0, 3.0) * back
    v_robot = rng.normal(0.0, 0.2, 2)
    out = law.outgoing(gains[robot] * k * (1 + noise * rng.normal()), n, v_in) + rng.normal(0.0, noise, 2) + v_robot
    return KickObservation(robot, 0.0, k, n, v_in, v_in + v_robot, v_robot, out, 0.0, out, 20, 0.002)


def learnt(n=60, seed=1):
    rng = np.random.default_rng(seed)
    a = Adaptation.from_beliefs(RedirectModel(), None, [0, 1, 2])
    for i in range(n):
        robot = int(rng.integers(0, 3))
        a.observe(kick(rng, robot, moving=bool(i % 3)))
    return a, rng


def test_converges_on_a_plant_that_differs_from_nominal():
    a, _ = learnt()
    r = a.redirect()
    assert abs(r.normal_damping - TRUE.normal_damping) < 0.05
    assert abs(r.tangential_keep - TRUE.tangential_keep) < 0.03
    for rid, g in GAINS.items():
        assert abs(a.gain(rid) - g) < 0.03
    s = a.summary()
    assert s["accepted"] >= 57 and s["tangential_keep"][1] < 0.05  # it knows it has learnt
    # and the actuation sends what makes the learnt kicker achieve the wanted speed
    act = a.actuation(None, max_kick_speed=6.0, max_speed=2.0)
    assert act.robots[1].kick_gain == pytest.approx(a.gain(1))


def test_an_outlier_is_rejected_and_changes_nothing():
    a, rng = learnt()
    before = a.to_dict()
    bad = kick(rng, 1)
    bad = KickObservation(1, 0.0, bad.commanded, bad.heading, bad.v_in, bad.v_ball, bad.v_robot,
                          bad.v_out + np.array([2.5, -2.0]), 0.0, bad.v_out, 20, 0.002)
    v = a.observe(bad)
    assert not v["accepted"] and v["reason"] == "outlier" and v["nis"] > 13.8
    after = a.to_dict()
    assert after["mean"] == before["mean"] and after["cov"] == before["cov"]
    assert after["rejected"] == before["rejected"] + 1


def test_bounds_hold_against_a_wild_first_observation():
    """Before anything is learnt the gate is wide; the bounds still keep every model valid."""
    a = Adaptation.from_beliefs(RedirectModel(), None, [0])
    n = np.array([1.0, 0.0])
    v_in = np.array([-2.0, 1.5])
    wild = KickObservation(0, 0.0, 3.0, n, v_in, v_in, np.zeros(2), np.array([9.0, -6.0]), 0.0, np.zeros(2), 20, 0.0)
    a.observe(wild)
    m = a.redirect()  # a valid physical law whatever happened
    assert 0.0 <= m.normal_damping <= 1.0 and 0.0 <= m.tangential_keep <= 1.0
    assert GAIN_RANGE[0] <= a.gain(0) <= GAIN_RANGE[1]
    nan = KickObservation(0, 0.0, 3.0, n, v_in, v_in, np.zeros(2), np.array([math.nan, 0.0]), 0.0, n, 20, 0.0)
    assert a.observe(nan)["reason"] == "not finite"


def test_state_reloads_identically(tmp_path):
    a, rng = learnt(30)
    a.observe(kick(rng, 5))  # a robot it had not seen: its gain joins the state
    doc = json.loads(json.dumps(a.to_dict()))
    b = Adaptation.from_dict(doc)
    assert b.to_dict() == a.to_dict()
    assert b.redirect() == a.redirect()
    path = store.save({"mujoco/varied/7": a}, tmp_path / "adapt.json")
    back = store.load(path)
    assert list(back) == ["mujoco/varied/7"] and back["mujoco/varied/7"].to_dict() == a.to_dict()
    # the same kicks from here give the same state, bit for bit
    obs = kick(np.random.default_rng(3), 1)
    assert a.observe(obs) == back["mujoco/varied/7"].observe(obs)
    assert a.to_dict() == back["mujoco/varied/7"].to_dict()
    assert store.load(tmp_path / "missing.json") == {}


def test_bad_files_are_refused(tmp_path):
    p = tmp_path / "bad.json"
    p.write_text("{not json")
    with pytest.raises(ConfigError, match="not readable JSON"):
        store.load(p)
    p.write_text(json.dumps({"format": "other"}))
    with pytest.raises(ConfigError, match="must have format 'sslcombo-adapt'"):
        store.load(p)
    p.write_text(json.dumps({"format": "sslcombo-adapt", "version": 1,
                             "beds": {"x": {"format": "sslcombo-adapt-state", "mean": [0.2], "cov": [[1]],
                                            "robots": [0]}}}))
    with pytest.raises(ConfigError, match="bed 'x'.*mean"):
        store.load(p)
