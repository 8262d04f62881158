"""The studies beyond the paper, on a handful of trials through the real episode runner."""

import json

from sslcombo.experiments.batch import RunOptions
from sslcombo.experiments.studies import PLAYS, angle_sweep, opponents


def test_angle_sweep_reports_infeasible_points_and_plots(tmp_path):
    doc = angle_sweep(tmp_path, RunOptions(trials=1, workers=2, record=0, progress=False), angles=(0, 90))
    pts = {(p["b_control"], p["x"]): p for p in doc["points"]}
    assert set(pts) == {(m, a) for m in ("perpendicular", "along-pass-line") for a in (0, 90)}
    for m in ("perpendicular", "along-pass-line"):
        assert pts[(m, 0)]["rate"] is None and "overlap" in pts[(m, 0)]["infeasible"]
        p = pts[(m, 90)]
        assert p["trials"] == 1 and abs(p["geometry"]["redirect_angle_deg"] - 90) < 0.1
    assert (tmp_path / "study" / "angle.png").stat().st_size > 10_000
    assert json.loads((tmp_path / "study" / "angle.json").read_text())["points"] == doc["points"]


def test_opponents_study_forces_each_play(tmp_path):
    doc = opponents(tmp_path, RunOptions(trials=1, workers=2, record=0, progress=False))
    assert len(doc["experiments"]) == 3 * 2 * len(PLAYS)
    for e in doc["experiments"]:
        assert e["config"]["play"] == e["play"]
        kinds = [o["kind"] for o in e["config"]["opponents"]]
        assert kinds[0] == "active-goalie" and kinds[1:] == (["interceptor"] if "interceptor" in e["defence"] else [])
        assert e["errors"] == 0 and e["measured"]["trials"] == 1
        journal = tmp_path / e["journal"]
        (rec,) = [json.loads(x) for x in journal.read_text().splitlines()[1:]]
        assert rec["play"] == e["play"]  # the forced play is the one that ran
    assert (tmp_path / "study" / "opponents.md").read_text().count("| experiment-") == 6
    assert (tmp_path / "study" / "opponents.png").exists()


def test_engines_study_runs_each_test_bed_on_its_own_plants(tmp_path):
    from sslcombo.experiments.engines_study import engines

    beds = (("mujoco exact", "exact", "mujoco"), ("mujoco varied", "varied", "mujoco"))
    doc = engines(tmp_path, RunOptions(trials=4, workers=2, record=0, progress=False, plants=2), beds=beds)
    assert len(doc["experiments"]) == 3 * 2
    by = {(e["experiment"], e["test_bed"]): e for e in doc["experiments"]}
    for (n, bed), e in by.items():
        assert e["errors"] == 0 and e["measured"]["trials"] == 4
        assert e["config"]["plant"] == ("varied" if "varied" in bed else "exact")
        recs = [json.loads(x) for x in (tmp_path / e["journal"]).read_text().splitlines()[1:]]
        if "varied" in bed:
            # trial i on plant i % 2: two plants, each with its own seed, recorded with every trial
            assert sorted({(r["plant_index"], r["plant_seed"]) for r in recs})[0][0] == 0
            assert len({r["plant_seed"] for r in recs}) == 2
            assert all(r["metrics"]["plant"]["seed"] == r["plant_seed"] for r in recs)
        else:
            assert all("plant_seed" not in r and r["metrics"]["plant"]["profile"] == "exact" for r in recs)
        if e["redirect_error_abs_deg"] is not None:
            assert e["redirect_error_abs_deg"]["median"] >= 0
    md = (tmp_path / "study" / "engines.md").read_text()
    assert md.count("| experiment-") == 3 and "mujoco varied" in md
