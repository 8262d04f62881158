"""Random open-play starting situations for the positioning study and the success model's data.

A situation: A holds the ball somewhere between our half and the front of theirs, B and C
stand anywhere on the field (our half or theirs), a goalkeeper stands in front of the goal we
attack and one or two field opponents stand between the ball and that goal. The same drawn
positions can be played against two defences (``DEFENCES``): ``stationary`` (the paper's
still goalkeeper and still field robots) and ``active`` (an active goalkeeper, the first field
opponent an interceptor, any other one still).

Everything is drawn from one ``numpy.random.Generator``; nothing is taken from the shipped
arrangements. ``draw_situation`` rejects draws in which robots overlap, stand in a defence
area, or a still robot blocks a line by construction (``arrangement.check_lines_clear``), and
draws again. ``situation_scenario`` turns a situation into a ``Scenario`` (validated as any
scenario file). ``training_scenario`` also draws where B and C stand and the kick speeds, for
the success model's Monte Carlo data (robots stay where they are: ``positioning = "fixed"``).

Kept in its own module so that it can later be unified with the selection study's generator.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import ConfigError
from ..geometry.field import Field, load_field
from ..profiles import load_robot_profile
from ..scenario import OpponentSpec, Placement, Scenario, Speeds, validate
from .arrangement import check_lines_clear

DEFENCES = ("stationary", "active")  #: the two defences a situation is played against
#: (keeper, the first field opponent, the others): ``active`` is an active keeper and one interceptor
KINDS = {"stationary": ("stationary-goalie", "stationary", "stationary"),
         "active": ("active-goalie", "interceptor", "stationary")}
MAX_DRAWS = 200  #: rejected draws before giving up (a clear error)


@dataclass(frozen=True, slots=True)
class SituationSpec:
    """Where things may be drawn. Fractions of the half length / half width; SI units otherwise."""

    field: str = "f180-2006"
    profile: str = "cmrd2006"
    speed_limit: float | None = 1.0  #: [m/s] as in the paper's experiments
    a_x: tuple = (-0.6, 0.45)  #: A's x range (fraction of the half length)
    a_y: float = 0.8  #: |y| of A at most this fraction of the half width
    field_opponents: tuple = (1, 2)  #: how many field opponents (besides the goalkeeper), inclusive range
    keeper_y: float = 0.15  #: [m] the keeper's |y| at most this
    pass_speeds: tuple = (2.0, 3.5)  #: [m/s] A's kick speed range of the training trials
    redirect_speeds: tuple = (1.5, 3.5)  #: [m/s] B's kick speed range of the training trials
    shot_speed: float = 4.0  #: [m/s]
    c_goal_distance: tuple = (0.6, 3.5)  #: [m] C's distance from the goal centre in the training trials (drawn evenly)
    vision: str = "realistic"
    jitter: float = 0.02  #: [m]
    timeout: float = 10.0  #: [s]


@dataclass(frozen=True, slots=True)
class Situation:
    """One drawn starting situation (world frame, we attack +x). Positions [m]."""

    a: tuple
    b: tuple
    c: tuple
    keeper: tuple
    field_opponents: tuple  #: ((x, y), ...)


def _uniform(rng: np.random.Generator, lo: float, hi: float) -> float:
    return float(rng.uniform(lo, hi))


def _free(p, taken, d) -> bool:
    return all(math.hypot(p[0] - q[0], p[1] - q[1]) >= d for q in taken)


def _field_spot(rng, fld: Field, margin: float, x_lo: float | None = None) -> tuple:
    lo = -fld.half_length + margin if x_lo is None else x_lo
    x = _uniform(rng, lo, fld.half_length - margin)
    y = _uniform(rng, -fld.half_width + margin, fld.half_width - margin)
    return (round(x, 3), round(y, 3))


def _segment_gap(p, a, b) -> float:
    """[m] distance from ``p`` to the segment ``a``-``b``."""
    p, a, b = (np.asarray(v, dtype=float) for v in (p, a, b))
    ab = b - a
    t = float(np.clip((p - a) @ ab / max(float(ab @ ab), 1e-12), 0.0, 1.0))
    return float(np.linalg.norm(p - (a + t * ab)))


def _legal(fld: Field, p, margin: float) -> bool:
    return bool(fld.in_field(p, margin=margin)) and not bool(fld.in_defense_area(p, True, margin)) \
        and not bool(fld.in_defense_area(p, False, margin))


def draw_situation(rng: np.random.Generator, spec: SituationSpec = SituationSpec()) -> Situation:
    """A random situation (see the module docstring); ``rng`` draws everything."""
    fld = load_field(spec.field)
    r = load_robot_profile(spec.profile).radius
    gap = 2 * r + 0.15  #: [m] robots start at least this far apart
    lo_n, hi_n = spec.field_opponents
    for _ in range(MAX_DRAWS):
        a = (round(_uniform(rng, spec.a_x[0] * fld.half_length, spec.a_x[1] * fld.half_length), 3),
             round(_uniform(rng, -spec.a_y * fld.half_width, spec.a_y * fld.half_width), 3))
        keeper = (round(fld.half_length - r - 0.03, 3), round(_uniform(rng, -spec.keeper_y, spec.keeper_y), 3))
        taken = [a, keeper]
        opps = []
        for _ in range(int(rng.integers(lo_n, hi_n + 1))):
            p = _field_spot(rng, fld, r + 0.1, x_lo=a[0] + 0.3)  # between the ball and their goal
            if _legal(fld, p, r + 0.05) and _free(p, taken, gap):
                opps.append(p)
                taken.append(p)
        if len(opps) < lo_n:
            continue
        b = _field_spot(rng, fld, r + 0.1)
        c = _field_spot(rng, fld, r + 0.1)
        if not (_legal(fld, b, r + 0.1) and _free(b, taken, gap)):
            continue
        if not (_legal(fld, c, r + 0.1) and _free(c, taken + [b], gap)):
            continue
        return Situation(a, b, c, keeper, tuple(opps))
    raise ConfigError(f"could not draw a situation on {spec.field} in {MAX_DRAWS} tries; widen the spec")


def situation_scenario(sit: Situation, defence: str, *, name: str, seed: int, positioning: str = "triangle",
                       play: str = "123", spec: SituationSpec = SituationSpec(), speeds: tuple | None = None,
                       extra: dict | None = None) -> Scenario:
    """``sit`` against ``defence`` (one of ``DEFENCES``) as a validated one-situation ``Scenario``.

    ``speeds``: (pass, redirect) kick speeds [m/s] (default: the middle of the spec's ranges).
    """
    if defence not in DEFENCES:
        raise ConfigError(f"defence must be one of {list(DEFENCES)}, got {defence!r}")
    keeper_kind, first_kind, other_kind = KINDS[defence]
    opps = (OpponentSpec(keeper_kind, Placement(*sit.keeper)),) + tuple(
        OpponentSpec(first_kind if i == 0 else other_kind, Placement(*p)) for i, p in enumerate(sit.field_opponents))
    ps, rs = speeds if speeds is not None else (float(np.mean(spec.pass_speeds)), float(np.mean(spec.redirect_speeds)))
    s = Scenario(name=name, description=f"random situation ({defence} defence)", field_name=spec.field,
                 profile=spec.profile, opponent_profile=spec.profile, speed_limit=spec.speed_limit, vision=spec.vision,
                 b_control="perpendicular", play=play, positioning=positioning,
                 attackers={"A": Placement(*sit.a), "B": Placement(*sit.b), "C": Placement(*sit.c)},
                 opponents=opps, speeds=Speeds(float(ps), float(rs), spec.shot_speed), trials=1, seed=int(seed),
                 jitter=spec.jitter, timeout=spec.timeout, source="<situations_positioning>",
                 extra={"situation": "random open play", "defence": defence, **(extra or {})})
    validate(s)
    return s


def training_scenario(rng: np.random.Generator, index: int, seed: int, spec: SituationSpec = SituationSpec(),
                      direct_share: float = 0.3) -> Scenario:
    """One trial of the success model's data: a random situation, B where it stands, C at a distance
    from the goal drawn evenly in ``spec.c_goal_distance`` (fixed), random kick speeds, the 1-2-3 shoot or (with probability ``direct_share``) the direct pass
    A->C, against a defence drawn at random. Lines blocked by a still robot are drawn again."""
    fld = load_field(spec.field)
    r = load_robot_profile(spec.profile).radius
    for _ in range(MAX_DRAWS):
        sit = draw_situation(rng, spec)
        # C at a distance from the goal drawn evenly (not by area): shots from close in, where a
        # reacting keeper can be beaten, are as common as long ones
        d, phi = _uniform(rng, *spec.c_goal_distance), _uniform(rng, -0.5 * math.pi, 0.5 * math.pi)
        c = (round(fld.half_length - d * math.cos(phi), 3), round(d * math.sin(phi), 3))
        if not (_legal(fld, c, r + 0.1) and _free(c, [sit.a, sit.b, sit.keeper, *sit.field_opponents], 2 * r + 0.15)):
            continue
        sit = Situation(sit.a, sit.b, c, sit.keeper, sit.field_opponents)
        defence = DEFENCES[int(rng.integers(0, 2))]
        play = "direct-pass" if rng.random() < direct_share else "123"
        speeds = (round(_uniform(rng, *spec.pass_speeds), 2), round(_uniform(rng, *spec.redirect_speeds), 2))
        d_ab = math.dist(sit.a, sit.b)
        d_bc = math.dist(sit.b, sit.c)
        d_ac = math.dist(sit.a, sit.c)
        if play == "123" and not (0.5 <= d_ab <= 3.5 and 0.5 <= d_bc <= 3.5):
            continue
        if play == "direct-pass" and not 0.5 <= d_ac <= 3.5:
            continue
        if sit.c[0] < sit.a[0] - 1.0 or math.dist(sit.c, fld.their_goal) > 3.5:
            continue  # C shoots from where a shot is conceivable
        s = situation_scenario(sit, defence, name=f"train-{index:05d}", seed=seed, positioning="fixed", play=play,
                               spec=spec, speeds=speeds, extra={"defence": defence})
        try:
            check_lines_clear(s)
        except ConfigError:
            continue
        if play == "direct-pass" and _segment_gap(sit.b, sit.a, sit.c) < 0.15:
            continue  # B would stand on the direct pass line
        return s
    raise ConfigError(f"could not draw a training trial in {MAX_DRAWS} tries")
