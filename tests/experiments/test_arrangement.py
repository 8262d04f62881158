"""Shipped scenarios and the geometry of computed variants."""

import math

import pytest

from sslcombo.errors import ConfigError
from sslcombo.experiments.arrangement import check_lines_clear, geometry, place_a, with_defence
from sslcombo.experiments.figures import plot_arrangement
from sslcombo.scenario import load_scenario, parse, shipped_names


def test_shipped_experiments_match_the_paper_text():
    assert {"experiment-1", "experiment-2", "experiment-3"} <= set(shipped_names())
    e1, e2, e3 = (load_scenario(f"experiment-{i}") for i in (1, 2, 3))
    for s in (e1, e2, e3):
        assert s.field_name == "f180-2006" and s.profile == "cmrd2006" and s.speed_limit == 1.0
        assert s.vision == "realistic" and s.play == "123"
        assert [o.kind for o in s.opponents] == ["stationary-goalie"]
        assert max(s.speeds.pass_, s.speeds.redirect, s.speeds.shot) <= 4.0  # a slow kicker
        assert s.extra["paper"]["trials"] == 20
        check_lines_clear(s)
    assert math.degrees(geometry(e1).redirect_angle) == pytest.approx(90, abs=5)
    assert math.degrees(geometry(e2).redirect_angle) < 45
    assert e1.b_control == e2.b_control == "along-pass-line" and e3.b_control == "perpendicular"
    assert e3.attackers == e1.attackers and e3.opponents == e1.opponents and e3.speeds == e1.speeds


@pytest.mark.parametrize("angle", [15, 45, 60, 90, 105, 120])
def test_place_a_gives_the_angle_and_keeps_b_c(angle):
    base = load_scenario("experiment-1")
    v = place_a(base, angle)
    g = geometry(v)
    assert math.degrees(g.redirect_angle) == pytest.approx(angle, abs=0.05)
    assert g.pass_ab == pytest.approx(geometry(base).pass_ab, abs=1e-3)
    assert v.attackers["B"] == base.attackers["B"] and v.attackers["C"] == base.attackers["C"]
    assert v.extra["paper"] is None


def test_place_a_distance_and_infeasible_variants():
    base = load_scenario("experiment-1")
    assert geometry(place_a(base, 90, 2.0)).pass_ab == pytest.approx(2.0, abs=1e-3)
    with pytest.raises(ConfigError, match="overlap"):
        place_a(base, 0)  # A would stand on C
    with pytest.raises(ConfigError, match="outside the field"):
        place_a(base, 90, 5.0)
    with pytest.raises(ConfigError):
        place_a(base, -10)


def test_with_defence_puts_an_interceptor_off_the_lines():
    for n in ("experiment-1", "experiment-2"):
        v = with_defence(load_scenario(n))
        assert [o.kind for o in v.opponents] == ["active-goalie", "interceptor"]
        check_lines_clear(v)


def test_stationary_opponent_on_a_pass_line_is_rejected():
    data = {"robots": {"A": {"x": 0, "y": 0}, "B": {"x": 1, "y": 0}, "C": {"x": 1, "y": 1}},
            "opponents": [{"kind": "stationary", "x": 0.5, "y": 0.02}],
            "speeds": {"pass": 2, "redirect": 2, "shot": 3}}
    with pytest.raises(ConfigError, match="block"):
        check_lines_clear(parse(data))


def test_arrangement_plot(tmp_path):
    p = tmp_path / "a.png"
    plot_arrangement(load_scenario("experiment-2"), p)
    assert p.stat().st_size > 10_000
