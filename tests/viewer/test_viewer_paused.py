"""The viewer while paused: a new dominant-region model is drawn at once; a trial opens paused on its first frame."""

from __future__ import annotations

import asyncio
import json

import pytest
from websockets.asyncio.client import connect

from viewer_ws_util import recv_until
from sslcombo.viewer.server import ViewerServer
from sslcombo.viewer.sources import RecordingSource

pytestmark = pytest.mark.timeout(60)


def test_changing_the_model_while_paused_redraws(recording_file):
    async def go():
        srv = ViewerServer(source=RecordingSource(recording_file))
        await srv.start()
        try:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                await ws.send(json.dumps({"type": "pause"}))
                await ws.send(json.dumps({"type": "seek", "index": 30}))
                await ws.send(json.dumps({"type": "overlay", "name": "dominant", "on": True}))
                d = await recv_until(ws, "dominant", lambda m: m["index"] == 30)
                assert d["model"] == "bang-bang"
                for model in ("paper", "reachable-disc", "bang-bang"):
                    await ws.send(json.dumps({"type": "dominant_model", "model": model}))
                    d = await asyncio.wait_for(recv_until(ws, "dominant", lambda m: m["model"] == model), 10)
                    assert d["index"] == 30
        finally:
            await srv.close()

    asyncio.run(asyncio.wait_for(go(), 30))


def test_a_slow_map_of_a_new_model_is_announced_and_then_drawn(recording_file, monkeypatch):
    """The first map of a model compiles its kernels (seconds; a minute on a busy machine): the
    page is told at once that it is being computed, so a change while paused does not look ignored."""
    import time as _time

    from sslcombo.viewer import dominant

    real = dominant.dominant_message

    def slow(*args, **kw):
        if kw.get("model") == "paper":
            _time.sleep(1.0)
        return real(*args, **kw)

    monkeypatch.setattr(dominant, "dominant_message", slow)

    async def go():
        srv = ViewerServer(source=RecordingSource(recording_file))
        await srv.start()
        try:
            async with connect(f"ws://127.0.0.1:{srv.port}/ws") as ws:
                await ws.send(json.dumps({"type": "seek", "index": 20}))
                await ws.send(json.dumps({"type": "overlay", "name": "dominant", "on": True}))
                await recv_until(ws, "dominant", lambda m: m["index"] == 20)
                await ws.send(json.dumps({"type": "dominant_model", "model": "paper"}))
                status = await asyncio.wait_for(recv_until(ws, "status", lambda m: m["message"]), 0.9)
                assert "computing the dominant region (paper model) of frame 20" in status["message"]
                later = []
                while not (later and later[-1]["type"] == "dominant" and later[-1]["model"] == "paper"):
                    later.append(json.loads(await asyncio.wait_for(ws.recv(), 10)))
                assert later[-1]["index"] == 20
                assert {"type": "status", "message": ""} in later  # and the notice is taken down
        finally:
            await srv.close()

    asyncio.run(asyncio.wait_for(go(), 30))
