"""C's finish choice: the measured table, its decision rule, and the play that uses it (no simulator)."""

import json
import math

import numpy as np
import pytest

from sslcombo.errors import ConfigError
from sslcombo.experiments.finish_table import count, trial_turn
from sslcombo.stp.finish_choice import FinishTable, c_turn_deg, choose, load_table, shipped_table

EDGES = (70.0, 90.0, 120.0, 160.0)


def table(one, rec, n=20):
    return FinishTable(EDGES, {"one-touch": list(one), "receive": list(rec)},
                       {"one-touch": [n] * 3, "receive": [n] * 3}, {"command": "test"})


def test_receive_only_where_the_trials_say_clearly_it_does_better():
    t = table(one=(6, 19, 20), rec=(19, 19, 18))
    assert choose(t, 75.0)[0] == "receive"  # 30 % against 95 %
    assert choose(t, 100.0)[0] == "one-touch"  # a tie keeps the one-touch shot
    assert choose(t, 150.0)[0] == "one-touch"
    assert choose(t, 10.0)[0] == "receive" and choose(t, 179.0)[0] == "one-touch"  # nearest bin outside
    small = FinishTable(EDGES, {"one-touch": [0, 0, 0], "receive": [1, 0, 0]}, {"one-touch": [1, 0, 0],
                        "receive": [1, 0, 0]}, {})
    assert choose(small, 75.0)[0] == "one-touch"  # one trial each says too little
    finish, why = choose(t, 75.0)
    assert why["p_receive"] > why["p_one_touch"] and json.dumps(why)
    assert choose(None, 75.0) == ("one-touch", {"c_turn_deg": 75.0, "why": "no finish table"})


def test_table_checks_and_round_trip(tmp_path):
    t = table(one=(6, 19, 20), rec=(19, 19, 18))
    assert FinishTable.from_dict(json.loads(json.dumps(t.to_dict()))) == t
    with pytest.raises(ConfigError, match="increasing"):
        FinishTable((90.0, 70.0), {}, {}, {})
    with pytest.raises(ConfigError, match="0 <= success <= trials"):
        FinishTable(EDGES, {"one-touch": [5, 0, 0], "receive": [0, 0, 0]}, {"one-touch": [4, 0, 0],
                    "receive": [0, 0, 0]}, {})
    with pytest.raises(ConfigError, match="finite"):
        t.bin_of(math.nan)
    with pytest.raises(ConfigError, match="format"):
        FinishTable.from_dict({"format": "other"})
    with pytest.raises(ConfigError, match="does not exist"):
        load_table(tmp_path / "none.json")
    (tmp_path / "bad.json").write_text("{")
    with pytest.raises(ConfigError, match="not JSON"):
        load_table(tmp_path / "bad.json")


def test_shipped_table_says_how_it_was_made():
    t = shipped_table()
    assert t is not None, "src/sslcombo/data/finish_table.json is shipped"
    assert t.made["arrangement_seed"] != 1313 and t.made["command"].startswith("sslcombo study finish-table")
    assert sum(t.trials["one-touch"]) > 0 and sum(t.trials["receive"]) > 0


def test_c_turn_and_counting_from_records():
    assert c_turn_deg((0, 0), (1, 0), (2, 0)) == pytest.approx(0.0)
    assert c_turn_deg((0, 0), (1, 0), (1, 1)) == pytest.approx(90.0)
    with pytest.raises(ConfigError, match="distinct"):
        c_turn_deg((1, 0), (1, 0), (2, 0))

    def rec(turn, cls):
        return {"cls": cls, "metrics": {"decisions": [{"branch": "123", "c_finish": {"c_turn_deg": turn}}]}}

    recs = {"one-touch": [rec(75, "success"), rec(75, "missed_redirect"), rec(130, "success")],
            "receive": [rec(76, "success"), {"cls": "error"}, {"cls": "success", "metrics": {}}]}
    k, n, missing = count(recs, EDGES)
    assert (k["one-touch"], n["one-touch"]) == ([1, 0, 1], [2, 0, 1])
    assert (k["receive"], n["receive"], missing) == ([1, 0, 0], [1, 0, 0], 1)
    assert trial_turn(rec(80.5, "success")) == 80.5 and trial_turn({}) is None
    assert np.isfinite(table(one=(0, 0, 0), rec=(0, 0, 0)).predicted("receive", 80)[1])
