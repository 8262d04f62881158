"""Pure parts of the viewer: message schema, static file table, player clock, overlays."""

from __future__ import annotations

import base64
import json

import numpy as np
import pytest

from sslcombo.errors import InputError
from sslcombo.geometry.field import load_field
from sslcombo.viewer.adapt_view import MAX_KICKS, adapt_message
from sslcombo.viewer.messages import MessageError, parse_message
from sslcombo.viewer.overlays import CELL_NONE, CELL_OURS, CELL_THEIRS, ball_path, boundary_lines, clean_shapes, \
    encode_dominant
from sslcombo.viewer.static_files import load_static, lookup
from sslcombo.viewer.timeline import Player, Timeline
from sslcombo.world.ball_model import load_ball


# -- messages -----------------------------------------------------------------------------------
@pytest.mark.parametrize("msg", [
    {"type": "play"}, {"type": "step", "delta": -3}, {"type": "seek", "index": 0},
    {"type": "speed", "value": 0.25}, {"type": "overlay", "name": "dominant", "on": True},
    {"type": "dominant_model", "model": "paper"}, {"type": "open_trial", "id": "runs/x/3"}, {"type": "ping"},
])
def test_valid_messages_pass(msg):
    assert parse_message(json.dumps(msg)) == msg


@pytest.mark.parametrize("raw, words", [
    ("{", "not valid JSON"), ('"play"', "JSON object"), ('{"type": "fly"}', "unknown message type"),
    ('{"type": "seek"}', "needs field 'index'"), ('{"type": "seek", "index": "3"}', "integer"),
    ('{"type": "speed", "value": Infinity}', "not valid JSON"), ('{"type": "speed", "value": 0.0}', "number in"),
    ('{"type": "overlay", "name": "dominant", "on": "yes"}', "true or false"),
    ('{"type": "open_trial", "id": ""}', "non-empty string"), ('{"type": "play", "x": 1}', "unknown fields"),
    ('{"type": "dominant_model", "model": "magic"}', "one of"),
])
def test_invalid_messages_say_what_is_wrong(raw, words):
    with pytest.raises(MessageError, match=words):
        parse_message(raw)


# -- static files -------------------------------------------------------------------------------
def test_static_table_holds_only_the_package_files():
    table = load_static()
    assert set(table) == {"/", "/static/index.html", "/static/app.js", "/static/style.css", "/static/labels.js",
                          "/static/plots.js", "/static/legend.js", "/static/layers.js", "/static/adapt.js"}
    assert table["/"].content_type.startswith("text/html")
    assert lookup(table, "/static/app.js?x=1").content_type.startswith("text/javascript")
    for bad in ("/static/../cli.py", "/static/%2e%2e/cli.py", "/etc/passwd", "static/app.js", "/STATIC/app.js"):
        assert lookup(table, bad) is None


# -- adaptation panel ---------------------------------------------------------------------------
def test_adapt_message_keeps_what_the_page_may_show():
    assert adapt_message(None) is None and adapt_message("x") is None
    kicks = [{"robot_id": 1, "t": 0.5 + i, "accepted": i % 2 == 0, "nis": float("nan") if i == 1 else 0.3,
              "reason": "nis" * 40} for i in range(MAX_KICKS + 3)]
    m = adapt_message({"normal_damping": [0.2, 0.05], "tangential_keep": [float("inf"), 0.1],
                       "kick_gain": {"0": [1.02, 0.04], "1": "bad"}, "spin_kept": [0.9, 0.1],
                       "ball": {"acc_roll": 0.6, "k_switch": float("nan")}, "accepted": 7, "rejected": True,
                       "kicks": kicks, "skipped": {"ball at rest": 2, "odd": "x"}})
    assert m["normal_damping"] == [0.2, 0.05] and m["tangential_keep"] is None
    assert m["kick_gain"] == {"0": [1.02, 0.04]} and m["ball"] == {"acc_roll": 0.6}
    assert m["accepted"] == 7 and m["rejected"] is None and m["skipped"] == {"ball at rest": 2}
    assert len(m["kicks"]) == MAX_KICKS and m["kicks_left_out"] == 3 and m["kicks"][1]["nis"] is None
    assert len(m["kicks"][0]["reason"]) == 60 and m["kicks"][0]["accepted"] and not m["kicks"][1]["accepted"]
    json.dumps(m, allow_nan=False)  # what goes on the wire is plain JSON


