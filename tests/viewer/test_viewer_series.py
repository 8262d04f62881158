"""What the viewer plots, marks and compares: series and markers of a real episode, the
comparison of a run's trials, the trial list in number order, a page opening paused on the
first frame, and icons that do not depend on the fonts installed."""

from __future__ import annotations

import asyncio
import json
import math
from pathlib import Path

import pytest
from websockets.asyncio.client import connect

from sslcombo import recording
from sslcombo.scenario import load_scenario
from sslcombo.viewer.compare import compare_message, failure_point, heat
from sslcombo.viewer.results import ResultsFolder, trial_order
from sslcombo.viewer.series import roles_of, series_message
from sslcombo.viewer.server import ViewerServer
from sslcombo.viewer.sources import RecordingSource, recording_timeline

pytestmark = pytest.mark.timeout(60)
STATIC = Path(__file__).resolve().parents[2] / "src" / "sslcombo" / "viewer" / "static"


def test_series_and_markers_of_a_real_episode(episode_doc):
    tl = recording_timeline(episode_doc, "episode")
    s = series_message(tl, 0.08)
    assert s["roles"] == {"blue:0": "A", "blue:1": "B", "blue:2": "C"} == roles_of(episode_doc["meta"])
    assert s["index"] == list(range(len(episode_doc["frames"])))  # short: every frame
    kicks = [(m["label"], m["index"]) for m in s["markers"] if m["kind"] == "kick"]
    assert [k[0] for k in kicks][:2] == ["kick A", "kick B"]
    assert [m["t"] for m in s["markers"]] == sorted(m["t"] for m in s["markers"])
    phases = [m["label"] for m in s["markers"] if m["kind"] == "phase"]
    assert "123 / pass" in phases and "123 / redirect" in phases
    # at B's kick the ball is at B's kicker face; before A's kick the ball is still
    b_kick = next(e for e in episode_doc["events"] if e["kind"] == "kick" and e.get("id") == 1)
    i = tl.index_at(b_kick["t"])
    assert s["kicker_distance"]["B"][i] < 0.06
    a_kick = next(e for e in episode_doc["events"] if e["kind"] == "kick" and e.get("id") == 0)
    assert max(s["ball_speed"][:tl.index_at(a_kick["t"]) - 1]) < 0.1
    assert max(v for v in s["ball_speed"][i - 20:i] if v is not None) > 0.8  # the pass rolls in
    assert s["limits"]["blue"] == pytest.approx(1.0)  # experiment 1: the paper's 1.0 m/s
    assert max(v for v in s["speeds"]["blue:1"] if v is not None) <= 1.0 + 0.1
    assert s["states"]["play"][0][0] == 0 and s["states"]["B tactic"]
    json.dumps(s, allow_nan=False)


def test_comparison_of_a_run(tmp_path):
    from sslcombo.experiments.montecarlo import run_trials

    sc = load_scenario("experiment-1").with_(timeout=1.2, name="cmp")  # too short to score: timeouts
    run_trials(sc, tmp_path / "runs" / sc.name, trials=2, record=2, workers=1)
    folder = ResultsFolder(tmp_path)
    msg = compare_message(list(folder.trials.values()), "runs/cmp")
    assert msg["trials"] == 2 and msg["recorded"] == 2 and msg["counts"] == {"timeout": 2}
    assert all(len(p["points"]) > 20 for p in msg["paths"])
    assert [p["what"] for p in msg["points"]] == ["timeout", "timeout"]
    last = folder.open("runs/cmp/0").frame(10**9)["ball"]
    assert msg["points"][0]["p"] == [round(last["x"], 3), round(last["y"], 3)]
    assert sum(msg["heat"]["counts"]) == 2 and msg["heat"]["max"] >= 1
    assert folder.listing()["runs"] == [{"run": "runs/cmp", "trials": 2, "recorded": 2}]
    with pytest.raises(Exception, match="no trials of run"):
        compare_message(list(folder.trials.values()), "runs/nope")


def test_failure_points_by_class():
    roles = {"blue:0": "A", "blue:1": "B", "blue:2": "C"}
    frames = [{"t": 0.1 * k, "ball": {"x": 0.1 * k, "y": 0.0},
               "robots": [{"team": "blue", "id": 2, "x": 0.5, "y": 0.3, "theta": -math.pi / 2}]} for k in range(10)]
    events = [{"t": 0.2, "kind": "kick", "team": "blue", "id": 1, "detail": {"pos": [0.2, 0.0]}},
              {"t": 0.5, "kind": "touch", "team": "yellow", "id": 0, "detail": {"pos": [0.5, 0.1]}}]
    assert failure_point(frames, events, "intercepted", roles, 0.08) == ("intercepted", [0.5, 0.1])
    what, p = failure_point(frames, events, "missed_redirect", roles, 0.08)  # B met it; C's kicker at (0.5, 0.22)
    assert what == "C missed" and p == pytest.approx([0.5, 0.0])
    assert failure_point(frames, events[1:], "wide", roles, 0.08) is None  # C never shot
    h = heat([{"p": [0.05, 0.05]}, {"p": [0.1, 0.1]}, {"p": [-3.0, -2.0]}], {"length": 6.0, "width": 4.0})
    assert h["max"] == 2 and sum(h["counts"]) == 3


def test_trials_are_listed_in_number_order(tmp_path):
    run = tmp_path / "runs" / "x"
    run.mkdir(parents=True)
    lines = [json.dumps({"type": "header", "scenario": load_scenario("experiment-1").to_dict()})]
    lines += [json.dumps({"trial": n, "seed": 10**18 + n, "cls": "success", "outcome": "goal"}) for n in (19, 3, 10, 1)]
    (run / "trials.jsonl").write_text("\n".join(lines) + "\n")
    listing = ResultsFolder(tmp_path).listing()
    assert [t["id"] for t in listing["trials"]] == [f"runs/x/{n}" for n in (1, 3, 10, 19)]
    assert all("seed" not in t["label"] for t in listing["trials"])  # the long seed is a tooltip
    assert listing["trials"][0]["seed"] == str(10**18 + 1)
    assert trial_order("a/2") < trial_order("a/10") and trial_order("file:x.json")


def test_a_recording_opens_paused_on_its_first_frame(episode_file):
    async def go():
        srv = ViewerServer(source=RecordingSource(episode_file))
        await srv.start()
        try:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                seen = {}
                while not {"timeline", "frame", "series", "source"} <= set(seen):
                    m = json.loads(await ws.recv())
                    seen.setdefault(m["type"], m)
                assert not seen["timeline"]["playing"] and seen["timeline"]["index"] == 0
                assert seen["frame"]["index"] == 0
                assert seen["source"]["roles"]["blue:2"] == "C"
                await asyncio.sleep(0.3)
                assert srv.sessions and next(iter(srv.sessions)).player.index == 0  # still there
        finally:
            await srv.close()

    asyncio.run(asyncio.wait_for(go(), 30))


def test_the_page_draws_its_icons_instead_of_relying_on_font_glyphs():
    """The pause button was an empty box where the fonts had no U+23F8; icons are SVG."""
    for name in ("index.html", "app.js"):
        text = (STATIC / name).read_text(encoding="utf-8")
        for glyph in ("\u23f8", "\u25b6", "\u23ef", "\u23ee", "\u23ed"):
            assert glyph not in text, (name, hex(ord(glyph)))
    assert "pause:" in (STATIC / "app.js").read_text() and "<rect" in (STATIC / "app.js").read_text()
