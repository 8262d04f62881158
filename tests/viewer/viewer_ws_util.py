"""Helper of the viewer's websocket tests: read messages until one of a kind arrives."""

from __future__ import annotations

import json


async def recv_until(ws, kind: str, pred=lambda m: True, limit: int = 400) -> dict:
    """The first message of type ``kind`` satisfying ``pred`` within ``limit`` messages."""
    for _ in range(limit):
        m = json.loads(await ws.recv())
        if m["type"] == kind and pred(m):
            return m
    raise AssertionError(f"no {kind!r} message")
