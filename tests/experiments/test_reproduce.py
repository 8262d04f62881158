"""A small reproduction through the real episode runner: the JSON, the classification, and that
results do not depend on the number of workers, the backend, or an interruption."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from sslcombo.cli import main
from sslcombo.experiments.backends import DaskBackend
from sslcombo.experiments.batch import RunOptions, run_dir
from sslcombo.experiments.montecarlo import JOURNAL_NAME, run_trials
from sslcombo.experiments.table1 import EXPERIMENTS, reproduce
from sslcombo.runner.outcome import FAILURE_CLASSES
from sslcombo.scenario import load_scenario

TRIALS = 4


def _strip(records):
    """Trial records without what legitimately differs between runs (wall time, file names)."""
    return [{k: v for k, v in r.items() if k not in ("wall", "recording")} for r in records]


def _journal_records(path: Path):
    lines = path.read_text().splitlines()[1:]
    return sorted((json.loads(x) for x in lines), key=lambda r: r["trial"])


@pytest.fixture(scope="module")
def straight(tmp_path_factory):
    """The reproduction (our AI, on the exact plant: the scenarios' own test bed), straight through, on 2 workers."""
    out = tmp_path_factory.mktemp("straight")
    doc = reproduce(out, RunOptions(trials=TRIALS, workers=2, record=1, progress=False, plant="exact", ai="ours"),
                    command="pytest")
    return out, doc


def test_table1_json_schema(straight):
    out, doc = straight
    on_disk = json.loads((out / "table1.json").read_text())
    assert on_disk == doc
    for key in ("sslcombo", "command", "date", "workers", "experiments", "systems", "plant"):
        assert key in doc
    assert doc["workers"] == 2 and doc["plant"] == "exact" and list(doc["systems"]) == ["ours"]
    assert doc["systems"]["ours"] == doc["experiments"]
    assert [e["name"] for e in doc["experiments"]] == list(EXPERIMENTS)
    paper = {"experiment-1": (4, 20), "experiment-2": (12, 20), "experiment-3": (18, 20)}
    for e in doc["experiments"]:
        assert (e["paper"]["success"], e["paper"]["trials"]) == paper[e["name"]]
        assert e["paper"]["rate"] == pytest.approx(paper[e["name"]][0] / 20)
        m = e["measured"]
        assert m["trials"] == TRIALS and 0 <= m["success"] <= TRIALS
        assert m["rate"] == pytest.approx(m["success"] / TRIALS)
        lo, hi = m["ci95"]
        assert 0 <= lo <= m["rate"] <= hi <= 1
        assert set(FAILURE_CLASSES) <= set(e["failures"])
        assert e["scenario"].endswith(f"{e['name']}.toml")
        assert e["seed"] == load_scenario(e["name"]).seed
        assert e["complete"] is True
    md = (out / "table1.md").read_text()
    assert md.count("| experiment-") == 3
    pngs = sorted(p.name for p in out.glob("experiment-*-trajectories.png"))
    assert pngs == [f"{n}-trajectories.png" for n in EXPERIMENTS]


def test_table1_has_both_systems_on_the_varied_plant(tmp_path):
    doc = reproduce(tmp_path, RunOptions(trials=1, workers=1, record=0, progress=False), command="pytest")
    assert doc["plant"] == "varied" and list(doc["systems"]) == ["paper-2006", "ours"]
    assert [e["name"] for e in doc["systems"]["paper-2006"]] == [f"{n}@varied,ai=paper-2006" for n in EXPERIMENTS]
    assert [e["name"] for e in doc["systems"]["ours"]] == [f"{n}@varied" for n in EXPERIMENTS]
    for system, entries in doc["systems"].items():
        for e in entries:
            assert e["system"] == system == e["config"]["ai"] and e["config"]["plant"] == "varied"
            assert "pass_criteria" in e
    assert len(doc["experiments"]) == 6
    md = (tmp_path / "table1.md").read_text()
    assert "paper-2006" in md and md.count("| experiment-") == 6


def test_every_trial_is_classified(straight):
    out, doc = straight
    for e in doc["experiments"]:
        assert e["errors"] == 0, e.get("error_examples")
        assert e["measured"]["success"] + sum(e["failures"].values()) == TRIALS
        assert set(e["failures"]) == set(FAILURE_CLASSES)  # nothing "unclassified"
        recs = _journal_records(out / e["journal"])
        assert len(recs) == TRIALS
        for r in recs:
            assert r["cls"] in ("success", *FAILURE_CLASSES)
            assert (r["cls"] == "success") == (r["outcome"] == "goal" and r["failure"] is None
                                               and r["metrics"].get("scorer") == "C")
            assert r["play"] == "123"


def test_one_worker_gives_the_same_trials(straight, tmp_path):
    out, _ = straight
    s = load_scenario("experiment-1")
    one = run_trials(s, tmp_path / "one", trials=TRIALS, workers=1)
    assert _strip(one.records) == _strip(_journal_records(run_dir(out, s) / JOURNAL_NAME))


def test_interrupted_then_resumed_equals_straight(straight, tmp_path):
    out, _ = straight
    s = load_scenario("experiment-2")
    part = run_trials(s, tmp_path / "r", trials=TRIALS, workers=2, stop_after=2)
    assert not part.complete and 2 <= len(part.records) < TRIALS
    rest = run_trials(s, tmp_path / "r", trials=TRIALS, workers=2)
    assert rest.complete and rest.resumed == len(part.records)
    assert _strip(rest.records) == _strip(_journal_records(run_dir(out, s) / JOURNAL_NAME))
    assert len((tmp_path / "r" / JOURNAL_NAME).read_text().splitlines()) == 1 + TRIALS  # nothing repeated


def test_killed_run_resumes(straight, tmp_path):
    """Kill a real `sslcombo run` with SIGKILL midway, then run the same command again."""
    out, _ = straight
    n = 3 * TRIALS
    cmd = [sys.executable, "-m", "sslcombo.cli", "run", "experiment-3", "--trials", str(n), "--workers", "1",
           "--record", "0", "--no-progress", "--out", str(tmp_path)]
    journal = tmp_path / "runs" / "experiment-3" / JOURNAL_NAME
    log = tmp_path / "killed.log"
    with log.open("wb") as fh:
        proc = subprocess.Popen(cmd, stdout=fh, stderr=subprocess.STDOUT, start_new_session=True)
        seen = 0
        try:
            deadline = time.monotonic() + 120
            while time.monotonic() < deadline and proc.poll() is None:
                seen = len(journal.read_text().splitlines()) - 1 if journal.exists() else 0
                if seen >= 2:
                    break
                time.sleep(0.02)
            if proc.poll() is None:
                os.killpg(proc.pid, signal.SIGKILL)
        finally:
            proc.wait(timeout=30)
    done_at_kill = len(journal.read_text().splitlines()) - 1 if journal.exists() else 0
    why = f"seen {seen}, exit {proc.returncode}, output: {log.read_text()[-2000:]}"
    assert 2 <= done_at_kill < n, f"the run was not interrupted midway ({why})"
    res = CliRunner().invoke(main, cmd[3:])
    assert res.exit_code == 0, res.output
    recs = _journal_records(journal)
    assert [r["trial"] for r in recs] == list(range(n))  # nothing lost, nothing repeated
    ref = _journal_records(run_dir(out, load_scenario("experiment-3")) / JOURNAL_NAME)
    assert _strip(recs[:TRIALS]) == _strip(ref)  # trial i does not depend on N either
    doc = json.loads((tmp_path / "result.json").read_text())
    assert doc["experiments"][0]["measured"]["trials"] == n


def test_dask_local_cluster_gives_the_same_trials(straight, tmp_path):
    out, _ = straight
    s = load_scenario("experiment-1")
    be = DaskBackend(workers=2)
    try:
        ts = run_trials(s, tmp_path / "dask", trials=TRIALS, backend=be)
    finally:
        be.close()
    assert ts.backend == "dask" and ts.workers == 2
    assert _strip(ts.records) == _strip(_journal_records(run_dir(out, s) / JOURNAL_NAME))


def test_run_command_writes_the_same_json(straight):
    out, doc = straight
    # same out dir: the journal of experiment-1 is reused, so no trial runs again
    res = CliRunner().invoke(main, ["run", "experiment-1", "--trials", str(TRIALS), "--out", str(out),
                                    "--no-progress", "--record", "0"])
    assert res.exit_code == 0, res.output
    run_doc = json.loads((out / "result.json").read_text())
    (e,) = run_doc["experiments"]
    ref = next(x for x in doc["experiments"] if x["name"] == "experiment-1")
    for key in ("name", "paper", "measured", "failures", "scenario", "seed"):
        assert e[key] == ref[key]


def test_recordings_are_backfilled_without_new_trials(straight):
    out, _ = straight
    s = load_scenario("experiment-2")
    journal = run_dir(out, s) / JOURNAL_NAME
    before = journal.read_text()
    ts = run_trials(s, run_dir(out, s), trials=TRIALS, workers=1, record=2)  # trial 1 had no recording
    assert [p.name for p in ts.recordings()] == ["trial-00000.json.gz", "trial-00001.json.gz"]
    assert [r["trial"] for r, _ in ts.recorded()] == [0, 1]
    assert journal.read_text() == before  # re-run only to record: the journal is unchanged


def test_fresh_run_drops_old_recordings(tmp_path):
    s = load_scenario("experiment-1")
    stale = tmp_path / "recordings" / "trial-00000.json.gz"
    stale.parent.mkdir(parents=True)
    stale.write_bytes(b"left by an earlier journal")
    ts = run_trials(s, tmp_path, trials=1, workers=1, record=0)
    assert not stale.exists() and ts.recordings() == []
