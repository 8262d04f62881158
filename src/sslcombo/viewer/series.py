"""What the page plots under the field and marks on its timeline, worked out once per timeline.

``series_message(tl)`` turns a complete timeline into one ``series`` message:

- ``t``, ``index``: the time [s] and the frame index of every sample (every frame, or every
  ``k``-th one when there are more than ``MAX_SAMPLES``);
- ``ball_speed`` [m/s]; ``speeds``: each robot's speed [m/s] by ``"team:id"`` (the recording's
  velocity, else differences of positions); ``limits``: each team's speed limit [m/s] from its
  profile; ``kicker_distance``: distance [m] of the ball to the kicker face of B and C (the
  roles of the scenario, see ``roles_of``);
- ``ball``, ``robots``: positions [m] per sample, for the trails;
- ``states``: runs of the play's state (``play`` / ``step``) and of each of our robots' tactic,
  as ``[first sample, last sample, name]``;
- ``markers``: the recording's kicks, touches, goals (and balls out) and the play's phase
  changes, each ``{t, index, kind, label}``, in time order, for the timeline and its keyboard jumps.

Roles: the episode runner gives our robots A, B and C the ids ``runner.setup.ROLE_IDS`` and keeps
the scenario's roles in ``meta["scenario_table"]["robots"]``; other recordings have no roles.
"""

from __future__ import annotations

import math

from .robots import team_profiles
from .timeline import Timeline

MAX_SAMPLES = 1500  #: samples per series (a longer timeline is thinned evenly)
MARKER_EVENTS = {"kick": "kick", "touch": "touch", "goal": "goal", "out": "out"}


def roles_of(meta: dict) -> dict[str, str]:
    """``{"blue:1": "B", ...}``: our robots' scenario roles, when the recording names them."""
    from ..runner.setup import ROLE_IDS

    table = meta.get("scenario_table") if isinstance(meta, dict) else None
    robots = table.get("robots") if isinstance(table, dict) else None
    if not isinstance(robots, dict):
        return {}
    return {f"blue:{ROLE_IDS[r]}": r for r in robots if r in ROLE_IDS}


def _r(v: float, nd: int = 3) -> float | None:
    return round(v, nd) if isinstance(v, (int, float)) and math.isfinite(v) else None


def _speed(obj: dict, prev: dict | None, dt: float) -> float | None:
    if obj is None:
        return None
    if isinstance(obj.get("vx"), (int, float)) and isinstance(obj.get("vy"), (int, float)):
        return math.hypot(obj["vx"], obj["vy"])
    if prev is None or dt <= 0:
        return None
    return math.hypot(obj["x"] - prev["x"], obj["y"] - prev["y"]) / dt


def _runs(values: list, first: int = 0) -> list[list]:
    """``[[start, end, value], ...]`` of equal neighbours in ``values`` (empty values skipped)."""
    out = []
    for i, v in enumerate(values):
        if out and out[-1][2] == v:
            out[-1][1] = i + first
        elif v:
            out.append([i + first, i + first, v])
    return out


def series_message(tl: Timeline, kicker_offset: float) -> dict:
    """The page's ``series`` message for a complete timeline (see the module's docstring)."""
    first, last = tl.first, tl.last
    step = max(1, math.ceil((last - first + 1) / MAX_SAMPLES))
    idx = list(range(first, last + 1, step))
    if idx and idx[-1] != last:
        idx.append(last)
    roles = roles_of(tl.meta)
    by_role = {v: k for k, v in roles.items()}
    ours, theirs = team_profiles(tl.meta)
    t, ball_speed, ball_xy = [], [], []
    speeds: dict[str, list] = {}
    robots_xy: dict[str, list] = {}
    kicker: dict[str, list] = {r: [] for r in ("B", "C") if r in by_role}
    play, tactics = [], {}
    prev_ball, prev_robots, prev_t = None, {}, None
    for n, i in enumerate(idx):
        fr = tl.frame(i)
        ti = float(fr["t"])
        dt = ti - prev_t if prev_t is not None else 0.0
        t.append(round(ti, 4))
        ball = fr.get("ball")
        ball_speed.append(_r(_speed(ball, prev_ball, dt)) if ball else None)
        ball_xy.append([_r(ball["x"]), _r(ball["y"])] if ball else None)
        here = {}
        for r in fr["robots"]:
            key = f"{r['team']}:{r['id']}"
            here[key] = r
            speeds.setdefault(key, [None] * n).append(_r(_speed(r, prev_robots.get(key), dt)))
            robots_xy.setdefault(key, [None] * n).append([_r(r["x"]), _r(r["y"])])
        for key in speeds:
            if len(speeds[key]) < n + 1:  # not seen in this frame
                speeds[key].append(None)
                robots_xy[key].append(None)
        for role, series in kicker.items():
            r = here.get(by_role[role])
            if r is None or ball is None:
                series.append(None)
                continue
            fx = r["x"] + kicker_offset * math.cos(r["theta"])
            fy = r["y"] + kicker_offset * math.sin(r["theta"])
            series.append(_r(math.hypot(ball["x"] - fx, ball["y"] - fy)))
        state = " / ".join(str(x) for x in (fr.get("play"), fr.get("step")) if isinstance(x, str) and x)
        play.append(state)
        tacs = fr.get("tactics") if isinstance(fr.get("tactics"), dict) else {}
        for key, role in roles.items():
            tactics.setdefault(role, []).append(str(tacs.get(key, ""))[:40])
        prev_ball, prev_robots, prev_t = ball, here, ti
    states = {"play": _runs(play), **{f"{role} tactic": _runs(v) for role, v in sorted(tactics.items())}}
    return {"type": "series", "t": t, "index": idx, "ball_speed": ball_speed, "speeds": speeds,
            "limits": {"blue": ours.max_speed, "yellow": theirs.max_speed}, "kicker_distance": kicker,
            "ball": ball_xy, "robots": robots_xy, "states": states, "roles": roles,
            "markers": markers(tl, roles, idx, play)}


def markers(tl: Timeline, roles: dict[str, str], idx: list[int], play: list[str]) -> list[dict]:
    """Kicks, touches, goals, balls out and phase changes, in time order (see the module's docstring)."""
    out = []
    for e in tl.events:
        if not isinstance(e, dict) or e.get("kind") not in MARKER_EVENTS or not isinstance(e.get("t"), (int, float)):
            continue
        if not math.isfinite(e["t"]):
            continue
        key = f"{e.get('team')}:{e.get('robot_id', e.get('id'))}"
        who = roles.get(key) or (key if e.get("team") else "")
        kind = MARKER_EVENTS[e["kind"]]
        label = f"{kind} {who}".strip() if kind != "goal" else f"goal {e.get('team') or ''}".strip()
        out.append({"t": round(float(e["t"]), 4), "index": tl.index_at(float(e["t"])), "kind": kind, "label": label})
    for n in range(1, len(play)):
        if play[n] != play[n - 1] and play[n]:
            fr_t = tl.time(idx[n])
            out.append({"t": round(fr_t, 4), "index": idx[n], "kind": "phase", "label": play[n]})
    out.sort(key=lambda m: (m["t"], m["kind"]))
    return out
