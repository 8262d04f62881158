"""The viewer's tools in Debian's headless chromium (playwright), checked by the pixels they draw.

On a real episode-runner recording: the page opens paused on frame 0 and says what it shows;
the play button's icon is drawn; the plots under the field show the ball's speed and the white
cursor at the frame shown; the markers strip marks the kicks and ``]`` / ``[`` jump between
them; zoom (wheel and keys) and pan move the drawing as the transform says; a click on B shows
its state; labels never overlap; the legend's swatches have the colours of the overlays they
explain; a new dominant-region model is drawn while paused; trails follow the ball.
On a results folder of a real run: the trial comparison draws the ball paths coloured by
outcome and the failure heat map, and the legend explains them. Screenshots go to
test-artifacts/ (docs/images/viewer-*.png are copies, see the README).
"""

from __future__ import annotations

import io
import math
import time
from pathlib import Path

import pytest

from viewer_browser_util import ARTIFACTS, TEAM_RGB, ServerThread, close
from sslcombo.viewer.sources import RecordingSource

pytestmark = [pytest.mark.browser, pytest.mark.timeout(120)]

BALL_SPEED_RGB = (0xFF, 0x7A, 0x00)
SUCCESS_RGB = (0x4C, 0xD9, 0x64)


def wait_until(page, js: str, arg=None, timeout: float = 15.0):
    deadline = time.monotonic() + timeout
    while True:
        value = page.evaluate(js, arg)
        if value:
            return value
        if time.monotonic() > deadline:
            raise AssertionError(f"timed out waiting for {js} ({arg!r})")
        time.sleep(0.02)


def canvas_rgb(page, canvas_id: str, x: float, y: float, css: bool = True):
    """RGB at (x, y) of a canvas: CSS pixels (css=True) or the canvas' own pixels."""
    return tuple(page.evaluate(
        """([id, x, y, css]) => { const c = document.getElementById(id), d = css ? (window.devicePixelRatio || 1) : 1;
             return Array.from(c.getContext('2d').getImageData(Math.round(x * d), Math.round(y * d), 1, 1).data).slice(0, 3); }""",
        [canvas_id, x, y, css]))


def near_rgb(page, canvas_id, x, y, want, r=2, css=True) -> bool:
    """Some pixel within r of (x, y) has colour ``want`` (anti-aliased lines are a few pixels wide)."""
    return any(close(canvas_rgb(page, canvas_id, x + dx, y + dy, css), want, 50)
               for dx in range(-r, r + 1) for dy in range(-r, r + 1))


def field_rgb(page, x, y):
    return tuple(page.evaluate(
        """([x, y]) => { const v = window.sslViewer; const [cx, cy] = v.worldToCanvas(x, y);
             return Array.from(v.canvas.getContext('2d').getImageData(Math.round(cx), Math.round(cy), 1, 1).data).slice(0, 3); }""",
        [x, y]))


def frame_index(page) -> int:
    return int(page.evaluate("document.getElementById('field').dataset.frameIndex || -1"))


def goto(page, index: int) -> None:
    page.evaluate("i => { window.sslViewer.send({type: 'pause'}); window.sslViewer.send({type: 'seek', index: i}); }", index)
    wait_until(page, "i => document.getElementById('field').dataset.frameIndex === String(i)", index)


def legend_row(page, text: str) -> dict:
    rows = page.evaluate("window.sslViewer.state.legendRows")
    row = next((r for r in rows if text in r["label"]), None)
    assert row is not None, (text, [r["label"] for r in rows])
    return row


def legend_swatch_has(page, text, want) -> bool:
    row = legend_row(page, text)
    return any(near_rgb(page, "legend", row["sx"] + x, row["y"] + row["h"] / 2, want, r=1) for x in (4, 9, 13, 18, 22))


def no_overlaps(labels) -> bool:
    return all(not (a["x"] < b["x"] + b["w"] and b["x"] < a["x"] + a["w"] and a["y"] < b["y"] + b["h"]
                    and b["y"] < a["y"] + a["h"]) for i, a in enumerate(labels) for b in labels[i + 1:])


def small_png(src: Path, dst: Path) -> None:
    from PIL import Image

    Image.open(src).convert("RGB").quantize(colors=128).save(dst, optimize=True)


