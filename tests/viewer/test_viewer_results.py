"""The results browser over a folder laid out as ``sslcombo.experiments`` writes it."""

from __future__ import annotations

import asyncio
import json
import subprocess
import sys

import pytest
from websockets.asyncio.client import connect

from sslcombo import recording
from sslcombo.scenario import load_scenario
from sslcombo.viewer.results import ResultsFolder, scenario_from_dict
from sslcombo.viewer.server import ViewerServer

pytestmark = pytest.mark.timeout(60)


def make_results(root, sim_doc, *, broken=False):
    """<root>/runs/<scenario>/trials.jsonl + recordings/, as sslcombo.experiments.montecarlo writes them."""
    sc = load_scenario("experiment-1").with_(timeout=1.0)  # re-runs stay short
    run = root / "runs" / sc.name
    (run / "recordings").mkdir(parents=True)
    recording.save(sim_doc, run / "recordings" / "trial-00000.json.gz")
    header = {"type": "header", "format": "sslcombo-trials", "version": 1, "fingerprint": "x",
              "scenario": sc.to_dict(), "sslcombo": "0.1.0"}
    records = [{"trial": 0, "seed": 11, "outcome": "goal", "failure": None, "cls": "success",
                "recording": "trial-00000.json.gz"},
               {"trial": 1, "seed": 12, "outcome": "intercepted", "failure": "intercepted", "cls": "intercepted"},
               {"trial": 2, "seed": 13, "outcome": "goal", "failure": None, "cls": "success"},
               {"trial": 3, "seed": 14, "outcome": "out_of_field", "failure": "wide", "cls": "wide",
                "recording": "../../../etc/passwd"}]
    lines = [json.dumps(header)] + [json.dumps(r) for r in records]
    (run / "trials.jsonl").write_text("\n".join(lines) + "\n{\"trial\": 4, \"se")  # torn last line
    (root / "results.json").write_text(json.dumps({"format": "sslcombo-results", "experiments": []}))
    if broken:
        (root / "episode-7.json").write_text('{"format": "sslcombo-recording", "version": 3}')
    recording.save(sim_doc, root / "episode-5.json")
    return sc


def test_lists_trials_by_outcome_and_opens_recorded_ones(tmp_path, sim_doc):
    sc = make_results(tmp_path, sim_doc, broken=True)
    folder = ResultsFolder(tmp_path)
    listing = folder.listing()
    outcomes = [t["outcome"] for t in listing["trials"]]
    assert outcomes == sorted(outcomes, key=lambda o: (o != "success", o))
    ids = {t["id"]: t for t in listing["trials"]}
    run = f"runs/{sc.name}"
    assert ids[f"{run}/0"]["recorded"] and not ids[f"{run}/1"]["recorded"]
    assert not ids[f"{run}/3"]["recorded"]  # a recording name with a path is not followed
    assert "file:episode-5.json" in ids and "file:results.json" not in ids
    assert any("version 3 is not supported" in p for p in listing["problems"])
    assert any("unreadable lines" in p for p in listing["problems"])  # the torn last line
    tl = folder.open(f"{run}/0")
    assert len(tl) == len(sim_doc["frames"]) and tl.geometry.name == "f180-2006"
    assert folder.open("file:episode-5.json").frame(3) == sim_doc["frames"][3]


def test_scenario_round_trip_from_the_journal():
    sc = load_scenario("experiment-2")
    back = scenario_from_dict(json.loads(json.dumps(sc.to_dict())))
    assert back.to_dict() == sc.to_dict()


def test_page_opens_a_trial_by_id_only(tmp_path, sim_doc):
    sc = make_results(tmp_path, sim_doc)

    async def go():
        srv = ViewerServer(results=ResultsFolder(tmp_path))
        await srv.start()
        try:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                async def until(kind):
                    for _ in range(200):
                        m = json.loads(await ws.recv())
                        if m["type"] == kind:
                            return m
                    raise AssertionError(kind)

                listing = await until("trials")
                assert len(listing["trials"]) == 5
                await ws.send(json.dumps({"type": "seek", "index": 3}))
                assert "pick a trial" in (await until("error"))["message"]
                await ws.send(json.dumps({"type": "open_trial", "id": "/etc/passwd"}))
                assert "unknown trial" in (await until("error"))["message"]
                await ws.send(json.dumps({"type": "open_trial", "id": f"runs/{sc.name}/0"}))
                src = await until("source")
                assert src["kind"] == "trial" and "#0" in src["name"]
                fr = await until("frame")
                assert len(fr["robots"]) == 5
        finally:
            await srv.close()

    asyncio.run(asyncio.wait_for(go(), 30))


def test_cli_prints_the_address_and_serves(recording_file):
    proc = subprocess.Popen([sys.executable, "-m", "sslcombo.cli", "view", str(recording_file)],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True)
    try:
        line = proc.stdout.readline()
        assert line.startswith("sslcombo viewer: http://127.0.0.1:"), line
        url = line.split()[2]
        import urllib.request

        with urllib.request.urlopen(url, timeout=10) as r:
            assert r.status == 200 and b"<canvas" in r.read()
    finally:
        proc.terminate()
        proc.wait(10)
    assert proc.returncode == 0  # SIGTERM stops it cleanly


def test_cli_refuses_two_sources_and_missing_files(recording_file, tmp_path):
    from click.testing import CliRunner

    from sslcombo.cli import main

    r = CliRunner().invoke(main, ["view", str(recording_file), "--live-scenario", "experiment-1"])
    assert r.exit_code == 2 and "exactly one source" in r.output
    r = CliRunner().invoke(main, ["view"])
    assert r.exit_code == 2 and "exactly one source" in r.output
    r = CliRunner().invoke(main, ["view", str(tmp_path / "nope.json")])
    assert r.exit_code == 2 and "does not exist" in r.output
    r = CliRunner().invoke(main, ["view", "--live-scenario", str(tmp_path / "nope.toml")])
    assert r.exit_code == 1 and "does not exist" in r.output


def test_trial_without_recording_is_re_run_with_its_seed(tmp_path, sim_doc):
    """No recording saved: the scenario from the journal and the trial's seed run again, deterministically."""
    from sslcombo.runner.episode import run_episode

    sc = make_results(tmp_path, sim_doc)
    folder = ResultsFolder(tmp_path)
    tid = f"runs/{sc.name}/1"
    assert "re-running" in folder.opening_text(tid)
    tl = folder.open(tid)
    direct = run_episode(sc, 12, record=True)
    assert len(tl) == len(direct.recording["frames"])
    assert tl.frame(len(tl) - 1) == direct.recording["frames"][-1]
    if direct.outcome != "intercepted":  # the journal (made up here) says intercepted
        assert "the journal says 'intercepted'" in tl.meta["warning"]
