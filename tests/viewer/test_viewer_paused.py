"""The viewer while paused: a new dominant-region model is drawn at once; a trial opens paused on its first frame."""

from __future__ import annotations

import asyncio
import json

import pytest
from websockets.asyncio.client import connect

from sslcombo.viewer.server import ViewerServer
from sslcombo.viewer.sources import RecordingSource

pytestmark = pytest.mark.timeout(60)


async def recv_until(ws, kind: str, pred=lambda m: True, limit: int = 400) -> dict:
    for _ in range(limit):
        m = json.loads(await ws.recv())
        if m["type"] == kind and pred(m):
            return m
    raise AssertionError(f"no {kind!r} message")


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