def test_plots_markers_zoom_selection_labels_and_legend(browser, episode_file, episode_doc):
    frames = episode_doc["frames"]
    with ServerThread(source=RecordingSource(episode_file)) as srv:
        page = browser.new_page(viewport={"width": 1200, "height": 780})
        problems = []
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        page.on("console", lambda m: problems.append(m.text) if m.type == "error" else None)
        try:
            page.goto(srv.url)
            wait_until(page, "() => window.sslViewer.state.series && window.sslViewer.state.drawnIndex !== null")
            # opens paused on the first frame, and the header names the recording (not "connecting…")
            time.sleep(0.3)
            assert frame_index(page) == 0 and not page.evaluate("window.sslViewer.state.timeline.playing")
            assert page.inner_text("#source-name").startswith("recording: ") and "(goal)" in page.inner_text("#source-name")

            # the play button's icon is drawn (an SVG triangle, then two bars while playing)
            from PIL import Image

            def icon_columns():
                img = Image.open(io.BytesIO(page.locator("#play svg").screenshot())).convert("L")
                row = [img.getpixel((x, img.height // 2)) for x in range(img.width)]
                return [v > 150 for v in row]
            assert sum(icon_columns()) >= 3
            page.click("#play")
            wait_until(page, "() => document.getElementById('play').dataset.icon === 'pause'")
            bars = icon_columns()
            runs = sum(1 for a, b in zip([False] + bars, bars) if b and not a)
            assert runs == 2, bars  # two bright bars with a gap: the pause icon
            page.click("#play")
            wait_until(page, "() => !window.sslViewer.state.timeline.playing")

            # markers: ] jumps to each kick and phase change in turn, [ back
            series = page.evaluate("window.sslViewer.state.series")
            markers = [m for m in series["markers"] if m["index"] > 0]
            assert any(m["label"] == "kick B" for m in markers)
            goto(page, 0)
            page.evaluate("document.activeElement && document.activeElement.blur()")
            seen = []
            for _ in range(4):
                before = frame_index(page)
                page.keyboard.press("]")
                wait_until(page, "i => +document.getElementById('field').dataset.frameIndex > i", before)
                seen.append(frame_index(page))
            want = sorted({m["index"] for m in markers})[:4]
            assert seen == want, (seen, want)
            page.keyboard.press("[")
            wait_until(page, "i => document.getElementById('field').dataset.frameIndex === String(i)", want[2])

            # the marker strip: each kick's tick in its colour at its time
            b_kick = next(m for m in markers if m["label"] == "kick B")
            x, _ = page.evaluate("t => window.sslViewer.plots.pointOf('markers', t, 0)", b_kick["t"])
            row = page.evaluate("window.sslViewer.plots.layout.rows.find(r => r.name === 'markers')")
            assert near_rgb(page, "plots", x, row["y1"] - 3, (0xFF, 0xD1, 0x66))

            # the plots at a known frame: the white cursor at its time, the ball's speed in orange
            k = b_kick["index"] - 10  # the pass rolls towards B
            goto(page, k)
            i = series["index"].index(k)
            t, v = series["t"][i], series["ball_speed"][i]
            cx, cy = page.evaluate("([t, v]) => window.sslViewer.plots.pointOf('ball', t, v)", [t, v])
            assert all(close(canvas_rgb(page, "plots", cx, y), (255, 255, 255), 30) for y in (5, 100, 200))
            j = series["index"].index(k - 25)
            bx, by = page.evaluate("([t, v]) => window.sslViewer.plots.pointOf('ball', t, v)",
                                   [series["t"][j], series["ball_speed"][j]])
            assert near_rgb(page, "plots", bx, by, BALL_SPEED_RGB), (bx, by)
            lim = page.evaluate("window.sslViewer.plots.pointOf('speeds', 0, window.sslViewer.state.series.limits.blue)")
            assert any(c[0] - c[1] > 80 for c in (canvas_rgb(page, "plots", lim[0] + 150 + dx, lim[1] + dy)
                                                  for dx in range(0, 9) for dy in (-1, 0, 1)))  # the limit, dashed red

            # trails: the ball's position 0.5 s ago is on its trail (other overlays off)
            for name in ("passes", "prediction", "debug", "roles"):
                page.uncheck(f"#ov-{name}")
            fr = frames[k]
            earlier = next(q for q in range(k, -1, -1) if fr["t"] - frames[q]["t"] >= 0.5)
            eb = frames[earlier]["ball"]
            assert math.hypot(eb["x"] - fr["ball"]["x"], eb["y"] - fr["ball"]["y"]) > 0.3
            wait_until(page, "() => !window.sslViewer.state.overlays.debug")
            assert page.evaluate("""([x, y]) => { const v = window.sslViewer, [cx, cy] = v.worldToCanvas(x, y);
                const d = v.canvas.getContext('2d').getImageData(Math.round(cx) - 2, Math.round(cy) - 2, 5, 5).data;
                for (let i = 0; i < d.length; i += 4) if (d[i] > 200 && d[i + 1] > 130 && d[i + 1] < 210 && d[i + 2] < 120) return true;
                return false; }""", [eb["x"], eb["y"]])
            assert legend_swatch_has(page, "ball, last", (0xFF, 0xB3, 0x47))
            page.uncheck("#ov-trails")
            wait_until(page, "() => !window.sslViewer.state.legendRows.some(r => r.group === 'trails')")
            for name in ("passes", "prediction", "debug", "roles", "trails"):
                page.check(f"#ov-{name}")

            # labels: ids with their roles, none overlapping another
            wait_until(page, "() => window.sslViewer.state.overlays.roles")
            page.evaluate("window.sslViewer.redraw()")
            time.sleep(0.1)
            labels = page.evaluate("window.sslViewer.state.labels")
            texts = [lb["text"] for lb in labels]
            assert {"0 A", "1 B", "2 C"} <= set(texts), texts
            assert no_overlaps(labels), labels

            # click on B: its state, command and tactic
            b = next(r for r in fr["robots"] if r["team"] == "blue" and r["id"] == 1)
            box = page.locator("#field").bounding_box()
            cx, cy = page.evaluate("([x, y]) => { const d = window.devicePixelRatio || 1; const p = window.sslViewer.worldToCanvas(x, y); "
                                   "return [p[0] / d, p[1] / d]; }", [b["x"], b["y"]])
            page.mouse.click(box["x"] + cx, box["y"] + cy)
            info = page.inner_text("#robot-info")
            assert "blue 1 (role B)" in info and f"tactic {fr['tactics']['blue:1']}" in info and "command:" in info
            assert f"({b['x']:.3f}, {b['y']:.3f}) m" in info
            wait_until(page, "() => window.sslViewer.state.legendRows.some(r => r.label === 'selected: blue:1')")
            row = legend_row(page, "selected")
            assert near_rgb(page, "legend", row["sx"] + 13 - 6, row["y"] + row["h"] / 2, (0xFF, 0x3B, 0xD4), r=2)

            # zoom: the wheel zooms about the pointer (the point under it stays), keys too; drag pans
            wx, wy = b["x"], b["y"]
            before = page.evaluate("([x, y]) => window.sslViewer.worldToCanvas(x, y)", [wx, wy])
            scale0 = page.evaluate("window.sslViewer.state.transform.scale")
            page.mouse.move(box["x"] + cx, box["y"] + cy)
            page.mouse.wheel(0, -100)
            wait_until(page, "() => window.sslViewer.state.view.zoom > 1.1")
            after = page.evaluate("([x, y]) => window.sslViewer.worldToCanvas(x, y)", [wx, wy])
            assert math.hypot(after[0] - before[0], after[1] - before[1]) < 2
            assert page.evaluate("window.sslViewer.state.transform.scale") == pytest.approx(1.2 * scale0, rel=1e-6)
            page.keyboard.press("+")
            wait_until(page, "() => Math.abs(window.sslViewer.state.view.zoom - 1.5) < 1e-9")
            page.evaluate("window.sslViewer.redraw()")
            time.sleep(0.1)
            for r in fr["robots"]:  # still drawn where the transform puts them
                assert close(field_rgb(page, r["x"], r["y"]), TEAM_RGB[r["team"]], 45), r
            p0 = page.evaluate("() => window.sslViewer.worldToCanvas(0, 0)")
            page.mouse.move(box["x"] + 100, box["y"] + 100)
            page.mouse.down()
            page.mouse.move(box["x"] + 160, box["y"] + 140, steps=4)
            page.mouse.up()
            p1 = page.evaluate("() => window.sslViewer.worldToCanvas(0, 0)")
            dpr = page.evaluate("window.devicePixelRatio || 1")
            assert (p1[0] - p0[0], p1[1] - p0[1]) == pytest.approx((60 * dpr, 40 * dpr), abs=1)
            page.evaluate("window.sslViewer.redraw()")
            time.sleep(0.1)
            for r in fr["robots"]:
                assert close(field_rgb(page, r["x"], r["y"]), TEAM_RGB[r["team"]], 45), r
            labels = page.evaluate("window.sslViewer.state.labels")
            assert no_overlaps(labels)
            ARTIFACTS.mkdir(exist_ok=True)
            page.screenshot(path=str(ARTIFACTS / "viewer-zoom.png"))
            page.dblclick("#field", position={"x": 5, "y": 5})
            wait_until(page, "() => window.sslViewer.state.view.zoom === 1")

            # dominant region and its legend; a new model while paused is drawn at once
            page.check("#ov-dominant")
            wait_until(page, "i => document.getElementById('field').dataset.dominantIndex === String(i)", k, 20)
            row = legend_row(page, "blue reaches first")
            rgb = canvas_rgb(page, "legend", row["sx"] + 13, row["y"] + row["h"] / 2)
            assert rgb[2] - rgb[0] > 60, rgb
            row = legend_row(page, "yellow reaches first")
            rgb = canvas_rgb(page, "legend", row["sx"] + 13, row["y"] + row["h"] / 2)
            assert rgb[0] - rgb[2] > 60, rgb
            assert legend_swatch_has(page, "boundary", (0xF0, 0xF0, 0xF0))
            assert legend_row(page, "blue reaches first")["group"] == "dominant region (bang-bang)"
            page.select_option("#dr-model", "paper")
            wait_until(page, "() => document.getElementById('field').dataset.dominantModel === 'paper'", None, 20)
            assert frame_index(page) == k and not page.evaluate("window.sslViewer.state.timeline.playing")
            assert legend_row(page, "blue reaches first")["group"] == "dominant region (paper)"
            page.screenshot(path=str(ARTIFACTS / "viewer-tools.png"))
            assert not problems, problems
        finally:
            page.close()


def test_trial_comparison(browser, tmp_path):
    """A real run's folder: the ball paths of its recorded trials by outcome and the failure heat map."""
    from sslcombo.experiments.montecarlo import run_trials
    from sslcombo.scenario import load_scenario
    from sslcombo.viewer.results import ResultsFolder

    # on the first 'varied' plants its first trials are missed redirects and a goal (on 'exact', since
    # C's along-pass-line control, all four score: nothing to compare)
    sc = load_scenario("experiment-2").with_(plant="varied")
    ts = run_trials(sc, tmp_path / "runs" / sc.name, trials=4, record=4, workers=1)
    classes = [r["cls"] for r in ts.records]
    assert "success" in classes and len(set(classes)) > 1, classes
    with ServerThread(results=ResultsFolder(tmp_path)) as srv:
        page = browser.new_page(viewport={"width": 1200, "height": 780})
        problems = []
        page.on("pageerror", lambda e: problems.append(f"page error: {e}"))
        try:
            page.goto(srv.url)
            page.locator("#trials li").first.wait_for(timeout=15000)
            assert page.inner_text("#source-name") == f"results: {tmp_path.name} (pick a trial)"
            page.locator("#trials li", has_text="#0 ").click()
            wait_until(page, "() => window.sslViewer.state.series && window.sslViewer.state.drawnIndex === 0", None, 30)
            page.click("#compare")
            c = wait_until(page, "() => window.sslViewer.state.compare", None, 30)
            assert c["trials"] == 4 and c["recorded"] == 4 and sum(c["counts"].values()) == 4
            page.evaluate("window.sslViewer.redraw()")
            time.sleep(0.15)
            # a goal's ball path, in the success colour, at the middle of its shot (away from the robots)
            path = next(p for p in c["paths"] if p["outcome"] == "success")["points"]
            robots = page.evaluate("window.sslViewer.state.frame.robots")
            q = next(q for q in path[len(path) // 2:] if all(math.hypot(q[0] - r["x"], q[1] - r["y"]) > 0.25 for r in robots))
            qx, qy = page.evaluate("([x, y]) => window.sslViewer.worldToCanvas(x, y)", q)
            assert near_rgb(page, "field", qx, qy, SUCCESS_RGB, r=2, css=False), q
            # the heat map: its fullest cell is red, read at a point of it that no robot covers (the
            # failures often end where C stands, and the robots are drawn over the heat map)
            h = c["heat"]
            if h["max"]:
                fullest = [n for n, k in enumerate(h["counts"]) if k == h["max"]]
                inside = [(fx, fy) for fx in (0.5, 0.15, 0.85) for fy in (0.5, 0.15, 0.85)]
                x, y = next((x, y) for n in fullest for fx, fy in inside
                            for x, y in [(h["x0"] + (n % h["nx"] + fx) * h["cell"], h["y0"] + (n // h["nx"] + fy) * h["cell"])]
                            if all(math.hypot(x - r["x"], y - r["y"]) > 0.14 for r in robots))
                rgb = field_rgb(page, x, y)
                assert rgb[0] > 150 and rgb[0] - rgb[1] > 60, (x, y, rgb)
            assert legend_swatch_has(page, "success (", SUCCESS_RGB)
            assert legend_row(page, "failures per")
            ARTIFACTS.mkdir(exist_ok=True)
            page.screenshot(path=str(ARTIFACTS / "viewer-compare.png"))
            page.uncheck("#ov-compare")
            wait_until(page, "() => !window.sslViewer.state.legendRows.some(r => r.label.includes('failures per'))")
            assert not problems, problems
        finally:
            page.close()
