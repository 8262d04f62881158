"""What the page's adaptation panel shows: the online adaptation's state in a recording's metadata.

An adapting episode (``run_episode(..., adapt=...)``, ``--adapt``) leaves ``meta["adapt"]`` in its
recording: what the AI had learnt after the episode (the redirect law's normal damping and
tangential keep, each robot's kicker gain, the share of spin the ball keeps, each with its 1-sigma
uncertainty; the ball's fitted friction once there are enough passes; how many kicks were
accepted and rejected over all episodes) and this episode's verdicts (each kick observed: robot,
time, accepted or not, its normalised innovation, the reason of a rejection; kicks not used, by
reason). ``adapt_message`` turns it into what the page may show: finite numbers, short text,
bounded lists, or None when the recording has no adaptation.
"""

from __future__ import annotations

import math

MAX_KICKS = 40  #: verdicts listed at most
MAX_ROBOTS = 16


def _num(v) -> float | None:
    return float(v) if isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) else None


def _pair(v) -> list | None:
    """``[mean, sd]`` with finite numbers (the sd may be missing), else None."""
    if isinstance(v, (list, tuple)) and v and _num(v[0]) is not None:
        return [_num(v[0]), _num(v[1]) if len(v) > 1 else None]
    return None


def _text(v, limit: int = 60) -> str:
    return v[:limit] if isinstance(v, str) else ""


def adapt_message(meta_adapt) -> dict | None:
    """The page's view of ``meta["adapt"]`` (None: not an adapting episode)."""
    if not isinstance(meta_adapt, dict):
        return None
    a = meta_adapt
    gains = a.get("kick_gain") if isinstance(a.get("kick_gain"), dict) else {}
    ball = a.get("ball") if isinstance(a.get("ball"), dict) else None
    kicks = []
    for k in a.get("kicks", ()) if isinstance(a.get("kicks"), list) else ():
        if isinstance(k, dict):
            kicks.append({"robot_id": k.get("robot_id") if isinstance(k.get("robot_id"), int) else None,
                          "t": _num(k.get("t")), "accepted": bool(k.get("accepted")), "nis": _num(k.get("nis")),
                          "reason": _text(k.get("reason"))})
    skipped = a.get("skipped") if isinstance(a.get("skipped"), dict) else {}
    count = (lambda v: v if isinstance(v, int) and not isinstance(v, bool) else None)
    return {
        "normal_damping": _pair(a.get("normal_damping")), "tangential_keep": _pair(a.get("tangential_keep")),
        "kick_gain": {_text(str(r), 8): _pair(v) for r, v in list(gains.items())[:MAX_ROBOTS] if _pair(v)},
        "spin_kept": _pair(a.get("spin_kept")),
        "ball": None if ball is None else {_text(k, 24): _num(v) for k, v in ball.items() if _num(v) is not None},
        "accepted": count(a.get("accepted")), "rejected": count(a.get("rejected")),
        "kicks": kicks[:MAX_KICKS], "kicks_left_out": max(0, len(kicks) - MAX_KICKS),
        "skipped": {_text(k, 40): v for k, v in list(skipped.items())[:20] if count(v) is not None},
    }
