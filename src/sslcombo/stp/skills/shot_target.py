"""Where to shoot: the open angular intervals of the goal mouth, and the best point in them.

Seen from the ball, each obstacle (goalkeeper, defenders) hides an angular interval of the
goal mouth: its centre direction +- asin((robot radius + ball radius) / distance). The open
intervals are what is left of the mouth between the posts; the shot aims at the middle of the
widest one (the sweep: ``shot_kernels``).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ...errors import InputError
from ...geometry.field import Field
from .base import require_point
from .shot_kernels import open_intervals as _open_intervals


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

    The sweep is compiled (``shot_kernels.open_intervals``).
    """
    o = require_point("shot origin", origin)
    lp = require_point("left post", left_post)
    rp = require_point("right post", right_post)
    obs = np.ascontiguousarray(obstacles, dtype=float).reshape(-1, 2)
    if not np.isfinite(obs).all():
        raise InputError(f"shot obstacles must be finite positions, got {obstacles!r}")
    if not (math.isfinite(obstacle_radius) and obstacle_radius >= 0):
        raise InputError(f"obstacle radius must be a finite number >= 0 m, got {obstacle_radius!r}")
    return _open_intervals(float(o[0]), float(o[1]), float(lp[0]), float(lp[1]), float(rp[0]), float(rp[1]), obs,
                           float(obstacle_radius))


def best_shot(field: Field, origin, obstacles, obstacle_radius: float, post_margin: float = 0.0) -> ShotChoice:
    """The widest open interval of the goal we attack (+x) seen from ``origin`` and its middle.

    ``post_margin`` [m] shrinks the mouth at each post (a ball aimed at the post bounces out).
    When the mouth is fully closed the aim point is the goal centre and ``width`` is 0.
    """
    o = require_point("shot origin", origin)
    right, left = field.their_goal_posts()
    m = min(max(post_margin, 0.0), 0.49 * field.goal_width)
    right = np.array([right[0] + 0.0, right[1] + m])
    left = np.array([left[0] - 0.0, left[1] - m])
    iv = open_intervals(o, left, right, obstacles, obstacle_radius)
    x_goal = field.half_length
    ox, oy = float(o[0]), float(o[1])

    def on_goal_line(angle: float) -> np.ndarray:
        c, s = math.cos(angle), math.sin(angle)
        if c <= 1e-9:  # looking away from the goal line: project on it anyway
            return np.array([x_goal, oy])
        return np.array([x_goal, oy + (x_goal - ox) * s / c])

    if iv.shape[0] == 0:
        centre = field.their_goal
        return ShotChoice(o, centre, (0.0, 0.0), 0.0, (centre, centre), ())
    ivs = tuple(map(tuple, iv.tolist()))
    lo, hi = ivs[0]
    mid = 0.5 * (lo + hi)
    return ShotChoice(o, on_goal_line(mid), (lo, hi), hi - lo, (on_goal_line(lo), on_goal_line(hi)), ivs)
