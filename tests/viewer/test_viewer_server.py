"""The viewer server over real sockets: HTTP static files, the WebSocket stream, bad input."""

from __future__ import annotations

import asyncio
import json
import socket

import pytest
from websockets.asyncio.client import connect
from websockets.exceptions import ConnectionClosed, InvalidStatus

from viewer_ws_util import recv_until
from sslcombo import recording
from sslcombo.viewer.messages import MAX_MESSAGE_BYTES
from sslcombo.viewer.server import ViewerServer
from sslcombo.viewer.sources import RecordingSource

pytestmark = pytest.mark.timeout(60)


def run(coro):
    return asyncio.run(asyncio.wait_for(coro, 30))


async def http_get(port: int, raw_path: str, host: str | None = None) -> tuple[int, bytes]:
    """A raw GET (the path is sent exactly as given, unnormalised)."""
    reader, writer = await asyncio.open_connection("127.0.0.1", port)
    writer.write(f"GET {raw_path} HTTP/1.1\r\nHost: {host or f'127.0.0.1:{port}'}\r\n\r\n".encode())
    await writer.drain()
    data = await reader.read()
    writer.close()
    head, _, body = data.partition(b"\r\n\r\n")
    return int(head.split()[1]), body


class Running:
    def __init__(self, **kw):
        self.server = ViewerServer(**kw)

    async def __aenter__(self):
        await self.server.start()
        return self.server

    async def __aexit__(self, *exc):
        await self.server.close()


def test_binds_loopback_and_serves_the_page(recording_file):
    async def go():
        async with Running(source=RecordingSource(recording_file)) as srv:
            assert srv.url.startswith("http://127.0.0.1:")
            for s in srv._server.sockets:
                assert s.getsockname()[0] == "127.0.0.1"
            code, body = await http_get(srv.port, "/")
            assert code == 200 and b"<canvas" in body
            code, body = await http_get(srv.port, "/static/app.js")
            assert code == 200 and b"sslViewer" in body
            code, _ = await http_get(srv.port, "/static/style.css?v=1")
            assert code == 200

    run(go())


@pytest.mark.parametrize("path", [
    "/static/../server.py", "/../server.py", "/static/%2e%2e/server.py", "/%2e%2e/%2e%2e/etc/passwd",
    "/static/..%2fserver.py", "/static/%2E%2E%2Fcli.py", "/etc/passwd", "//etc/passwd", "/static//etc/passwd",
    "/static/..\\server.py", "/static/", "/static", "/server.py", "/static/index.html/..", "/static/./app.js",
    "/static/APP.JS", "/static/app.js%00.png", "/__init__.py",
])
def test_no_path_traversal(recording_file, path):
    async def go():
        async with Running(source=RecordingSource(recording_file)) as srv:
            code, body = await http_get(srv.port, path)
            assert code == 404, (path, code)
            assert b"import" not in body and b"root:" not in body

    run(go())


def test_foreign_host_header_and_origin_are_refused(recording_file):
    async def go():
        async with Running(source=RecordingSource(recording_file)) as srv:
            code, _ = await http_get(srv.port, "/", host=f"evil.example:{srv.port}")
            assert code == 403  # DNS rebinding
            with pytest.raises(InvalidStatus) as info:
                async with connect(f"ws://127.0.0.1:{srv.port}/ws", origin="http://evil.example"):
                    pass
            assert info.value.response.status_code == 403
            async with connect(f"ws://127.0.0.1:{srv.port}/ws", origin=f"http://127.0.0.1:{srv.port}") as ws:
                assert (await recv_until(ws, "hello"))["version"] == 1

    run(go())


def test_streams_frames_and_obeys_the_controls(recording_file, sim_doc):
    n = len(sim_doc["frames"])

    async def go():
        async with Running(source=RecordingSource(recording_file), speed=4.0) as srv:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                src = await recv_until(ws, "source")
                assert src["field"]["name"] == "f180-2006" and src["robot"]["radius"] == pytest.approx(0.09)
                tl = await recv_until(ws, "timeline")
                assert tl["first"] == 0 and tl["last"] == n - 1 and tl["complete"]
                fr = await recv_until(ws, "frame")
                assert len(fr["robots"]) == 5 and fr["ball"] is not None
                assert any(s["overlay"] == "passes" for s in fr["shapes"])
                await ws.send(json.dumps({"type": "pause"}))
                await ws.send(json.dumps({"type": "seek", "index": 10}))
                fr = await recv_until(ws, "frame", lambda m: m["index"] == 10)
                want = sim_doc["frames"][10]
                assert fr["t"] == want["t"]
                assert fr["ball"]["x"] == want["ball"]["x"]
                assert [(r["x"], r["y"], r["theta"]) for r in fr["robots"]] == \
                       [(r["x"], r["y"], r["theta"]) for r in want["robots"]]
                await ws.send(json.dumps({"type": "step", "delta": 1}))
                await recv_until(ws, "frame", lambda m: m["index"] == 11)
                await ws.send(json.dumps({"type": "step", "delta": -5}))
                await recv_until(ws, "frame", lambda m: m["index"] == 6)
                await ws.send(json.dumps({"type": "seek", "index": 10 ** 6}))  # clamped to the end
                await recv_until(ws, "frame", lambda m: m["index"] == n - 1)
                # play from the end restarts; at 16x the recording ends quickly and stops there
                await ws.send(json.dumps({"type": "speed", "value": 16}))
                await ws.send(json.dumps({"type": "play"}))
                last = await recv_until(ws, "timeline", lambda m: not m["playing"] and m["index"] == n - 1, 2000)
                assert last["speed"] == 16

    run(go())


