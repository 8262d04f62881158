"""The random-arrangement generator's constraints, and a tiny arrangements study end to end."""

import json
import math

import numpy as np
import pytest
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st

from sslcombo.errors import ConfigError
from sslcombo.experiments.arrangement import check_lines_clear, geometry
from sslcombo.experiments.random_arrangement import (ANGLE_RANGE, C_TURN_RANGE, FIELD_MARGIN, FIELDS, LEG_RANGE,
                                                     SHOT_BEARING_DEG, SHOT_RANGE, draw_arrangement,
                                                     random_arrangements)
from sslcombo.profiles import load_robot_profile
from sslcombo.scenario import load_scenario

EPS = 1e-3  # positions are rounded to 0.1 mm


@settings(max_examples=25, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32 - 1), field=st.sampled_from(FIELDS))
def test_every_drawn_arrangement_keeps_the_constraints(seed, field):
    s = draw_arrangement(np.random.default_rng(seed), field, "x")
    g = geometry(s)
    fld = s.field
    r = load_robot_profile(s.profile).radius
    assert s.field_name == field and s.play == "123" and s.positioning == "fixed"
    assert ANGLE_RANGE[0] - 0.05 <= math.degrees(g.redirect_angle) <= ANGLE_RANGE[1] + 0.05
    assert LEG_RANGE[0] - EPS <= g.pass_ab <= LEG_RANGE[1] + EPS and LEG_RANGE[0] - EPS <= g.pass_bc <= LEG_RANGE[1] + EPS
    assert SHOT_RANGE[0] - EPS <= g.shot <= SHOT_RANGE[1] + EPS
    assert C_TURN_RANGE[0] - 0.05 <= math.degrees(g.c_turn) <= C_TURN_RANGE[1] + 0.05
    c = np.array([s.attackers["C"].x, s.attackers["C"].y])
    bearing = math.degrees(math.atan2(fld.their_goal[1] - c[1], fld.their_goal[0] - c[0]))
    assert abs(bearing) <= SHOT_BEARING_DEG + 0.05
    for k in "ABC":
        p = np.array([s.attackers[k].x, s.attackers[k].y])
        assert fld.in_field(p, FIELD_MARGIN - EPS), k
        assert not fld.in_defense_area(p, True, r - EPS) and not fld.in_defense_area(p, False, r - EPS), k
    (keeper,) = s.opponents
    assert keeper.kind == "stationary-goalie" and keeper.start.y == 0.0
    check_lines_clear(s, every_line=True)  # nobody on a pass line or C's shot line, the keeper included


def test_the_generator_is_seeded_and_shares_nothing_with_the_shipped_arrangements():
    a = random_arrangements(np.random.default_rng(7), 6)
    b = random_arrangements(np.random.default_rng(7), 6)
    assert [s.to_dict() for s in a] == [s.to_dict() for s in b]
    assert [s.field_name for s in a] == list(FIELDS) * 3 and len({s.name for s in a}) == 6
    assert a[0].attackers != random_arrangements(np.random.default_rng(8), 1)[0].attackers
    shipped = [load_scenario(f"experiment-{i}") for i in (1, 2, 3)]
    spots = {(p.x, p.y) for e in shipped for p in e.attackers.values()}
    for s in a:
        assert s.field_name not in {e.field_name for e in shipped}
        assert not spots & {(p.x, p.y) for p in s.attackers.values()}
        assert s.extra["paper"] is None and "figure" not in s.extra
        assert s.seed == shipped[2].seed  # one set of plants for every arrangement (calibrated once per field)
    with pytest.raises(ConfigError, match="Generator"):
        random_arrangements(7, 2)
    with pytest.raises(ConfigError, match="integer >= 1"):
        random_arrangements(np.random.default_rng(0), 0)
    with pytest.raises(ConfigError, match="f180-2006"):
        draw_arrangement(np.random.default_rng(0), "f180-2006")


