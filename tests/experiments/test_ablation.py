"""The ablation study on a small plan: its rows, the n/a cells, the gains, the files."""

from __future__ import annotations

import json

import pytest

from sslcombo.experiments.ablation import ROWS, SELECTION_ONLY, ablation, random_arrangements
from sslcombo.experiments.arrangement import geometry
from sslcombo.experiments.batch import RunOptions


def test_the_rows_are_the_base_each_improvement_calibration_and_ours():
    labels = [r[0] for r in ROWS]
    assert labels[0] == "paper-2006" and labels[-1] == "ours" and "+ calibration" in labels
    assert "+ redirect-compensation" in labels and "+ response-model" in labels


def test_random_arrangements_are_seeded_and_block_as_shot():
    a, b = random_arrangements(3), random_arrangements(3)
    assert [s.to_dict() for s in a] == [s.to_dict() for s in b]
    for s in a:
        assert s.play == "auto" and [o.kind for o in s.opponents] == ["stationary-goalie", "interceptor", "stationary"]
        assert 20 <= round(geometry(s).redirect_angle * 57.2958) <= 110


def test_a_small_ablation_writes_its_table(tmp_path):
    rows = (ROWS[0], ("+ redirect-compensation", "paper-2006+redirect-compensation", ""),
            ("+ ball-aware-pass-test", "paper-2006+ball-aware-pass-test", ""))
    doc = ablation(tmp_path, RunOptions(trials=1, workers=1, record=0, progress=False, plant="exact"),
                   rows=rows, arrangements=1)
    assert json.loads((tmp_path / "study" / "ablation.json").read_text()) == doc
    base, comp, aware = doc["rows"]
    assert base["cells"]["experiment-1"]["gain_points"] == 0.0
    assert comp["cells"]["experiment-2"]["measured"]["trials"] == 1
    assert comp["cells"]["experiment-2"]["gain_points"] == pytest.approx(
        100 * (comp["cells"]["experiment-2"]["measured"]["rate"] - base["cells"]["experiment-2"]["measured"]["rate"]))
    assert SELECTION_ONLY[0] == "ball-aware-pass-test" and "skipped" in aware["cells"]["experiment-1"]
    assert aware["cells"]["random"]["measured"]["trials"] == 1
    md = (tmp_path / "study" / "ablation.md").read_text()
    assert md.count("| + ") == 2 and "n/a" in md
