"""End to end in Debian's headless chromium, driven by playwright: the page draws what the recording says.

Starts the viewer on a recording of a real simulator run, reads the canvas' pixels back at the
canvas coordinates of the robots and the ball of a known frame (through the field transform
the page exposes), steps the timeline, switches the dominant-region overlay on, reads the
adaptation panel against the recording's meta, and saves screenshots to test-artifacts/
(viewer.png, viewer-adapt.png).
"""

from __future__ import annotations

import base64
import json
import math
import time

import pytest

from viewer_browser_util import ARTIFACTS, TEAM_RGB, ServerThread, close
from sslcombo.viewer.sources import RecordingSource

pytestmark = [pytest.mark.browser, pytest.mark.timeout(120)]



BALL_RGB = (0xFF, 0x7A, 0x00)
GRASS_RGB = (0x2F, 0x7A, 0x34)


def pixel(page, x: float, y: float):
    """RGB of the canvas pixel at world point (x, y) [m]."""
    return tuple(page.evaluate(
        """([x, y]) => { const v = window.sslViewer; const [cx, cy] = v.worldToCanvas(x, y);
             return Array.from(v.canvas.getContext('2d').getImageData(Math.round(cx), Math.round(cy), 1, 1).data)
                         .slice(0, 3); }""", [x, y]))


def wait_until(page, js: str, arg=None, timeout: float = 15.0):
    """Poll ``js`` (a function of ``arg``) until it is truthy. (``page.wait_for_function`` evaluates
    strings with eval, which the page's Content-Security-Policy rightly forbids.)"""
    deadline = time.monotonic() + timeout
    while True:
        value = page.evaluate(js, arg)
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {js} ({arg!r})")
        time.sleep(0.02)


def wait_index(page, index: int) -> None:
    wait_until(page, "i => document.getElementById('field').dataset.frameIndex === String(i)", index)


def check_frame(page, frame: dict, robot: dict) -> None:
    """Robots: team colour at the centre and behind it, the dark kicker bar at the front; ball: orange."""
    k = robot["kicker_offset"]
    for r in frame["robots"]:
        c, s = math.cos(r["theta"]), math.sin(r["theta"])
        centre = pixel(page, r["x"], r["y"])
        back = pixel(page, r["x"] - 0.6 * k * c, r["y"] - 0.6 * k * s)
        front = pixel(page, r["x"] + (k - 0.008) * c, r["y"] + (k - 0.008) * s)
        assert close(centre, TEAM_RGB[r["team"]]), (r, centre)
        assert close(back, TEAM_RGB[r["team"]]), (r, back)
        assert max(front) < 90, (r, front)  # the flat front's kicker bar shows the heading
    b = frame["ball"]
    assert close(pixel(page, b["x"], b["y"]), BALL_RGB), b


def clear_frame(frame: dict) -> bool:
    """The ball rolls, away from every robot, and the robots stand apart (so no drawing hides another)."""
    b, rs = frame["ball"], frame["robots"]
    return (b is not None and math.hypot(b.get("vx", 0), b.get("vy", 0)) > 0.5
            and all(math.hypot(b["x"] - r["x"], b["y"] - r["y"]) > 0.2 for r in rs)
            and all(math.hypot(p["x"] - q["x"], p["y"] - q["y"]) > 0.3 for i, p in enumerate(rs) for q in rs[i + 1:]))


