"""Where A, B and C stand in an episode of the gym environments, drawn from one generator.

A layout is the geometry of the 1-2-3 shoot's triangle (``experiments.arrangement``'s words):
the redirect angle at B between B->A (where the pass comes from) and B->C (where B kicks it),
and the two legs A-B and B-C. The ranges are those of our studies: angles 20-120 deg (the angle
sweep's range without the near-straight-back kicks below 20 deg), the pass A-B over the distance
sweep's 0.6-2.4 m, the leg B-C around the experiments' 1.3 m. ``draw_redirect`` puts B anywhere on
the field with C in any direction; ``draw_123`` puts C where it can shoot (in front of the goal
we attack, outside its defence area) and B around it. A draw that leaves the field, enters a
defence area, puts two robots too close or a robot on a pass or shot line is drawn again.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..geometry.field import Field

ROBOT_GAP = 0.4  #: [m] the least distance between two of A, B, C
LINE_GAP = 0.2  #: [m] the least distance of a robot from a pass or shot line it is not on
DRAWS = 1000  #: layouts tried before giving up


@dataclass(frozen=True, slots=True)
class LayoutRanges:
    """The ranges a layout is drawn from (uniformly). Angles [deg], lengths [m], times [s]."""

    angle_deg: tuple[float, float] = (20.0, 120.0)  #: redirect angle at B
    pass_ab: tuple[float, float] = (0.6, 2.4)  #: [m] A-B
    pass_bc: tuple[float, float] = (1.0, 1.6)  #: [m] B-C
    margin: float = 0.25  #: [m] robots stay this far inside the field lines
    pass_delay: tuple[float, float] = (0.2, 0.8)  #: [s] A waits this long before it lines up and passes

    def __post_init__(self) -> None:
        for key in ("angle_deg", "pass_ab", "pass_bc", "pass_delay"):
            lo_hi = getattr(self, key)
            ok = (isinstance(lo_hi, (tuple, list)) and len(lo_hi) == 2
                  and all(isinstance(v, (int, float)) and math.isfinite(v) for v in lo_hi) and 0 <= lo_hi[0] <= lo_hi[1])
            if not ok:
                raise ConfigError(f"layout {key} must be a range (low, high) with 0 <= low <= high, got {lo_hi!r}")
        if not 0.0 < self.angle_deg[1] <= 180.0:
            raise ConfigError(f"layout angle_deg must lie in (0, 180] deg, got {self.angle_deg!r}")
        if self.pass_ab[0] <= 0 or self.pass_bc[0] <= 0:
            raise ConfigError(f"layout legs must be > 0 m, got pass_ab={self.pass_ab!r}, pass_bc={self.pass_bc!r}")
        if not (isinstance(self.margin, (int, float)) and math.isfinite(self.margin) and self.margin >= 0):
            raise ConfigError(f"layout margin must be a finite number >= 0 m, got {self.margin!r}")


@dataclass(frozen=True, slots=True)
class Layout:
    """One drawn layout, in the world frame (we attack +x)."""

    a: tuple[float, float]  #: [m]
    b: tuple[float, float]  #: [m]
    c: tuple[float, float]  #: [m]
    angle_deg: float  #: redirect angle at B
    pass_delay: float  #: [s]

    def to_dict(self) -> dict:
        return {"A": list(self.a), "B": list(self.b), "C": list(self.c), "angle_deg": self.angle_deg,
                "pass_delay": self.pass_delay}


def _unit(phi: float) -> np.ndarray:
    return np.array([math.cos(phi), math.sin(phi)])


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    ab = b - a
    t = float(np.clip((p - a) @ ab / max(float(ab @ ab), 1e-18), 0.0, 1.0))
    return float(np.hypot(*(p - (a + t * ab))))


def _fits(fld: Field, pts: dict, margin: float, shot: bool) -> bool:
    """All robots inside the lines and outside both defence areas, apart, and off the lines."""
    for p in pts.values():
        if not fld.in_field(p, margin=margin) or fld.in_defense_area(p, True, 0.1) or fld.in_defense_area(p, False, 0.1):
            return False
    names = sorted(pts)
    for i, m in enumerate(names):
        for n in names[i + 1:]:
            if float(np.hypot(*(pts[m] - pts[n]))) < ROBOT_GAP:
                return False
    a, b, c = pts["A"], pts["B"], pts["C"]
    lines = [(c, a, b), (a, b, c)]  # (robot, line from, line to): C off A->B, A off B->C
    if shot:
        lines += [(a, c, fld.their_goal), (b, c, fld.their_goal)]
    return all(_segment_distance(p, p0, p1) >= LINE_GAP for p, p0, p1 in lines)


def _place_a(rng: np.random.Generator, r: LayoutRanges, b: np.ndarray, c: np.ndarray) -> tuple[np.ndarray, float]:
    angle = float(rng.uniform(*r.angle_deg))
    sign = 1.0 if rng.random() < 0.5 else -1.0
    base = math.atan2(c[1] - b[1], c[0] - b[0])
    return b + float(rng.uniform(*r.pass_ab)) * _unit(base + sign * math.radians(angle)), angle


def _draw(fld: Field, rng: np.random.Generator, r: LayoutRanges, c_region, shot: bool) -> Layout:
    hl, hw = fld.half_length, fld.half_width
    for _ in range(DRAWS):
        if c_region is None:  # B anywhere, C in any direction from it
            b = np.array([rng.uniform(-hl, hl), rng.uniform(-hw, hw)])
            c = b + float(rng.uniform(*r.pass_bc)) * _unit(float(rng.uniform(-math.pi, math.pi)))
        else:  # C where it can shoot, B around it
            (x0, x1), (y0, y1) = c_region
            c = np.array([rng.uniform(x0, x1), rng.uniform(y0, y1)])
            b = c + float(rng.uniform(*r.pass_bc)) * _unit(float(rng.uniform(-math.pi, math.pi)))
        a, angle = _place_a(rng, r, b, c)
        delay = float(rng.uniform(*r.pass_delay))
        if _fits(fld, {"A": a, "B": b, "C": c}, r.margin, shot):
            return Layout(tuple(map(float, a)), tuple(map(float, b)), tuple(map(float, c)), angle, delay)
    raise ConfigError(f"no layout of {r} fits the field {fld.name!r} in {DRAWS} draws; widen the ranges or "
                      f"choose a larger field")


def draw_redirect(fld: Field, rng: np.random.Generator, ranges: LayoutRanges = LayoutRanges()) -> Layout:
    """A layout for the redirect alone: B anywhere on the field, C and A around it."""
    return _draw(fld, rng, ranges, None, shot=False)


def draw_123(fld: Field, rng: np.random.Generator, ranges: LayoutRanges = LayoutRanges()) -> Layout:
    """A layout for the whole 1-2-3 shoot: C 0.5-2 m in front of the goal we attack, within the
    middle half of the field's width (outside the defence area), B and A around it."""
    hl, hw = fld.half_length, fld.half_width
    return _draw(fld, rng, ranges, ((hl - 2.0, hl - 0.5), (-hw / 2, hw / 2)), shot=True)
