"""Random open-play situations for the selection study, and the defences they are played against.

A *situation* is drawn from its own seed (``situation_rng(seed, index)``): A holds the ball
somewhere in the attacking half facing the goal, B and C stand free (not on the ball, not in a
defence area, apart from each other), and three spots for field defenders are drawn between
the ball's depth and the opponents' defence area. A *defence* (``DEFENCES``) is a goalkeeper
plus 0-3 field defenders of given kinds; its k-th field defender starts on the situation's k-th
spot, so that every defence meets the same situations. Both teams are ``modern`` robots on the
Division B field (``SETTING``); B and C position themselves (``positioning = "play"``), so the
selection procedure's searches for C's open spot and B's vertex run as in open play. The
shipped experiments' arrangements are not used.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import ConfigError
from ..geometry.field import load_field
from ..scenario import Scenario, parse

#: the fixed part of every situation's scenario (the scenario format's keys)
SETTING = {
    "field": "div-b", "profile": "modern", "opponent_profile": "modern", "vision": "realistic",
    "b_control": "perpendicular", "positioning": "play", "jitter": 0.02, "timeout": 8.0,
    "speeds": {"pass": 3.5, "redirect": 3.0, "shot": 6.0},
}
#: defence name -> (goalkeeper kind, kinds of the field defenders), in order of strength
DEFENCES = {
    "stationary keeper": ("stationary-goalie", ()),
    "active keeper": ("active-goalie", ()),
    "keeper + 1 interceptor": ("active-goalie", ("interceptor",)),
    "keeper + 2 interceptors": ("active-goalie", ("interceptor",) * 2),
    "keeper + 3 interceptors": ("active-goalie", ("interceptor",) * 3),
    "keeper + 2 man-markers": ("active-goalie", ("man-marker",) * 2),
    "keeper + 2 pass-blockers": ("active-goalie", ("pass-blocker",) * 2),
    "keeper + marker + blocker + interceptor": ("active-goalie", ("man-marker", "pass-blocker", "interceptor")),
}
FIELD_SPOTS = 3  #: field-defender spots drawn per situation
KEEPER_DEPTH = 0.11  #: [m] the keeper starts this far in front of the goal line, on the goal's centre
CLEAR = 0.6  #: [m] least distance between any two of A, B, C and the defenders' spots at the start
DRAWS = 200  #: rejection-sampling attempts per robot before the draw is refused


def situation_rng(seed: int, index: int) -> np.random.Generator:
    """The generator of situation ``index`` of a study seeded ``seed``."""
    for name, v in (("seed", seed), ("situation index", index)):
        if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < 0:
            raise ConfigError(f"{name} must be an integer >= 0, got {v!r}")
    return np.random.default_rng(np.random.SeedSequence(int(seed), spawn_key=(int(index), 16)))


def draw_spots(rng: np.random.Generator) -> dict:
    """[m] A, B, C and the field defenders' spots of one situation (world frame, we attack +x)."""
    fld = load_field(SETTING["field"])
    hl, hw = fld.half_length, fld.half_width
    taken: list[np.ndarray] = []

    def draw(x_lo: float, x_hi: float, y_lim: float) -> np.ndarray:
        for _ in range(DRAWS):
            p = np.array([rng.uniform(x_lo, x_hi), rng.uniform(-y_lim, y_lim)])
            if bool(fld.in_defense_area(p, True, 0.3)) or bool(fld.in_defense_area(p, False, 0.3)):
                continue
            if all(math.hypot(*(p - q)) >= CLEAR for q in taken):
                taken.append(p)
                return p
        raise ConfigError(f"could not place a robot in x [{x_lo:.2f}, {x_hi:.2f}] m clear of {len(taken)} others "
                          f"after {DRAWS} draws")

    a = draw(0.5, hl - 1.5, hw - 0.7)
    b = draw(max(-1.0, a[0] - 1.5), hl - 0.9, hw - 0.4)
    c = draw(max(-1.0, a[0] - 1.5), hl - 0.9, hw - 0.4)
    defenders = [draw(a[0] - 0.3, hl - 1.0, hw - 0.4) for _ in range(FIELD_SPOTS)]
    return {"A": a, "B": b, "C": c, "defenders": defenders}


def situation(seed: int, index: int, defence: str, play: str, *, extra_team: dict | None = None,
              name: str | None = None) -> Scenario:
    """The scenario of situation ``index`` (study seed ``seed``) against ``defence``, with ``play``."""
    if defence not in DEFENCES:
        raise ConfigError(f"unknown defence {defence!r}; expected one of {list(DEFENCES)}")
    spots = draw_spots(situation_rng(seed, index))
    keeper, field_kinds = DEFENCES[defence]
    fld = load_field(SETTING["field"])
    a = spots["A"]
    goal = fld.their_goal
    heading = math.degrees(math.atan2(goal[1] - a[1], goal[0] - a[0]))  # A faces the goal, whatever the play
    opponents = [{"kind": keeper, "x": float(fld.half_length - KEEPER_DEPTH), "y": 0.0}]
    opponents += [{"kind": k, "x": float(p[0]), "y": float(p[1])} for k, p in zip(field_kinds, spots["defenders"])]
    d = {**SETTING, "name": name or f"situation-{index}-{defence}-{play}",
         "description": f"random open-play situation {index} (seed {seed}) against {defence}",
         "play": play, "trials": 1, "seed": int(seed),
         "robots": {"A": {"x": float(a[0]), "y": float(a[1]), "theta_deg": heading},
                    **{k: {"x": float(spots[k][0]), "y": float(spots[k][1])} for k in "BC"}},
         "opponents": opponents,
         "extra": {"situation": f"open play #{index}", "defence": defence,
                   **({"team": dict(extra_team)} if extra_team else {})}}
    return parse(d, source=f"<selection situation {index}>")
