"""Bad replays get a clear error: a recording with a NaN names the value (no traceback), and
``episode SCENARIO --replay FILE`` refuses the scenario it would otherwise ignore."""

from __future__ import annotations

import json

import pytest
from click.testing import CliRunner

from sslcombo import recording
from sslcombo.runner.cli import episode as episode_cmd
from sslcombo.runner.replay import check_finite, replay


def _doc_with_nan(tmp_path):
    from sslcombo.geometry.field import load_field

    doc = recording.new_recording(load_field("f180-2006"), {"seed": 1, "scenario_table": {}})
    doc["frames"] = [{"t": 0.0, "ball": {"x": 0.0, "y": 0.0}, "robots": []},
                     {"t": 0.016, "ball": {"x": float("nan"), "y": 0.0}, "robots": []}]
    path = tmp_path / "nan.json"
    path.write_text(json.dumps(doc))  # Python's json writes NaN; sslcombo's save() would refuse it
    return doc, path


def test_a_recording_with_a_nan_names_the_value(tmp_path):
    doc, path = _doc_with_nan(tmp_path)
    with pytest.raises(recording.RecordingError, match=r"frames\[1\]\.ball\.x is nan"):
        replay(path)
    res = CliRunner().invoke(episode_cmd, ["--replay", str(path)])
    assert res.exit_code != 0 and "frames[1].ball.x is nan" in res.output
    assert res.exception is None or isinstance(res.exception, SystemExit), res.exception
    doc["frames"][1]["ball"]["x"] = 0.5
    assert check_finite(doc) is doc
    doc["events"] = [{"t": 0.1, "kind": "kick", "detail": {"pos": [0.0, float("inf")]}}]
    with pytest.raises(recording.RecordingError, match=r"events\[0\]\.detail\.pos\[1\] is inf"):
        check_finite(doc)


def test_replay_refuses_a_scenario_it_would_ignore(tmp_path):
    _, path = _doc_with_nan(tmp_path)
    for extra in (["experiment-1"], ["--seed", "3"], ["--out", str(tmp_path / "x.json")]):
        res = CliRunner().invoke(episode_cmd, [*extra, "--replay", str(path)])
        assert res.exit_code == 2, res.output  # a usage error, before anything runs
        assert "--replay re-runs the recording's own scenario" in res.output
        assert (extra[0] if extra[0] != "experiment-1" else "SCENARIO 'experiment-1'") in res.output
