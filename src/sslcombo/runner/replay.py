"""Replaying a recorded episode: re-run its scenario and seed, and compare the two recordings.

A recording's ``meta`` holds the scenario as a table that ``sslcombo.scenario.parse`` reads back
(``meta["scenario_table"]``, the exact headings in ``meta["scenario_thetas"]``) and the seed, so a
recording replays even when its scenario file is gone. The simulator and the AI are deterministic for a given seed, so the
replay must give the same recording, frame by frame (compared as JSON, as it is stored).
"""

from __future__ import annotations

import json
import math
from dataclasses import dataclass
from pathlib import Path

from .. import recording as rec
from ..scenario import Scenario, parse, with_thetas
from .episode import run_episode


def scenario_of(doc: dict) -> Scenario:
    """The scenario a recording was made from."""
    meta = doc.get("meta", {})
    table = meta.get("scenario_table")
    if not isinstance(table, dict):
        raise rec.RecordingError("recording meta has no 'scenario_table'; it was not made by the episode runner")
    s = parse(table, source=str(meta.get("scenario_source") or "<recording>"))
    exact = meta.get("scenario_thetas")
    if isinstance(exact, dict):  # headings in radians exactly as run (theta_deg may round by an ulp)
        s = with_thetas(s, exact)
    return s


@dataclass(frozen=True, slots=True)
class ReplayCheck:
    """The result of replaying a recording."""

    identical: bool
    frames: int  #: frames in the original
    first_difference: int | None  #: index of the first frame that differs (None: none, or lengths differ only)
    detail: str  #: what differs, for a person


def _non_finite(x, where: str) -> tuple[str, float] | None:
    """(where, value) of the first NaN or infinity in ``x`` (where: ``frames[5].ball.x``), or None."""
    if isinstance(x, float) and not math.isfinite(x):
        return where, x
    items = x.items() if isinstance(x, dict) else enumerate(x) if isinstance(x, list) else ()
    for k, v in items:
        found = _non_finite(v, f"{where}.{k}" if isinstance(k, str) else f"{where}[{k}]")
        if found:
            return found
    return None


def check_finite(doc: dict) -> dict:
    """``doc`` if every number in it is finite, else RecordingError naming the first bad value."""
    for key in ("meta", "field", "frames", "events"):
        found = _non_finite(doc.get(key), key)
        if found is not None:
            raise rec.RecordingError(f"{found[0]} is {found[1]!r}: a recording holds only finite numbers "
                                     f"(this one was not written by sslcombo, or was edited)")
    return doc


def _canon(x) -> str:
    return json.dumps(x, separators=(",", ":"), sort_keys=True, allow_nan=False)


def compare(a: dict, b: dict) -> ReplayCheck:
    """Compare two recordings as stored (JSON), ignoring the sslcombo version in meta."""
    fa, fb = a["frames"], b["frames"]
    for i, (x, y) in enumerate(zip(fa, fb)):
        if _canon(x) != _canon(y):
            keys = sorted(k for k in set(x) | set(y) if _canon(x.get(k)) != _canon(y.get(k)))
            return ReplayCheck(False, len(fa), i, f"frame {i} (t = {x.get('t')}) differs in {keys}")
    if len(fa) != len(fb):
        return ReplayCheck(False, len(fa), min(len(fa), len(fb)), f"{len(fa)} frames recorded, {len(fb)} replayed")
    if _canon(a["events"]) != _canon(b["events"]):
        return ReplayCheck(False, len(fa), None, "the events differ")
    ma = {k: v for k, v in a["meta"].items() if k != "sslcombo"}
    mb = {k: v for k, v in b["meta"].items() if k != "sslcombo"}
    if _canon(ma) != _canon(mb):
        keys = sorted(k for k in set(ma) | set(mb) if _canon(ma.get(k)) != _canon(mb.get(k)))
        return ReplayCheck(False, len(fa), None, f"meta differs in {keys}")
    return ReplayCheck(True, len(fa), None, "identical")


def replay(doc_or_path: dict | str | Path):
    """Re-run a recording's scenario and seed; returns ``(EpisodeResult, ReplayCheck)``."""
    doc = rec.load(doc_or_path) if isinstance(doc_or_path, (str, Path)) else rec.validate(doc_or_path)
    doc = json.loads(_canon(check_finite(doc)))  # compare what would be stored
    meta = doc["meta"]
    seed = meta.get("seed")
    if isinstance(seed, bool) or not isinstance(seed, int):
        raise rec.RecordingError(f"recording meta seed must be an integer, got {seed!r}")
    plant_seed = meta.get("plant_seed")
    if plant_seed is not None and (isinstance(plant_seed, bool) or not isinstance(plant_seed, int)):
        raise rec.RecordingError(f"recording meta plant_seed must be an integer or null, got {plant_seed!r}")
    result = run_episode(scenario_of(doc), seed, record=True, plant_seed=plant_seed)
    again = json.loads(_canon(result.recording))
    return result, compare(doc, again)