def test_latest_frame_wins_for_a_slow_page(recording_file, sim_doc):
    """A page that does not read gets the newest frame afterwards, not a backlog of old ones."""
    n = len(sim_doc["frames"])

    async def go():
        async with Running(source=RecordingSource(recording_file), speed=16.0) as srv:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws", max_queue=1) as ws:
                await recv_until(ws, "frame")
                await ws.send(json.dumps({"type": "play"}))  # a recording opens paused
                await asyncio.sleep(1.2)  # 120 frames at 100 Hz take 0.075 s at 16x: the page sleeps through
                indices = []
                while True:
                    try:
                        m = json.loads(await asyncio.wait_for(ws.recv(), 0.5))
                    except TimeoutError:
                        break
                    if m["type"] == "frame":
                        indices.append(m["index"])
                assert indices and indices[-1] == n - 1
                assert len(indices) < 10, indices  # skipped at the 60 Hz tick, not queued

    run(go())


class SlowSocket:
    """A WebSocket whose send takes ``delay`` seconds (a page that cannot keep up)."""

    def __init__(self, delay: float):
        self.delay = delay
        self.sent: list[dict] = []

    async def send(self, text: str):
        await asyncio.sleep(self.delay)
        self.sent.append(json.loads(text))


def test_outbox_replaces_unsent_frames_and_keeps_control_messages(recording_file):
    from sslcombo.viewer.server import Session

    async def go():
        srv = ViewerServer(source=RecordingSource(recording_file))
        ws = SlowSocket(0.05)
        session = Session(srv, ws)
        sender = asyncio.create_task(session._sender())
        for i in range(100):  # offered at ~1 kHz while each send takes 50 ms
            session.offer("frame", {"type": "frame", "index": i})
            if i % 25 == 0:
                session.post({"type": "status", "message": str(i)})
            await asyncio.sleep(0.001)
        await asyncio.sleep(0.3)
        sender.cancel()
        frames = [m["index"] for m in ws.sent if m["type"] == "frame"]
        statuses = [m["message"] for m in ws.sent if m["type"] == "status"]
        assert frames[-1] == 99 and frames == sorted(frames)
        assert len(frames) < 20, frames  # most were dropped
        assert statuses == ["0", "25", "50", "75"]  # control messages all arrive, in order

    run(go())


def test_bad_messages_are_refused_and_the_connection_survives(recording_file):
    async def go():
        async with Running(source=RecordingSource(recording_file)) as srv:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                await recv_until(ws, "frame")
                for bad in ["not json", "[1, 2]", '{"type": "rm -rf"}', '{"type": "seek", "index": -1}',
                            '{"type": "seek", "index": 1.5}', '{"type": "speed", "value": NaN}',
                            '{"type": "speed", "value": 1e9}', '{"type": "overlay", "name": "x", "on": true}',
                            '{"type": "overlay", "name": "dominant", "on": 1}', '{"type": "step", "delta": true}',
                            '{"type": "pause", "extra": 1}', '{"type": "open_trial", "id": "../../etc/passwd"}']:
                    await ws.send(bad)
                    err = await recv_until(ws, "error")
                    assert err["message"] and "Traceback" not in err["message"]
                await ws.send(b"\x00\x01")
                assert "binary" in (await recv_until(ws, "error"))["message"]
                await ws.send(json.dumps({"type": "ping", "seq": 7}))
                assert (await recv_until(ws, "pong"))["seq"] == 7

    run(go())


def test_oversized_message_closes_with_1009(recording_file):
    async def go():
        async with Running(source=RecordingSource(recording_file)) as srv:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                await recv_until(ws, "hello")
                await ws.send(json.dumps({"type": "ping", "pad": "x" * (MAX_MESSAGE_BYTES + 10)}))
                with pytest.raises(ConnectionClosed) as info:
                    for _ in range(1000):
                        await ws.recv()
                assert info.value.rcvd.code == 1009
            # the server still serves other pages
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                await recv_until(ws, "frame")

    run(go())