# -- timeline and player ------------------------------------------------------------------------
def frames(n, dt=0.01):
    return [{"t": i * dt, "robots": [], "ball": None} for i in range(n)]


def test_player_plays_at_speed_pauses_steps_and_stops_at_the_end():
    tl = Timeline({}, {}, frames(101, dt=1 / 64))  # exact binary times
    p = Player(tl, speed=1.0)
    assert p.current(10.0) == 0
    assert p.current(10.5) == 32
    p.set_speed(0.25, 10.5)
    assert p.current(11.5) == 32 + 16  # 0.25 s more of recording in 1 s
    p.pause(11.5)
    assert p.current(20.0) == 48
    p.step(3, 20.0)
    assert p.index == 51 and not p.playing
    p.step(-1000, 20.0)
    assert p.index == 0
    p.seek(90, 20.0)
    p.play(20.0)
    assert p.current(30.0) == 100 and not p.playing
    p.play(30.0)  # play again from the start
    assert p.current(30.0) == 0


def test_live_timeline_waits_at_the_newest_frame_and_drops_old_frames():
    tl = Timeline({}, {}, live=True, keep=50)
    p = Player(tl)
    assert p.current(0.0) is None
    for f in frames(10):
        tl.append(f)
    assert p.current(1.0) == 0
    assert p.current(5.0) == 9  # ahead of the source: wait at the newest
    for f in frames(100)[10:]:
        tl.append(f)
    assert tl.first == 50 and tl.last == 99 and len(tl) == 50
    assert tl.frame(0)["t"] == pytest.approx(0.5)  # clamped to the oldest kept
    assert p.current(5.0) == 50
    with pytest.raises(InputError, match="time order"):
        tl.append({"t": 0.1, "robots": []})
    tl.close("the run failed")
    assert tl.info()["complete"] and tl.info()["error"] == "the run failed"
    with pytest.raises(InputError):
        tl.append({"t": 9.0, "robots": []})


def test_live_edge_follows_the_newest_frame_until_paused():
    tl = Timeline({}, {}, live=True)
    p = Player(tl, live_edge=True)
    for f in frames(10, dt=0.5):  # the source's clock runs 50x faster than the wall clock here
        tl.append(f)
    assert p.current(0.0) == 9
    p.pause(0.1)
    tl.append({"t": 5.0, "robots": []})
    assert p.current(0.2) == 9
    p.seek(3, 0.2)
    p.play(0.3)
    assert p.current(0.3) == 10  # play jumps back to the live edge


def test_bad_speed_is_refused():
    with pytest.raises(InputError, match="playback speed"):
        Player(Timeline({}, {}, frames(3)), speed=0.0)


# -- overlays -----------------------------------------------------------------------------------
def test_ball_path_follows_the_two_phase_model_and_stops_at_the_walls():
    fld = load_field("f180-2006")
    ball = load_ball()
    path = np.array(ball_path({"x": 0.0, "y": 0.0, "vx": 1.0, "vy": 0.0}, ball, fld, tick=0.25))
    assert path[0].tolist() == [0.0, 0.0]
    assert path[-1, 0] == pytest.approx(float(ball.stop_distance(1.0)), abs=1e-4)
    assert path[1, 0] == pytest.approx(float(ball.travel(1.0, 0.25)[0]), abs=1e-4)  # ticks every 0.25 s
    assert np.all(np.diff(path[:, 0]) > 0) and np.allclose(path[:, 1], 0.0)
    fast = np.array(ball_path({"x": 0.0, "y": 0.5, "vx": 3.0, "vy": 3.0}, ball, fld))
    wall_y = fld.half_width + fld.boundary - ball.radius
    assert fast[-1, 1] == pytest.approx(wall_y, abs=1e-4)  # ends on the wall it reaches first
    assert np.allclose(fast[:, 0], fast[:, 1] - 0.5)
    assert ball_path({"x": 0.0, "y": 0.0, "vx": 0.01, "vy": 0.0}, ball, fld) == []
    assert ball_path(None, ball, fld) == []


