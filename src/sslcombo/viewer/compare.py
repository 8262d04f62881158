"""Comparing the trials of one run: their ball paths by outcome, and where the failures happen.

``compare_message(trials, run)`` reads the recorded trials of run ``run`` (a results folder's
``Trial`` objects, see ``results``; trials without a recording are counted, not re-run: a run of
hundreds would take minutes) and gives the page:

- ``paths``: each recorded trial's ball path (at most ``PATH_POINTS`` points) and its class;
- ``points``: for each failed trial, where the play broke (``failure_point``);
- ``heat``: those points counted on a grid of ``HEAT_CELL`` [m] over the field.

Where the play broke, by class (roles as in ``series.roles_of``): ``intercepted``: where an
opponent first touched the ball; ``saved`` and ``wide``: where C shot; ``missed_redirect``:
where the ball passed closest to C's kicker after B met it ("C missed"), or, when B never met
it, closest to B's kicker ("B missed"); ``timeout``: where the ball was at the end. For every
trial in which B met the ball, ``met`` holds where (the "B met the ball" layer).
"""

from __future__ import annotations

import math

from ..errors import ConfigError
from .robots import team_profiles
from .series import roles_of
from .sources import RecordingSource

PATH_POINTS = 120  #: ball path points per trial sent to the page
HEAT_CELL = 0.2  #: [m] heat-map cell
MAX_COMPARED = 300  #: recorded trials read per comparison


def _contacts(events, team: str, rid: int):
    return [e for e in events if isinstance(e, dict) and e.get("kind") in ("kick", "touch") and e.get("team") == team
            and e.get("robot_id", e.get("id")) == rid and isinstance(e.get("detail", {}).get("pos"), list)]


def _kicker(r: dict, offset: float) -> tuple[float, float]:
    return r["x"] + offset * math.cos(r["theta"]), r["y"] + offset * math.sin(r["theta"])


def _closest(frames, rid: int, offset: float, after: float) -> tuple[float, float] | None:
    """The ball's position where it passed closest to robot ``rid``'s kicker after time ``after``."""
    best, where = math.inf, None
    for fr in frames:
        b = fr.get("ball")
        if fr["t"] < after or b is None:
            continue
        r = next((r for r in fr["robots"] if r["team"] == "blue" and r["id"] == rid), None)
        if r is None:
            continue
        kx, ky = _kicker(r, offset)
        d = math.hypot(b["x"] - kx, b["y"] - ky)
        if d < best:
            best, where = d, (b["x"], b["y"])
    return where


def failure_point(doc_frames: list, events: list, cls: str, roles: dict, offset: float) -> tuple[str, list] | None:
    """(what, [x, y]) of where a failed trial broke (see the module's docstring), or None."""
    ids = {role: int(key.split(":")[1]) for key, role in roles.items()}
    if cls == "intercepted":
        touch = next((e for e in events if isinstance(e, dict) and e.get("team") == "yellow"
                      and e.get("kind") in ("kick", "touch") and isinstance(e.get("detail", {}).get("pos"), list)), None)
        return ("intercepted", touch["detail"]["pos"][:2]) if touch else None
    if cls in ("saved", "wide") and "C" in ids:
        shot = _contacts(events, "blue", ids["C"])
        return ("C shot", shot[0]["detail"]["pos"][:2]) if shot else None
    if cls == "missed_redirect" and "B" in ids:
        met = _contacts(events, "blue", ids["B"])
        if met and "C" in ids:
            p = _closest(doc_frames, ids["C"], offset, met[0]["t"])
            return ("C missed", list(p)) if p else None
        p = _closest(doc_frames, ids["B"], offset, 0.0)
        return ("B missed", list(p)) if p else None
    if cls == "timeout":
        b = next((fr["ball"] for fr in reversed(doc_frames) if fr.get("ball")), None)
        return ("timeout", [b["x"], b["y"]]) if b else None
    return None


def compare_message(trials, run: str) -> dict:
    """The page's ``compare`` message for the trials of ``run`` (ids ``<run>/<n>``)."""
    chosen = [t for t in trials if t.id.rsplit("/", 1)[0] == run and not t.id.startswith("file:")]
    if not chosen:
        raise ConfigError(f"no trials of run {run!r} in this folder")
    recorded = [t for t in chosen if t.recording is not None][:MAX_COMPARED]
    paths, points, met, field = [], [], [], None
    for t in recorded:
        tl = RecordingSource(t.recording).open()
        field = field or tl.field
        frames = [tl.frame(i) for i in range(tl.first, tl.last + 1)]
        step = max(1, math.ceil(len(frames) / PATH_POINTS))
        path = [[round(fr["ball"]["x"], 3), round(fr["ball"]["y"], 3)] for fr in frames[::step] if fr.get("ball")]
        paths.append({"id": t.id, "outcome": t.outcome, "points": path})
        roles = roles_of(tl.meta)
        kicker_offset = team_profiles(tl.meta)[0].kicker_offset
        b = next((int(k.split(":")[1]) for k, r in roles.items() if r == "B"), None)
        contact = _contacts(tl.events, "blue", b) if b is not None else []
        if contact:
            met.append({"id": t.id, "outcome": t.outcome, "p": [round(v, 3) for v in contact[0]["detail"]["pos"][:2]]})
        if t.outcome != "success":
            fp = failure_point(frames, tl.events, t.outcome, roles, kicker_offset)
            if fp is not None:
                points.append({"id": t.id, "outcome": t.outcome, "what": fp[0], "p": [round(v, 3) for v in fp[1]]})
    counts: dict[str, int] = {}
    for t in chosen:
        counts[t.outcome] = counts.get(t.outcome, 0) + 1
    return {"type": "compare", "run": run, "trials": len(chosen), "recorded": len(recorded), "counts": counts,
            "paths": paths, "points": points, "met": met, "heat": heat(points, field)}


def heat(points: list[dict], field: dict | None) -> dict:
    """Failure points counted in ``HEAT_CELL`` cells over the field (row-major from the lower left)."""
    L = (field or {}).get("length", 6.0) / 2 + (field or {}).get("boundary", 0.0)
    W = (field or {}).get("width", 4.0) / 2 + (field or {}).get("boundary", 0.0)
    nx, ny = max(1, math.ceil(2 * L / HEAT_CELL)), max(1, math.ceil(2 * W / HEAT_CELL))
    counts = [0] * (nx * ny)
    for pt in points:
        i = min(nx - 1, max(0, int((pt["p"][0] + L) / HEAT_CELL)))
        j = min(ny - 1, max(0, int((pt["p"][1] + W) / HEAT_CELL)))
        counts[j * nx + i] += 1
    return {"x0": -L, "y0": -W, "cell": HEAT_CELL, "nx": nx, "ny": ny, "counts": counts, "max": max(counts, default=0)}
