"""Where to shoot: the open angular intervals of the goal mouth, and the best point in them.

Seen from the ball, each obstacle (goalkeeper, defenders) hides an angular interval of the
goal mouth: its centre direction +- asin((robot radius + ball radius) / distance). The open
intervals are what is left of the mouth between the posts; the shot aims at the middle of the
widest one: the shadows sorted by their start, and the gaps between the running maximum
of their ends and the next start.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...geometry.field import Field
from .base import require_point


@dataclass(frozen=True, slots=True)
class ShotChoice:
    """The best shot at the goal mouth from ``origin``."""

    origin: np.ndarray  #: [m] (2,) where the ball is
    point: np.ndarray  #: [m] (2,) aim point on the goal line (middle of the widest open interval)
    interval: tuple[float, float]  #: [rad] world angles (low, high) of the widest open interval
    width: float  #: [rad] its angular width (0: the mouth is closed)
    edges: tuple[np.ndarray, np.ndarray]  #: [m] the interval's ends on the goal line
    open_intervals: tuple[tuple[float, float], ...]  #: [rad] every open interval, widest first

    @property
    def open(self) -> bool:
        return self.width > 0.0


def open_intervals(origin, left_post, right_post, obstacles, obstacle_radius: float) -> np.ndarray:
    """Open angular intervals [rad] (K, 2) of the segment right_post->left_post seen from origin.

    Angles are world angles, returned sorted by width, widest first. ``obstacles`` (M, 2) are
    discs of ``obstacle_radius`` [m]; only those nearer than the goal line matter.

    The angles, distances and half-widths are numpy's (one ufunc call each over the obstacles,
    as numpy rounds them); the sweep over the few shadows is plain float arithmetic, which gives
    numpy's vectorised results bit for bit at a fraction of its per-call cost.
    """
    o = require_point("shot origin", origin)
    lp = require_point("left post", left_post)
    rp = require_point("right post", right_post)
    obs = np.asarray(obstacles, dtype=float).reshape(-1, 2)
    if not np.all(np.isfinite(obs)):
        raise InputError(f"shot obstacles must be finite positions, got {obstacles!r}")
    if not (math.isfinite(obstacle_radius) and obstacle_radius >= 0):
        raise InputError(f"obstacle radius must be a finite number >= 0 m, got {obstacle_radius!r}")
    ox, oy = float(o[0]), float(o[1])
    cx, cy = 0.5 * (float(lp[0]) + float(rp[0])), 0.5 * (float(lp[1]) + float(rp[1]))
    ref = math.atan2(cy - oy, cx - ox)  # angles relative to the goal centre
    two_pi = 2 * math.pi

    def rel(a: float) -> float:  # np.remainder's floored modulo is Python's %
        return (a - ref + math.pi) % two_pi - math.pi

    a_r = rel(float(np.arctan2(float(rp[1]) - oy, float(rp[0]) - ox)))
    a_l = rel(float(np.arctan2(float(lp[1]) - oy, float(lp[0]) - ox)))
    lo_g, hi_g = min(a_r, a_l), max(a_r, a_l)
    if hi_g - lo_g <= 0.0:
        return np.zeros((0, 2))
    goal_dist = float(np.hypot(cx - ox, cy - oy))
    shadows = []  # (start, end) of each shadow in the mouth
    if obs.shape[0]:
        rx, ry = obs[:, 0] - ox, obs[:, 1] - oy
        dist = np.hypot(rx, ry)
        half = np.arcsin(np.clip(obstacle_radius / np.maximum(dist, 1e-9), 0.0, 1.0)).tolist()
        ang = np.arctan2(ry, rx).tolist()
        reach_max = goal_dist + obstacle_radius
        for d, h, a in zip(dist.tolist(), half, ang):
            a = rel(a)
            if d < reach_max and abs(a) < math.pi / 2 + h:
                shadows.append((min(max(a - h, lo_g), hi_g), min(max(a + h, lo_g), hi_g)))
        shadows.sort(key=lambda se: se[0])  # stable, as numpy's stable argsort
    # gaps: before the first shadow, between shadows (start > running max of previous ends), after
    gaps = []
    lo, reach = lo_g, None
    for start, end in shadows:
        if start - lo > 1e-12:
            gaps.append((lo + ref, start + ref))
        reach = end if reach is None else max(reach, end)
        lo = reach
    if hi_g - lo > 1e-12:
        gaps.append((lo + ref, hi_g + ref))
    gaps.sort(key=lambda g: -(g[1] - g[0]))
    return np.array(gaps, dtype=float).reshape(-1, 2)


def best_shot(field: Field, origin, obstacles, obstacle_radius: float, post_margin: float = 0.0) -> ShotChoice:
    """The widest open interval of the goal we attack (+x) seen from ``origin`` and its middle.

    ``post_margin`` [m] shrinks the mouth at each post (a ball aimed at the post bounces out).
    When the mouth is fully closed the aim point is the goal centre and ``width`` is 0.
    """
    o = require_point("shot origin", origin)
    right, left = field.their_goal_posts()
    m = min(max(post_margin, 0.0), 0.49 * field.goal_width)
    right = right + np.array([0.0, m])
    left = left - np.array([0.0, m])
    iv = open_intervals(o, left, right, obstacles, obstacle_radius)
    x_goal = field.half_length

    def on_goal_line(angle: float) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        if c <= 1e-9:  # looking away from the goal line: project on it anyway
            return np.array([x_goal, o[1]])
        return np.array([x_goal, o[1] + (x_goal - o[0]) * s / c])

    if iv.shape[0] == 0:
        centre = field.their_goal
        return ShotChoice(o, centre, (0.0, 0.0), 0.0, (centre, centre), ())
    lo, hi = float(iv[0, 0]), float(iv[0, 1])
    mid = 0.5 * (lo + hi)
    return ShotChoice(o, on_goal_line(mid), (lo, hi), hi - lo, (on_goal_line(lo), on_goal_line(hi)),
                      tuple((float(a), float(b)) for a, b in iv))
