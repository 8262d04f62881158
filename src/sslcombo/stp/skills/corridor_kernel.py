"""Which obstacles lie in a robot's corridor (``motion_step.in_corridor``), compiled (numba, cached).

``near_segment`` marks the points within ``width`` of the segment from ``(ax, ay)`` to ``(bx, by)``:
the point's projection on the segment clamped to its ends, and the distance from there. It runs
once per robot and frame over every other robot, a few flops each.
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True)
def near_segment(ax, ay, bx, by, pts, width):
    """(N,) bool: the points ``pts`` (N, 2) [m] nearer than ``width`` [m] to the segment a-b."""
    abx, aby = bx - ax, by - ay
    den = abx * abx + aby * aby
    out = np.empty(pts.shape[0], dtype=np.bool_)
    for i in range(pts.shape[0]):
        px, py = pts[i, 0] - ax, pts[i, 1] - ay
        t = min(max((px * abx + py * aby) / den, 0.0), 1.0) if den > 1e-12 else 0.0
        out[i] = math.hypot(px - t * abx, py - t * aby) < width
    return out