def test_clean_shapes_keeps_good_shapes_and_drops_bad_ones():
    good = [{"kind": "line", "a": [0, 0], "b": [1, 1], "color": "#fff", "label": "p", "layer": "pass"},
            {"kind": "point", "p": [0.5, 0.5], "layer": "meeting"},
            {"kind": "circle", "c": [0, 0], "r": 0.2, "color": "red"},
            {"kind": "path", "points": [[0, 0], [1, 0]], "layer": "shoot"}]
    bad = [{"kind": "line", "a": [0, 0]}, {"kind": "point", "p": [float("nan"), 0]}, {"kind": "script"},
           "text", {"kind": "circle", "c": [0, 0], "r": -1}, {"kind": "path", "points": []}]
    out, dropped = clean_shapes(good + bad)
    assert dropped == len(bad)
    assert [s["overlay"] for s in out] == ["passes", "prediction", "debug", "passes"]
    out, _ = clean_shapes([{"kind": "point", "p": [0, 0], "color": "url(javascript:x)"}])
    assert out[0]["color"] == "#ffffff"


def test_encode_dominant_marks_teams_and_strength():
    team = np.array([[True, True, False, False]] * 3)
    margin = np.array([[1.0, 0.2, 0.3, 2.0]] * 3)
    reached = np.ones_like(team)
    reached[2, 3] = False
    data, nx, ny = encode_dominant(team, margin, reached, margin_scale=1.0)
    grid = np.frombuffer(base64.b64decode(data), dtype=np.uint8).reshape(ny, nx)
    assert (nx, ny) == (4, 3)
    assert grid[0, 0] == CELL_OURS + 99 and grid[0, 3] == CELL_THEIRS + 99
    assert grid[0, 1] == CELL_OURS + 20 and grid[0, 2] == CELL_THEIRS + 30
    assert grid[2, 3] == CELL_NONE


def test_boundary_is_the_zero_line_of_the_margin():
    xs = np.linspace(-1, 1, 41)
    ys = np.linspace(-0.5, 0.5, 21)
    gx, gy = np.meshgrid(xs, ys)
    signed = 0.3 - gx  # ours (> 0) left of x = 0.3
    lines = boundary_lines(xs, ys, signed)
    assert len(lines) == 1
    pts = np.array(lines[0])
    assert np.allclose(pts[:, 0], 0.3, atol=1e-3)
    assert pts[:, 1].min() == pytest.approx(-0.5) and pts[:, 1].max() == pytest.approx(0.5)
    assert boundary_lines(xs, ys, np.full_like(gx, np.inf)) == []


def test_missing_chromium_skips_locally_and_fails_in_ci(monkeypatch):
    import shutil

    from _pytest.outcomes import Failed, Skipped
    from viewer_browser_util import chromium_or_skip

    monkeypatch.setattr(shutil, "which", lambda name: None)
    monkeypatch.delenv("SSLCOMBO_REQUIRE_BROWSER", raising=False)
    with pytest.raises(Skipped):
        chromium_or_skip()
    monkeypatch.setenv("SSLCOMBO_REQUIRE_BROWSER", "1")
    with pytest.raises(Failed, match="chromium is required"):
        chromium_or_skip()