def test_viewer_end_to_end_in_chromium(browser, episode_file, episode_doc, tmp_path):

    frames = episode_doc["frames"]
    steps = 6
    known = next(i for i in range(len(frames) - steps) if clear_frame(frames[i]) and clear_frame(frames[i + steps]))
    with ServerThread(source=RecordingSource(episode_file)) as srv:
        page = browser.new_page(viewport={"width": 1280, "height": 760})
        try:
            problems = []
            page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
            page.on("console", lambda m: problems.append(f"console {m.type}: {m.text}") if m.type == "error" else None)
            page.goto(srv.url)
            wait_until(page, "() => window.sslViewer && window.sslViewer.state.drawnIndex !== null")
            robot = page.evaluate("window.sslViewer.state.robot")
            assert robot["radius"] == pytest.approx(0.09)

            # pause, then go to a known frame with the timeline slider
            wait_until(page, "() => window.sslViewer.state.timeline !== null")
            if page.evaluate("window.sslViewer.state.timeline.playing"):
                page.click("#play")
            wait_until(page, "() => !window.sslViewer.state.timeline.playing")
            page.evaluate("""i => { const s = document.getElementById('timeline'); s.value = String(i);
                                    s.dispatchEvent(new Event('change')); }""", known)
            wait_index(page, known)
            check_frame(page, frames[known], robot)

            # step the timeline forward with the button: the ball moves on, the drawing follows
            for _ in range(steps):
                page.click("#step-fwd")
            wait_index(page, known + steps)
            check_frame(page, frames[known + steps], robot)
            old, new = frames[known]["ball"], frames[known + steps]["ball"]
            assert math.hypot(new["x"] - old["x"], new["y"] - old["y"]) > 0.08
            assert not close(pixel(page, old["x"], old["y"]), BALL_RGB)
            page.click("#step-back")
            wait_index(page, known + steps - 1)
            page.click("#step-fwd")
            wait_index(page, known + steps)
            shown = page.evaluate("document.getElementById('time').textContent")
            assert f"#{known + steps}" in shown

            # dominant region: sample points 0.25 m behind each robot, away from the field lines
            frame = frames[known + steps]
            samples = []
            for r in frame["robots"]:
                x = r["x"] - 0.25 * math.cos(r["theta"])
                y = r["y"] - 0.25 * math.sin(r["theta"])
                fd = episode_doc["field"]
                near_line = min(abs(x), abs(math.hypot(x, y) - fd["center_circle_radius"]),
                                abs(fd["length"] / 2 - abs(x)), abs(fd["width"] / 2 - abs(y))) < 0.04
                near_line = near_line or abs(fd["length"] / 2 - abs(x)) < fd["defense_radius"] + 0.25
                crowded = any(math.hypot(x - o["x"], y - o["y"]) < 0.15 for o in frame["robots"])
                if not near_line and not crowded:
                    samples.append((x, y, pixel(page, x, y)))
            assert len(samples) >= 2, samples
            for x, y, rgb in samples:
                assert close(rgb, GRASS_RGB, 25), (x, y, rgb)
            page.click("#ov-dominant")
            wait_until(page, "i => document.getElementById('field').dataset.dominantIndex === String(i)",
                       known + steps, timeout=20.0)
            dom = page.evaluate("window.sslViewer.state.dominant")
            grid = base64.b64decode(dom["data"])
            x0, x1, y0, y1 = dom["extent"]
            edge = [p for line in dom["boundary"] for p in line]
            checked = 0
            for x, y, before in samples:
                if min(math.hypot(x - p[0], y - p[1]) for p in edge) < 0.1:
                    continue  # next to the boundary line or where the shading blends
                value = grid[int((y - y0) / (y1 - y0) * dom["ny"]) * dom["nx"] + int((x - x0) / (x1 - x0) * dom["nx"])]
                rgb = pixel(page, x, y)
                if value < 101:  # blue (ours) wins the cell: tinted blue
                    assert rgb[2] - rgb[0] > 40 and rgb[2] > before[2] + 30, (x, y, value, before, rgb)
                else:  # yellow wins: tinted yellow
                    assert rgb[0] - rgb[2] > 40 and rgb[0] > before[0] + 30, (x, y, value, before, rgb)
                checked += 1
            assert checked >= 2
            # robots and ball still drawn on top of the overlay
            check_frame(page, frame, robot)

            # the adaptation panel: what was learnt after this episode and its verdicts, as the meta says
            learnt = episode_doc["meta"]["adapt"]
            assert page.evaluate("!document.getElementById('adapt-box').classList.contains('hidden')")
            rows = page.evaluate("""() => Object.fromEntries(Array.from(document.querySelectorAll('#adapt-info tr'))
                                       .map(tr => [tr.dataset.key, tr.querySelector('td').textContent]))""")
            assert rows["normal_damping"] == f"{learnt['normal_damping'][0]:.3f} ± {learnt['normal_damping'][1]:.3f}"
            assert rows["tangential_keep"].startswith(f"{learnt['tangential_keep'][0]:.3f} ± ")
            for r, (g, _) in learnt["kick_gain"].items():
                assert rows[f"kick_gain:{r}"].startswith(f"{g:.3f} ± "), (r, rows)
            assert rows["counts"].startswith(f"{learnt['accepted']} / {learnt['rejected']}")
            assert "spin_kept" in rows and ("ball" in rows or any(k.startswith("ball:") for k in rows))
            verdicts = page.evaluate("Array.from(document.querySelectorAll('#adapt-kicks li')).map(li => li.textContent)")
            assert len(learnt["kicks"]) >= 2 and len(verdicts) >= len(learnt["kicks"])
            for k, text in zip(learnt["kicks"], verdicts):
                assert f"robot {k['robot_id']}: {'accepted' if k['accepted'] else 'rejected'}" in text, (k, text)

            ARTIFACTS.mkdir(exist_ok=True)
            page.screenshot(path=str(ARTIFACTS / "viewer.png"))
            page.locator("#adapt-box").screenshot(path=str(ARTIFACTS / "viewer-adapt.png"))
            assert not problems, problems
        finally:
            page.close()


