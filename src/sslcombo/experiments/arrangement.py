"""The geometry of an A-B-C arrangement, and scenario variants computed from it.

The redirect angle is the angle at B of the triangle A-B-C, i.e. between the direction B->A
(where the incoming ball comes from) and B->C (where B kicks it): 0 deg sends the ball straight
back, 90 deg is a kick perpendicular to the incoming ball (the paper's experiment 1), and a
small angle is a kick nearly parallel to the ball's line (experiment 2). Variants keep B, C, the
shot and the opponents where they are and move A, so that only the pass into B changes.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..profiles import load_robot_profile
from ..scenario import OpponentSpec, Placement, Scenario
from ..world.ball_model import load_ball

#: [m] extra clearance between a robot and a pass line that it must not block
LINE_CLEARANCE = 0.03


def _xy(p: Placement) -> np.ndarray:
    return np.array([p.x, p.y], dtype=float)


def _segment_distance(p: np.ndarray, a: np.ndarray, b: np.ndarray) -> float:
    """[m] distance from point p to the segment a-b."""
    ab = b - a
    t = float(np.clip((p - a) @ ab / max(ab @ ab, 1e-18), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


@dataclass(frozen=True, slots=True)
class Geometry:
    """Measured geometry of a scenario's attackers."""

    redirect_angle: float  #: [rad] angle at B between B->A and B->C, in [0, pi]
    turn_sign: float  #: +1 when B->A is counter-clockwise from B->C, -1 otherwise
    pass_ab: float  #: [m] distance A-B
    pass_bc: float  #: [m] distance B-C
    pass_ac: float  #: [m] distance A-C (the direct pass)
    shot: float  #: [m] distance from C to the centre of the goal it attacks
    c_turn: float  #: [rad] C's one-touch turn: between the ball's way in (B->C) and C's shot (C->goal)


def geometry(s: Scenario) -> Geometry:
    """The redirect angle and pass distances of ``s``."""
    a, b, c = (_xy(s.attackers[k]) for k in "ABC")
    ba, bc = a - b, c - b
    cross = bc[0] * ba[1] - bc[1] * ba[0]
    ang = math.atan2(abs(cross), float(ba @ bc))
    cg = s.field.their_goal - c
    turn = math.atan2(abs(float(bc[0] * cg[1] - bc[1] * cg[0])), float(bc @ cg))
    return Geometry(ang, 1.0 if cross >= 0 else -1.0, float(np.linalg.norm(ba)), float(np.linalg.norm(bc)),
                    float(np.linalg.norm(c - a)), float(np.linalg.norm(cg)), turn)


def check_lines_clear(s: Scenario, *, every_line: bool = False) -> None:
    """Raise ConfigError if a robot stands on the pass line A-B, B-C or on C's shot line.

    A robot closer to a line than its radius plus the ball's radius (plus LINE_CLEARANCE) would
    block the ball by construction, which makes a trial meaningless rather than hard. By default
    C must be off A-B, A off B-C and the stationary opponents off all three; ``every_line`` also
    keeps A and B off C's shot line and the goalkeepers off the passes A-B and B-C.
    """
    r = load_robot_profile(s.profile).radius + load_ball().radius + LINE_CLEARANCE
    a, b, c = (_xy(s.attackers[k]) for k in "ABC")
    goal = s.field.their_goal
    lines = {"A->B": (a, b, ("C",)), "B->C": (b, c, ("A",))}
    if every_line:
        lines["C->goal"] = (c, goal, ("A", "B"))
    for label, (p0, p1, others) in lines.items():
        for k in others:
            d = _segment_distance(_xy(s.attackers[k]), p0, p1)
            if d < r:
                raise ConfigError(f"scenario {s.name!r}: robot {k} stands {d:.3f} m from the pass line {label} "
                                  f"(need >= {r:.3f} m); the pass could not reach its target")
    for i, o in enumerate(s.opponents):
        goalie = o.kind in ("stationary-goalie", "active-goalie")
        if o.kind != "stationary" and not (every_line and goalie):  # goalkeepers belong on the shot line
            continue
        for label, (p0, p1) in (("A->B", (a, b)), ("B->C", (b, c)), ("C->goal", (c, goal)))[:2 if goalie else 3]:
            d = _segment_distance(_xy(o.start), p0, p1)
            if d < r:
                raise ConfigError(f"scenario {s.name!r}: opponent {i} ({o.kind}) stands {d:.3f} m from the "
                                  f"line {label} (need >= {r:.3f} m); it would block the ball by construction")


def place_a(s: Scenario, redirect_angle_deg: float, pass_ab: float | None = None, *, name: str | None = None) -> Scenario:
    """A variant of ``s`` with A moved so that the redirect angle at B is ``redirect_angle_deg``.

    A stays at ``pass_ab`` [m] from B (default: its present distance), on the same side of the
    line B-C as in ``s``; B, C and the opponents do not move. The result is validated (field,
    overlaps, lines clear), so an infeasible variant raises ConfigError naming why.
    """
    if not (isinstance(redirect_angle_deg, (int, float)) and 0.0 <= redirect_angle_deg <= 180.0):
        raise ConfigError(f"redirect angle must be in [0, 180] deg, got {redirect_angle_deg!r}")
    g = geometry(s)
    d = g.pass_ab if pass_ab is None else float(pass_ab)
    if not (math.isfinite(d) and d > 0):
        raise ConfigError(f"pass distance A-B must be > 0 m, got {pass_ab!r}")
    b, c = _xy(s.attackers["B"]), _xy(s.attackers["C"])
    base = math.atan2(*(c - b)[::-1])
    phi = base + g.turn_sign * math.radians(redirect_angle_deg)
    a = b + d * np.array([math.cos(phi), math.sin(phi)])
    attackers = dict(s.attackers)
    attackers["A"] = Placement(round(float(a[0]), 4), round(float(a[1]), 4), None)
    label = name or f"{s.name}@{redirect_angle_deg:g}deg,{d:g}m"
    out = s.with_(attackers=attackers, name=label,
                  extra={**s.extra, "redirect_angle_deg": float(redirect_angle_deg), "pass_ab": d, "paper": None})
    check_lines_clear(out)
    return out


def with_defence(s: Scenario, *, goalie: str = "active-goalie", interceptor: bool = True,
                 offset: float = 0.35, name: str | None = None) -> Scenario:
    """A variant of ``s`` against a real defence: the goalkeeper's kind becomes ``goalie`` and,
    with ``interceptor``, a defender starts beside the direct pass line A-C.

    The defender starts at the middle of A-C, moved ``offset`` [m] perpendicular to that line,
    away from B (so it does not stand on A-B or B-C at the start): it has to move to intercept.
    """
    opps = [OpponentSpec(goalie if o.kind in ("stationary-goalie", "active-goalie") else o.kind, o.start)
            for o in s.opponents]
    if interceptor:
        a, b, c = (_xy(s.attackers[k]) for k in "ABC")
        mid = 0.5 * (a + c)
        u = (c - a) / max(float(np.linalg.norm(c - a)), 1e-9)
        nrm = np.array([-u[1], u[0]])
        if (b - mid) @ nrm > 0:
            nrm = -nrm
        p = mid + offset * nrm
        opps.append(OpponentSpec("interceptor", Placement(round(float(p[0]), 4), round(float(p[1]), 4), None)))
    kinds = "+".join(o.kind for o in opps)
    return s.with_(opponents=tuple(opps), name=name or f"{s.name}[{kinds}]", extra={**s.extra, "paper": None})
