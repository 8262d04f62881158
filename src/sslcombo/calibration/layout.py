"""Where the routine puts robots and the ball on the field: lanes for kicks, steps and redirects.

Everything stays inside the *ball area* (the field lines less a margin: the ball is tracked only
there, away from goals and walls); robots not taking part are parked in the run-off beside the
touch lines, where no tracked ball can reach them (or just inside the lines when the run-off is
too narrow, with the ball area shrunk to clear them).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..geometry.field import Field

BALL_MARGIN = 0.12  #: [m] the ball area's margin inside the field lines
ROBOT_GAP = 0.05  #: [m] between parked robots
KICK_GAP = 0.002  #: [m] between the kicker face and a ball placed at it


@dataclass(frozen=True, slots=True)
class Area:
    """The field as the routine uses it."""

    hx: float  #: [m] the ball area is |x| <= hx, |y| <= hy
    hy: float
    rx: float  #: [m] robot centres must stay within |x| <= rx, |y| <= ry
    ry: float
    parking: tuple[tuple[float, float], ...]  #: [m] parking spots (robot centres)
    ball_park: tuple[float, float]  #: [m] where the ball waits when no trial uses it

    def inside(self, p, margin: float = 0.0) -> bool:
        return abs(p[0]) <= self.hx - margin and abs(p[1]) <= self.hy - margin


def area_of(field: Field, robot_radius: float, ball_radius: float) -> Area:
    """The ball area, robot bounds and parking spots of ``field``."""
    rx = field.half_length + field.boundary - robot_radius - 0.01
    ry = field.half_width + field.boundary - robot_radius - 0.01
    park_y = ry
    hy = min(field.half_width - BALL_MARGIN, park_y - robot_radius - ball_radius - 0.05)
    hx = field.half_length - BALL_MARGIN
    if hx < 1.0 or hy < 0.6:
        raise ConfigError(f"field {field.name!r} is too small to calibrate on: ball area {2 * hx:.2f} x {2 * hy:.2f} m, "
                          f"expected at least 2 x 1.2 m")
    step = 2 * robot_radius + ROBOT_GAP
    xs = np.arange(-rx + robot_radius, rx - robot_radius + 1e-9, step)
    spots = tuple((float(x), s * park_y) for s in (1.0, -1.0) for x in xs)
    ball_park = (float(-rx + 0.01), float(park_y))
    return Area(hx, hy, rx, ry, spots[1:], ball_park)


def parked(area: Area, keys, busy=()) -> dict:
    """Parking poses for the robots ``keys`` (x, y, theta), skipping spots within 0.3 m of ``busy`` points."""
    spots = [s for s in area.parking if all(math.dist(s, b) > 0.3 for b in busy)]
    if len(spots) < len(keys):
        raise ConfigError(f"not enough parking spots for {len(keys)} robots on this field")
    return {k: (spots[i][0], spots[i][1], 0.0) for i, k in enumerate(keys)}


def ball_at_kicker(pose, kicker_offset: float, ball_radius: float) -> tuple[float, float]:
    """[m] the ball's centre just in front of the kicker of a robot at ``pose`` (x, y, theta)."""
    x, y, th = pose
    d = kicker_offset + ball_radius + KICK_GAP
    return (x + d * math.cos(th), y + d * math.sin(th))


def kick_lane(area: Area, index: int, kicker_offset: float, ball_radius: float):
    """(robot pose, ball position, free length [m]) of straight kick ``index``: corner to opposite corner."""
    sx, sy = ((-1, -1), (1, 1), (-1, 1), (1, -1))[index % 4]
    d = kicker_offset + ball_radius + KICK_GAP
    th = math.atan2(-sy * area.hy, -sx * area.hx)
    bx, by = sx * (area.hx - 0.03), sy * (area.hy - 0.03)
    pose = (bx - d * math.cos(th), by - d * math.sin(th), th)
    return pose, (bx, by), 2 * math.hypot(area.hx - 0.03, area.hy - 0.03)