@pytest.mark.parametrize("content, expect", [
    (b"{ not json", "not valid (gzipped) JSON"),
    (json.dumps({"format": "sslcombo-recording", "version": 99, "meta": {}, "field": {}, "frames": [],
                 "events": []}).encode(), "version 99 is not supported"),
    (json.dumps({"format": "something-else"}).encode(), "not an sslcombo recording"),
    (b"\x1f\x8b\x08garbage", "not valid (gzipped) JSON"),
])
def test_broken_recording_gives_a_message_not_a_blank_page(tmp_path, content, expect, caplog):
    p = tmp_path / "broken.json"
    p.write_bytes(content)

    async def go():
        async with Running(source=RecordingSource(p)) as srv:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                err = await recv_until(ws, "error")
                assert expect in err["message"] and "broken.json" in err["message"]
            code, _ = await http_get(srv.port, "/")
            assert code == 200

    with caplog.at_level("ERROR", logger="sslcombo.viewer"):
        run(go())
    assert any(expect in r.getMessage() for r in caplog.records)


def test_non_finite_numbers_in_a_recording_are_named(tmp_path, sim_doc):
    doc = json.loads(json.dumps(sim_doc))
    doc["frames"][7]["robots"][2]["x"] = float("nan")
    p = tmp_path / "nan.json"
    p.write_text(json.dumps(doc))  # json writes NaN, and reads it back
    with pytest.raises(recording.RecordingError, match=r"frame 7 robot blue 2 x must be finite"):
        RecordingSource(p).open()


def test_port_in_use_is_a_clear_error(recording_file):
    async def go():
        with socket.socket() as s:
            s.bind(("127.0.0.1", 0))
            s.listen()
            port = s.getsockname()[1]
            with pytest.raises(OSError):
                await ViewerServer(source=RecordingSource(recording_file), port=port).start()

    run(go())


def test_dominant_region_overlay_on_request(recording_file, sim_doc):
    import base64

    import numpy as np

    from sslcombo.viewer.overlays import CELL_THEIRS

    async def go():
        async with Running(source=RecordingSource(recording_file)) as srv:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                await ws.send(json.dumps({"type": "pause"}))
                await ws.send(json.dumps({"type": "seek", "index": 30}))
                await ws.send(json.dumps({"type": "overlay", "name": "dominant", "on": True}))
                d = await recv_until(ws, "dominant", lambda m: m["index"] == 30)
                assert d["model"] == "bang-bang" and 0 < d["our_share"] < 1
                grid = np.frombuffer(base64.b64decode(d["data"]), np.uint8).reshape(d["ny"], d["nx"])
                x0, x1, y0, y1 = d["extent"]

                def cell(x, y):
                    return grid[int((y - y0) / (y1 - y0) * d["ny"]), int((x - x0) / (x1 - x0) * d["nx"])]

                for r in sim_doc["frames"][30]["robots"]:
                    assert (cell(r["x"], r["y"]) < CELL_THEIRS) == (r["team"] == "blue"), r
                assert d["boundary"] and all(len(line) >= 2 for line in d["boundary"])
                await ws.send(json.dumps({"type": "dominant_model", "model": "paper"}))
                await ws.send(json.dumps({"type": "step", "delta": 1}))
                d = await recv_until(ws, "dominant", lambda m: m["index"] == 31)
                assert d["model"] == "paper"

    run(go())


def test_live_embedded_simulator_run(episode_doc):
    """--live-scenario: the real episode runner in a worker thread; its frames stream as they come."""
    from sslcombo.scenario import load_scenario
    from sslcombo.viewer.sources import EpisodeSource

    async def go():
        src = EpisodeSource(load_scenario("experiment-1").with_(timeout=1.0), 1)
        async with Running(source=src, speed=8.0) as srv:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                s = await recv_until(ws, "source")
                assert s["kind"] == "live-sim" and s["field"]["name"] == "f180-2006"
                status = await recv_until(ws, "status")
                assert "being simulated" in status["message"]
                tl = await recv_until(ws, "timeline", lambda m: m["complete"], 5000)
                assert tl["error"] is None and tl["last"] >= 90
                await ws.send(json.dumps({"type": "pause"}))
                await ws.send(json.dumps({"type": "seek", "index": 40}))
                fr = await recv_until(ws, "frame", lambda m: m["index"] == 40)
                want = episode_doc["frames"][40]  # same scenario and seed: the same run
                assert fr["t"] == want["t"] and fr["ball"]["x"] == want["ball"]["x"]
                assert fr["tactics"] == want["tactics"]

    run(go())