def test_check_lines_clear_every_line_catches_the_shot_line_and_the_keeper():
    s = draw_arrangement(np.random.default_rng(3), "div-b", "x")
    c = s.attackers["C"]
    g = s.field.their_goal
    mid = type(c)(round((c.x + g[0]) / 2, 4), round((c.y + g[1]) / 2, 4), None)
    on_shot = s.with_(attackers={**s.attackers, "B": mid})
    check_lines_clear(on_shot)  # the default check leaves C's shot line to the opponents
    with pytest.raises(ConfigError, match="C->goal"):
        check_lines_clear(on_shot, every_line=True)
    a, b = s.attackers["A"], s.attackers["B"]
    keeper = type(s.opponents[0])("stationary-goalie", type(c)(round((a.x + b.x) / 2, 4), round((a.y + b.y) / 2, 4)))
    on_pass = s.with_(opponents=(keeper,))
    check_lines_clear(on_pass)
    with pytest.raises(ConfigError, match="stationary-goalie.*A->B"):
        check_lines_clear(on_pass, every_line=True)


def test_a_tiny_arrangements_study_end_to_end(tmp_path):
    from sslcombo.experiments.arrangements_study import arrangements_study
    from sslcombo.experiments.batch import RunOptions

    lines = []
    opts = RunOptions(trials=1, workers=2, record=0, progress=False, plant="varied", plants=1)
    doc = arrangements_study(tmp_path, opts, arrangements=1, arrangement_seed=5, echo=lines.append)
    assert lines == []  # nothing to calibrate without --calibration auto
    assert [(e["arrangement"], e["b_control"]) for e in doc["experiments"]] == \
        [("arr-000-div-a", "perpendicular"), ("arr-000-div-a", "along-pass-line")]
    for e in doc["experiments"]:
        assert e["errors"] == 0 and e["measured"]["trials"] == 1 and e["config"]["field"] == "div-a"
        assert e["config"]["b_control"] == e["b_control"] and e["geometry"]["field"] == "div-a"
    for key in ("command", "code", "sslcombo", "arrangement_seed", "scenario_seed", "versions"):
        assert doc[key] is not None, key
    summ = doc["summary"]["perpendicular"]
    assert summ["all"]["trials"] == 1 and summ["all"]["ci95"][0] <= summ["all"]["rate"] <= summ["all"]["ci95"][1]
    assert sum(b["trials"] for b in summ["bins"]["redirect_angle_deg"]) == 1
    assert summ["fields"]["div-b"]["trials"] == 0 and summ["worst"][0]["arrangement"] == "arr-000-div-a"
    (plant,) = summ["plants"]  # the one drawn plant, named by what the simulator drew
    assert plant["trials"] == 1 and plant["plant"].startswith("plant 0 (spin ") and doc["plant"] == "varied"
    d = tmp_path / "study"
    assert json.loads((d / "arrangements.json").read_text())["summary"] == json.loads(json.dumps(doc["summary"]))
    md = (d / "arrangements.md").read_text()
    assert "| all |" in md and "Worst arrangements with B perpendicular" in md and doc["code"] in md
    assert "| plant 0 (spin " in md
    assert (d / "arrangements.png").stat().st_size > 10_000
    again = arrangements_study(tmp_path, opts, arrangements=1, arrangement_seed=5,
                               echo=lines.append)  # resumed from the journals: no new trial
    assert again["summary"] == doc["summary"]


def test_a_tiny_finish_table_study_counts_each_finish_at_the_plays_turn(tmp_path):
    from sslcombo.experiments.batch import RunOptions
    from sslcombo.experiments.finish_table import finish_table_study
    from sslcombo.stp.finish_choice import load_table

    opts = RunOptions(trials=1, workers=1, record=0, progress=False)
    with pytest.raises(ConfigError, match="arrangements study's own"):
        finish_table_study(tmp_path, opts, arrangements=1, arrangement_seed=1313)
    table = finish_table_study(tmp_path, opts, arrangements=1, arrangement_seed=5, command="sslcombo study x")
    assert load_table(tmp_path / "study" / "finish_table.json") == table
    assert [sum(table.trials[f]) for f in ("one-touch", "receive")] == [1, 1]
    assert table.trials["one-touch"] == table.trials["receive"]  # the same arrangement, the same turn bin
    assert table.made["arrangement_seed"] == 5 and table.made["trials_without_turn"] == 0 and table.made["code"]
    assert "| C's turn |" in (tmp_path / "study" / "finish_table.md").read_text()
