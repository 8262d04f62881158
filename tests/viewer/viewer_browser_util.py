"""Helpers of the browser tests: the viewer server in a background thread, Debian's chromium,
where screenshots go, and the colours the pixel checks compare."""

from __future__ import annotations

import asyncio
import os
import shutil
import threading
from pathlib import Path

import pytest

from sslcombo.viewer.server import ViewerServer

ARTIFACTS = Path(__file__).resolve().parents[2] / "test-artifacts"  #: screenshots of the browser tests
TEAM_RGB = {"blue": (0x1E, 0x5C, 0xFF), "yellow": (0xFF, 0xD6, 0x00)}  #: the robots' fill colours


def close(rgb, want, tol=40) -> bool:
    """Each channel of ``rgb`` within ``tol`` of ``want``."""
    return all(abs(a - b) <= tol for a, b in zip(rgb, want))

CHROMIUM_ARGS = ["--headless", "--no-sandbox", "--disable-gpu", "--disable-quic", "--no-first-run",
                 "--disable-background-networking", "--disable-component-update", "--disable-sync"]


def chromium_or_skip() -> str:
    """Path of Debian's chromium; skip without it, unless SSLCOMBO_REQUIRE_BROWSER=1 (CI): then fail."""
    exe = shutil.which("chromium")
    if exe is None:
        if os.environ.get("SSLCOMBO_REQUIRE_BROWSER") == "1":
            pytest.fail("chromium is required (SSLCOMBO_REQUIRE_BROWSER=1) but not installed: "
                        "apt-get install -y chromium")
        pytest.skip("chromium is not installed (apt-get install -y chromium)")
    try:
        import playwright.sync_api  # noqa: F401
    except ImportError:
        if os.environ.get("SSLCOMBO_REQUIRE_BROWSER") == "1":
            pytest.fail("playwright is required (SSLCOMBO_REQUIRE_BROWSER=1) but not installed")
        pytest.skip("playwright is not installed")
    return exe


class ServerThread:
    """Run a ViewerServer in its own event loop on a daemon thread (playwright's sync API owns the main one)."""

    def __init__(self, **kw):
        self.kw = kw
        self.url: str | None = None
        self.server: ViewerServer | None = None
        self._ready = threading.Event()
        self._error: BaseException | None = None
        self._loop: asyncio.AbstractEventLoop | None = None
        self._stop: asyncio.Event | None = None

    def _main(self) -> None:
        async def go():
            self._loop = asyncio.get_running_loop()
            self._stop = asyncio.Event()
            try:
                self.server = ViewerServer(**self.kw)
                self.url = await self.server.start()
            except BaseException as exc:  # reported to the test thread
                self._error = exc
                self._ready.set()
                return
            self._ready.set()
            await self._stop.wait()
            await self.server.close()

        asyncio.run(go())

    def __enter__(self) -> "ServerThread":
        self._thread = threading.Thread(target=self._main, daemon=True)
        self._thread.start()
        if not self._ready.wait(30):
            raise TimeoutError("the viewer did not start in 30 s")
        if self._error is not None:
            raise self._error
        return self

    def __exit__(self, *exc) -> None:
        if self._loop is not None and self._stop is not None:
            self._loop.call_soon_threadsafe(self._stop.set)
        self._thread.join(10)
