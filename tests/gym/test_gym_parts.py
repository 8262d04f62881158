"""The gym environments' parts: the drawn layouts respect their ranges and the field, and the
redirect's judge measures the crossing of C's line against C's reach."""

import math

import numpy as np
import pytest

from sslcombo.errors import ConfigError
from sslcombo.geometry.field import load_field
from sslcombo.gym.judge import Crossing, reach
from sslcombo.gym.layout import LayoutRanges, draw_123, draw_redirect
from sslcombo.profiles import load_robot_profile


def _angle_at_b(lay) -> float:
    a, b, c = (np.array(p) for p in (lay.a, lay.b, lay.c))
    u, v = a - b, c - b
    return math.degrees(math.acos(float(u @ v) / float(np.hypot(*u) * np.hypot(*v))))


@pytest.mark.parametrize("field", ["f180-2006", "div-b", "div-a"])
def test_layouts_keep_their_ranges_and_the_field(field):
    fld = load_field(field)
    rng = np.random.default_rng(1)
    r = LayoutRanges()
    for draw in (draw_redirect, draw_123):
        for _ in range(50):
            lay = draw(fld, rng, r)
            assert r.angle_deg[0] - 1e-9 <= _angle_at_b(lay) <= r.angle_deg[1] + 1e-9
            assert abs(_angle_at_b(lay) - lay.angle_deg) < 1e-6
            a, b, c = (np.array(p) for p in (lay.a, lay.b, lay.c))
            assert r.pass_ab[0] - 1e-9 <= np.hypot(*(a - b)) <= r.pass_ab[1] + 1e-9
            assert r.pass_bc[0] - 1e-9 <= np.hypot(*(c - b)) <= r.pass_bc[1] + 1e-9
            for p in (a, b, c):
                assert fld.in_field(p, margin=r.margin) and not fld.in_defense_area(p, True)
            if draw is draw_123:
                assert fld.half_length - 2.0 <= c[0] <= fld.half_length - 0.5


def test_layout_ranges_are_checked():
    with pytest.raises(ConfigError, match="angle_deg"):
        LayoutRanges(angle_deg=(30.0, 200.0))
    with pytest.raises(ConfigError, match="pass_ab"):
        LayoutRanges(pass_ab=(2.0, 1.0))
    with pytest.raises(ConfigError, match="no layout"):
        draw_redirect(load_field("f180-2006"), np.random.default_rng(0), LayoutRanges(pass_ab=(9.0, 9.5)))


def test_reach_grows_with_the_flight_from_half_the_face():
    prof = load_robot_profile("cmrd2006").limited(1.0)
    half_face = math.sqrt(0.09 ** 2 - 0.08 ** 2)
    assert reach(prof, 0.05) == pytest.approx(half_face)
    assert reach(prof, 0.35) == pytest.approx(half_face + 0.5 * 2.0 * 0.25 ** 2)
    assert reach(prof, 1.1) == pytest.approx(half_face + 1.0 * 1.0 - 0.5 * 1.0 * 0.5)  # at the speed limit


@pytest.mark.parametrize("lateral, inside", [(0.05, True), (0.3, False)])
def test_a_crossing_is_judged_by_its_offset_from_c_against_the_reach(lateral, inside):
    prof = load_robot_profile("cmrd2006").limited(1.0)
    cr = Crossing(0.0, np.array([0.0, 0.0]), prof)
    contact = np.array([1.0, 0.0])
    result = None
    for k in range(40):  # the ball at 2.5 m/s along x, `lateral` off the line to C
        t = 0.01 * (k + 1)
        result = cr.observe(t, np.array([2.5 * t, lateral]), contact)
        if result is not None:
            break
    assert result is inside
    assert cr.offset == pytest.approx(lateral)
    assert 0.39 < t < 0.42  # judged when the ball crossed x = 1 m


def test_a_touch_of_c_is_judged_at_once():
    prof = load_robot_profile("cmrd2006").limited(1.0)
    cr = Crossing(0.0, np.array([0.0, 0.0]), prof)
    assert cr.observe(0.1, np.array([0.5, 0.0]), np.array([1.0, 0.0])) is None
    assert cr.observe(0.2, np.array([0.8, 0.12]), np.array([1.0, 0.0]), touched=True) is False


def test_an_evaluation_counts_trial_for_trial_and_writes_its_record(tmp_path):
    import json

    from sslcombo.gym.evaluate import evaluate, write

    e = evaluate("redirect", "still", episodes=2, seed=3, plant="exact")
    assert e["success"] == 0 and e["ci95"][0] == 0.0 and sum(e["outcomes"].values()) == 2
    assert [r["seed"] for r in e["episodes_detail"]] == [3, 4]
    doc = json.loads(write([e], tmp_path / "ev.json").read_text())
    assert doc["format"] == "sslcombo-gym-evaluation" and len(doc["code"]) == 16 and doc["entries"][0]["policy"] == "still"
    # the figure and the trial-for-trial pairs read that file (and a training's monitor file)
    from sslcombo.gym.figure import paired, plot, read_monitor

    won = dict(e, policy="m.zip", episodes_detail=[dict(r, success=r["seed"] == 4) for r in e["episodes_detail"]])
    assert paired(won, e) == {"episodes": 2, "only_a": 1, "only_b": 0, "both": 0}
    mon = tmp_path / "m.0.monitor.csv"
    mon.write_text('#{"t_start": 0}\nr,l,t,is_success\n1.4,200,1.0,True\n0.1,300,2.0,False\n')
    assert read_monitor(mon) == ([200, 500], [1.0, 0.0])
    assert plot([tmp_path / "ev.json"], tmp_path / "f.png", monitors=[mon]).stat().st_size > 1000
    with pytest.raises(ConfigError, match="unknown environment 'nope'"):
        evaluate("nope", "still", episodes=1, seed=0)
    with pytest.raises(ConfigError, match="unknown policy 'clever'"):
        evaluate("redirect", "clever", episodes=1, seed=0, plant="exact")


def test_training_without_the_train_extra_says_how_to_get_it(monkeypatch, tmp_path):
    import sys

    from sslcombo.gym.train import train

    monkeypatch.setitem(sys.modules, "stable_baselines3", None)  # as if not installed
    with pytest.raises(ConfigError, match=r"sslcombo\[train\]"):
        train("sslcombo/Redirect-v0", tmp_path / "m.zip", steps=10)
    with pytest.raises(ConfigError, match="must end in .zip"):
        train("sslcombo/Redirect-v0", tmp_path / "m.pt", steps=10)