def test_broken_recording_shows_a_message_in_the_page(browser, tmp_path):

    p = tmp_path / "old.json"
    p.write_text(json.dumps({"format": "sslcombo-recording", "version": 0, "meta": {}, "field": {},
                             "frames": [], "events": []}))
    with ServerThread(source=RecordingSource(p)) as srv:
        page = browser.new_page()
        try:
            page.goto(srv.url)
            banner = page.locator("#banner")
            banner.wait_for(state="visible", timeout=15000)
            text = banner.inner_text()
            assert "version 0 is not supported" in text and "old.json" in text
            assert "Traceback" not in page.content()
        finally:
            page.close()


def test_page_keeps_up_with_a_60_hz_stream(browser, tmp_path):
    """Played at real time, the page draws close to the server's clock: it skips frames, it never lags."""
    import statistics

    from viewer_measure_stream import synthetic

    from sslcombo import recording

    path = recording.save(synthetic(5.0, 12), tmp_path / "synthetic.json")
    with ServerThread(source=RecordingSource(path)) as srv:
        page = browser.new_page(viewport={"width": 1280, "height": 760})
        try:
            page.goto(srv.url)
            wait_until(page, "() => window.sslViewer && window.sslViewer.state.drawnIndex !== null")
            page.click("#play")  # a recording opens paused on its first frame
            wait_until(page, "() => window.sslViewer.state.timeline && window.sslViewer.state.timeline.playing")
            session = next(iter(srv.server.sessions))
            lags = []
            t0 = time.monotonic()
            while time.monotonic() - t0 < 1.5:
                drawn = page.evaluate("() => window.sslViewer.state.drawnIndex")
                lags.append((session.player.index - drawn) / 60.0)
                time.sleep(0.04)
            stats = page.evaluate("() => Object.assign({}, window.sslViewer.state.stats, {recent: 0})")
        finally:
            page.close()
    assert statistics.median(lags) < 0.15, lags  # [s] of recording between the server's clock and the page
    assert stats["drawn"] > 25  # frames drawn in about 2 s
    assert stats["drawn"] + stats["skipped"] <= stats["received"] <= stats["drawn"] + stats["skipped"] + 1


def test_results_browser_lists_and_replays_trials(browser, tmp_path):
    """A folder written by the real Monte Carlo runner: the page lists its trials and replays them."""

    from sslcombo.experiments.montecarlo import run_trials
    from sslcombo.scenario import load_scenario
    from sslcombo.viewer.results import ResultsFolder

    sc = load_scenario("experiment-1").with_(timeout=1.0, name="viewer-browse")
    run_trials(sc, tmp_path / "runs" / sc.name, trials=2, record=1, workers=1)
    with ServerThread(results=ResultsFolder(tmp_path)) as srv:
        page = browser.new_page(viewport={"width": 1280, "height": 760})
        try:
            problems = []
            page.on("pageerror", lambda e: problems.append(str(e)))
            page.goto(srv.url)
            items = page.locator("#trials li")
            items.first.wait_for(timeout=15000)
            labels = items.all_inner_texts()
            assert len(labels) == 2 and any("(recorded)" in t for t in labels) and any("(re-run)" in t for t in labels)
            for want in ("(re-run)", "(recorded)"):
                page.locator("#trials li", has_text=want).click()
                wait_until(page, "w => { const s = window.sslViewer.state; return s.source && "
                                 "s.source.name.includes(w) && s.drawnIndex !== null; }", want, timeout=30.0)
                assert page.locator("#trials li.current").inner_text().endswith(want)
            # the outcome filter lists each class with its count
            options = page.locator("#outcome-filter option").all_inner_texts()
            assert options[0] == "all" and sum(int(o.rsplit("(", 1)[1][:-1]) for o in options[1:]) == 2
            assert not problems, problems
        finally:
            page.close()
