"""The open intervals of the goal mouth (``shot_target.open_intervals``), compiled (numba, cached).

Seen from ``origin``, each obstacle disc hides the angles within ``asin(radius / distance)`` of
its direction; obstacles farther than the goal line (plus a radius) or behind the origin
(more than 90 degrees plus the half-width off the goal direction) hide nothing. The shadows,
clipped to the mouth, are swept in the order of their starts: a gap opens wherever a start lies
beyond the running maximum of the previous ends (and before the first, after the last). Angles
are measured from the direction of the goal centre, wrapped to [-pi, pi), and returned as world
angles, the widest gap first (stable: equal widths keep their order along the mouth). The work
of a call is a few dozen flops per obstacle; numpy's per-call cost was ten times that.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def _rel(a, ref):
    return (a - ref + math.pi) % (2.0 * math.pi) - math.pi


@numba.njit(cache=True)
def open_intervals(ox, oy, lx, ly, rx, ry, obs, radius):
    """Open intervals (K, 2) [rad] of the mouth from post ``(rx, ry)`` to post ``(lx, ly)`` seen from
    ``(ox, oy)`` past the discs of ``radius`` [m] at ``obs`` (M, 2) [m]."""
    cx, cy = 0.5 * (lx + rx), 0.5 * (ly + ry)
    ref = math.atan2(cy - oy, cx - ox)
    a_r = _rel(math.atan2(ry - oy, rx - ox), ref)
    a_l = _rel(math.atan2(ly - oy, lx - ox), ref)
    lo_g, hi_g = min(a_r, a_l), max(a_r, a_l)
    if hi_g - lo_g <= 0.0:
        return np.zeros((0, 2))
    goal_dist = math.hypot(cx - ox, cy - oy)
    m = obs.shape[0]
    starts = np.empty(m)
    ends = np.empty(m)
    k = 0
    for i in range(m):
        px, py = obs[i, 0] - ox, obs[i, 1] - oy
        d = math.hypot(px, py)
        half = math.asin(min(radius / max(d, 1e-9), 1.0))
        a = _rel(math.atan2(py, px), ref)
        if d < goal_dist + radius and abs(a) < math.pi / 2 + half:
            starts[k] = min(max(a - half, lo_g), hi_g)
            ends[k] = min(max(a + half, lo_g), hi_g)
            k += 1
    order = np.argsort(starts[:k], kind="mergesort")
    gaps = np.empty((k + 1, 2))
    n = 0
    lo = lo_g
    for j in range(k):
        i = order[j]
        if starts[i] - lo > 1e-12:
            gaps[n, 0], gaps[n, 1] = lo + ref, starts[i] + ref
            n += 1
        lo = ends[i] if j == 0 else max(lo, ends[i])
    if hi_g - lo > 1e-12:
        gaps[n, 0], gaps[n, 1] = lo + ref, hi_g + ref
        n += 1
    widths = np.empty(n)
    for j in range(n):
        widths[j] = -(gaps[j, 1] - gaps[j, 0])
    by_width = np.argsort(widths, kind="mergesort")
    out = np.empty((n, 2))
    for j in range(n):
        out[j, 0], out[j, 1] = gaps[by_width[j], 0], gaps[by_width[j], 1]
    return out
