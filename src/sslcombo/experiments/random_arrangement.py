"""Random A-B-C arrangements of the 1-2-3 shoot on the league's fields, drawn from one Generator.

Nothing of the shipped experiments' arrangements is used: each arrangement is drawn whole on
the Division A or Division B field (``FIELDS``, alternating), against a goalkeeper that stands
still on its goal line. Only what does not place anything comes from experiment 3
(``BASE``): the robots' profile (``cmrd2006``, 1 m/s), the kick speeds, the vision profile, the
time limit and the play (the 1-2-3 shoot from fixed spots).

One draw (``draw_arrangement``), with ``rng`` the only source of randomness:

1. C: at a distance from the goal's centre uniform in ``SHOT_RANGE`` (within shooting range),
   at a bearing from the goal's axis uniform within +-``SHOT_BEARING_DEG``;
2. B: a leg B-C uniform in ``LEG_RANGE``, at an angle at C (between C->B and C->goal) uniform
   in ``ANGLE_RANGE`` on a side drawn at random: C's one-touch turns the ball by 70-160 deg
   (``C_TURN_RANGE``), the range the redirect angle at B gives B. A ball that comes to C from
   behind (a turn under 70 deg) cannot be kicked on by a kicker facing the goal, and no
   positioning of the play would set it up;
3. A: a redirect angle at B (between B->A and B->C) uniform in ``ANGLE_RANGE``, a leg A-B
   uniform in ``LEG_RANGE``, on a side of the line B-C drawn at random (``arrangement.place_a``).

A draw is refused and drawn again when a robot is outside the field lines (less
``FIELD_MARGIN``) or in a defence area (grown by the robot's radius), when robots overlap, or
when a robot stands on a pass line or C's shot line (``arrangement.check_lines_clear`` with
``every_line``: the keeper included). Every arrangement keeps experiment 3's scenario seed, so
that all run on the same drawn plants (and their cached calibrations).
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from ..geometry.field import load_field
from ..profiles import load_robot_profile
from ..scenario import OpponentSpec, Placement, Scenario, load_scenario
from .arrangement import check_lines_clear, place_a
from .situations import KEEPER_DEPTH

FIELDS = ("div-a", "div-b")
BASE = "experiment-3"  #: the scenario whose robots, speeds, vision and time limit every arrangement keeps
ANGLE_RANGE = (20.0, 110.0)  #: [deg] redirect angle at B
LEG_RANGE = (0.8, 2.5)  #: [m] legs A-B and B-C
C_TURN_RANGE = (180.0 - ANGLE_RANGE[1], 180.0 - ANGLE_RANGE[0])  #: [deg] the ball's turn at C
#: [m] C's distance to the goal's centre: from the paper's 1.15 m shot to the 3 m that the
#: positioning search allows C (``stp.positioning_search``, the success model's data reach 3.5 m)
SHOT_RANGE = (0.8, 3.0)
SHOT_BEARING_DEG = 60.0  #: [deg] C's bearing from the goal's axis at most (a goal mouth seen obliquely is narrow)
FIELD_MARGIN = 0.2  #: [m] every robot at least this far inside the field lines
DRAWS = 2000  #: attempts per arrangement before the generator gives up


def _unit(phi: float) -> np.ndarray:
    return np.array([math.cos(phi), math.sin(phi)])


def _inside(fld, p: np.ndarray, radius: float) -> bool:
    return bool(fld.in_field(p, FIELD_MARGIN)) and not bool(fld.in_defense_area(p, True, radius)) \
        and not bool(fld.in_defense_area(p, False, radius))


def _spot(p: np.ndarray) -> Placement:
    return Placement(round(float(p[0]), 4), round(float(p[1]), 4), None)


def _try(rng: np.random.Generator, base: Scenario, field: str, name: str) -> Scenario | None:
    fld = load_field(field)
    radius = load_robot_profile(base.profile).radius
    goal = fld.their_goal
    bearing = math.radians(rng.uniform(-SHOT_BEARING_DEG, SHOT_BEARING_DEG))
    c = goal - rng.uniform(*SHOT_RANGE) * _unit(bearing)  # C->goal points along bearing
    angle_c = math.radians(rng.uniform(*ANGLE_RANGE)) * (1.0 if rng.random() < 0.5 else -1.0)
    b = c + rng.uniform(*LEG_RANGE) * _unit(bearing + angle_c)
    angle, leg_ab = float(rng.uniform(*ANGLE_RANGE)), float(rng.uniform(*LEG_RANGE))
    side = 1.0 if rng.random() < 0.5 else -1.0
    if not (_inside(fld, c, radius) and _inside(fld, b, radius)):
        return None
    # a provisional A on the drawn side of B-C sets the side; place_a then puts A at its angle and leg
    u = (c - b) / float(np.linalg.norm(c - b))
    a0 = b + 0.25 * np.array([-u[1], u[0]]) * side
    keeper = OpponentSpec("stationary-goalie", Placement(round(float(goal[0] - KEEPER_DEPTH), 4), 0.0, None))
    try:
        s = base.with_(field_name=field, attackers={"A": _spot(a0), "B": _spot(b), "C": _spot(c)},
                       opponents=(keeper,), name=name, extra={})
        s = place_a(s, round(angle, 2), round(leg_ab, 3), name=name)
        if not _inside(fld, np.array([s.attackers["A"].x, s.attackers["A"].y]), radius):
            return None
        check_lines_clear(s, every_line=True)
    except ConfigError:
        return None
    return s


def draw_arrangement(rng: np.random.Generator, field: str, name: str = "arrangement") -> Scenario:
    """One arrangement on ``field`` (see the module's docstring), drawn from ``rng``."""
    if field not in FIELDS:
        raise ConfigError(f"random arrangements are drawn on {list(FIELDS)}, got field {field!r}")
    base = load_scenario(BASE)
    for _ in range(DRAWS):
        s = _try(rng, base, field, name)
        if s is not None:
            return s.with_(description=f"random 1-2-3 arrangement on {field}",
                           extra={**s.extra, "situation": f"random arrangement on {field}"})
    raise ConfigError(f"could not draw an arrangement on {field} in {DRAWS} attempts")


def random_arrangements(rng: np.random.Generator, n: int) -> list[Scenario]:
    """``n`` arrangements drawn one after the other from ``rng``, on ``FIELDS`` in turn; named
    ``arr-<i>-<field>``."""
    if isinstance(n, bool) or not isinstance(n, int) or n < 1:
        raise ConfigError(f"the number of arrangements must be an integer >= 1, got {n!r}")
    if not isinstance(rng, np.random.Generator):
        raise ConfigError(f"random_arrangements needs a numpy Generator, got {type(rng).__name__}")
    return [draw_arrangement(rng, FIELDS[i % len(FIELDS)], f"arr-{i:03d}-{FIELDS[i % len(FIELDS)]}")
            for i in range(n)]
