"""Shared fixtures of the viewer's tests: a real recording, written to disk once per session, and a
headless chromium per browser-test module."""

from __future__ import annotations

import sys
from pathlib import Path

import pytest

sys.path.insert(0, str(Path(__file__).parent))

from viewer_browser_util import CHROMIUM_ARGS, chromium_or_skip  # noqa: E402
from viewer_sim_recording import make_recording  # noqa: E402

from sslcombo import recording  # noqa: E402


@pytest.fixture(scope="session")
def sim_doc() -> dict:
    return make_recording()


@pytest.fixture(scope="session")
def recording_file(sim_doc, tmp_path_factory) -> Path:
    return recording.save(sim_doc, tmp_path_factory.mktemp("rec") / "episode.json.gz")


@pytest.fixture(scope="session")
def episode_doc() -> dict:
    """A recording made by the real episode runner: the paper's experiment 1, shortened, seed 1,
    with online adaptation from the nominal models (the episode is the same; its meta has ``adapt``)."""
    from sslcombo.scenario import load_scenario
    from sslcombo.runner.episode import run_episode

    res = run_episode(load_scenario("experiment-1").with_(timeout=2.5), 1, record=True, adapt=True)
    assert res.recording is not None and len(res.recording["frames"]) > 50
    return res.recording


@pytest.fixture(scope="session")
def episode_file(episode_doc, tmp_path_factory) -> Path:
    return recording.save(episode_doc, tmp_path_factory.mktemp("episode") / "experiment-1-seed-1.json.gz")


@pytest.fixture(scope="module")
def browser():
    """One headless chromium for a module's tests (each test opens its own page)."""
    exe = chromium_or_skip()
    from playwright.sync_api import sync_playwright

    with sync_playwright() as pw:
        b = pw.chromium.launch(executable_path=exe, headless=True, args=CHROMIUM_ARGS)
        try:
            yield b
        finally:
            b.close()