def step_cells(area: Area, n: int, reach: float) -> list[tuple[float, float]]:
    """[m] start points of ``n`` robots' step responses, each with ``reach`` [m] of room every way."""
    cell = 2 * reach + 0.35
    nx = max(1, int((2 * area.rx) // cell))
    ny = max(1, int((2 * min(area.ry, area.hy)) // cell))
    xs = (np.arange(nx) - (nx - 1) / 2) * cell
    ys = (np.arange(ny) - (ny - 1) / 2) * cell
    cells = [(float(x), float(y)) for y in ys for x in xs]
    return cells[:n] if len(cells) >= n else cells


@dataclass(frozen=True, slots=True)
class RedirectLayout:
    """Poses of one redirect: the passer, the redirecting robot, the ball at the passer's kicker."""

    passer: tuple[float, float, float]
    robot: tuple[float, float, float]
    ball: tuple[float, float]
    out_room: float  #: [m] free length along the intended outgoing direction


def redirect_layout(area: Area, redirect_angle: float, heading_offset: float, distance: float, out_length: float,
                    geometry: tuple[float, float, float], rng: np.random.Generator) -> RedirectLayout | None:
    """A layout for a redirect of ``redirect_angle`` [rad] (reversed incoming ball to outgoing direction).

    ``heading_offset`` [rad]: the kicker normal's angle from the outgoing direction, towards the
    incoming ball; ``distance`` [m]: from the ball's start to the contact point; ``out_length``
    [m]: room wanted along the outgoing direction (shortened down to half if nothing fits);
    ``geometry``: robot radius, kicker offset, ball radius [m]. None if nothing fits.
    """
    radius, ko, rb = geometry
    turn = 1.0 if rng.random() < 0.5 else -1.0
    back = np.array([math.cos(turn * redirect_angle), math.sin(turn * redirect_angle)])  # towards the passer
    n = np.array([math.cos(turn * heading_offset), math.sin(turn * heading_offset)])
    q = np.zeros(2)  # the ball's centre at contact; the outgoing direction is +x in this frame
    start = q + distance * back
    face = ko + rb + KICK_GAP
    passer = start + face * back
    robot = q - (ko + rb) * n
    for length in (out_length, 0.8 * out_length, 0.65 * out_length, 0.5 * out_length):
        options = []
        for alpha in np.radians(np.arange(0.0, 360.0, 10.0)):
            c, s = math.cos(alpha), math.sin(alpha)
            rot = np.array([[c, -s], [s, c]])
            ball_pts = (rot @ np.stack([q, q + [length, 0.0], start]).T).T
            robot_pts = (rot @ np.stack([passer, robot]).T).T
            lo = np.maximum((-area.hx, -area.hy) - ball_pts.min(axis=0), (-area.rx, -area.ry) - robot_pts.min(axis=0))
            hi = np.minimum((area.hx, area.hy) - ball_pts.max(axis=0), (area.rx, area.ry) - robot_pts.max(axis=0))
            if np.all(hi > lo):
                end = rot @ np.array([length, 0.0])
                p = robot_pts[0]
                t = float(np.clip(p @ end / (end @ end), 0.0, 1.0))
                if np.linalg.norm(p - t * end) > radius + rb + 0.05:
                    options.append((alpha, lo, hi))
        if options:
            alpha, lo, hi = options[int(rng.integers(len(options)))]
            shift = lo + (hi - lo) * rng.uniform(0.3, 0.7, 2)
            c, s = math.cos(alpha), math.sin(alpha)
            rot = np.array([[c, -s], [s, c]])
            P = rot @ passer + shift
            R = rot @ robot + shift
            B = rot @ start + shift
            th_p = alpha + math.atan2(-back[1], -back[0])
            th_r = alpha + math.atan2(n[1], n[0])
            return RedirectLayout((float(P[0]), float(P[1]), math.remainder(th_p, 2 * math.pi)),
                                  (float(R[0]), float(R[1]), math.remainder(th_r, 2 * math.pi)),
                                  (float(B[0]), float(B[1])), float(length))
    return None
