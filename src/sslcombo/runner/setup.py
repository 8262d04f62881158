"""Start of an episode: the seeded start poses of a scenario, our team's play parameters and its AI.

Our robots are blue, ids 0, 1, 2 for the roles A, B, C; the opponents are yellow, ids 0.. in
the scenario's order. Every start position gets the scenario's Gaussian jitter (clipped at
3 sigma, so a jitter never throws a robot across the field); a robot without a heading faces
the ball (A: its first target). The ball starts at rest touching A's kicker.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..ai_presets import parse_ai
from ..errors import ConfigError
from ..geometry.field import Field
from ..profiles import RobotProfile
from ..scenario import Scenario
from ..stp.params import PlayParams
from ..stp.team import TeamAI
from ..world.ball_model import TwoPhaseBall

ROLE_IDS = {"A": 0, "B": 1, "C": 2}  #: our robot id of each scenario role
JITTER_CLIP = 3.0  #: jitter is clipped at this many sigma
BALL_GAP = 0.001  #: [m] gap between A's kicker face and the ball at the start
REDRAWS = 20  #: jitter draws tried before falling back to the nominal poses
#: play parameters a scenario may set in its ``[extra.team]`` table (the others come from its fields)
TEAM_KEYS = tuple(f for f in PlayParams.__slots__ if f not in (
    "pass_speed", "redirect_speed", "shot_speed", "b_control", "play", "positioning"))


@dataclass(frozen=True, slots=True)
class Pose:
    x: float  #: [m]
    y: float  #: [m]
    theta: float  #: [rad]


@dataclass(frozen=True, slots=True)
class StartPoses:
    """Where everything starts, in the world frame (blue attacks +x)."""

    attackers: dict  #: role -> Pose
    opponents: tuple[Pose, ...]
    ball: tuple[float, float]  #: [m]


def play_params(s: Scenario) -> PlayParams:
    """Our team's parameters: the scenario's speeds, B's control, play and positioning, the
    settings of its AI (``ai_presets``), and any of ``TEAM_KEYS`` from the scenario's
    ``[extra.team]`` table (e.g. ``pass_test = "region"``), which win over the AI's."""
    team = s.extra.get("team", {}) if isinstance(s.extra, dict) else {}
    if not isinstance(team, dict):
        raise ConfigError(f"scenario {s.name!r}: extra.team must be a table of play parameters, got {team!r}")
    unknown = sorted(set(team) - set(TEAM_KEYS))
    if unknown:
        raise ConfigError(f"scenario {s.name!r}: unknown play parameters {unknown} in extra.team; "
                          f"expected some of {list(TEAM_KEYS)}")
    extra = dict(parse_ai(s.ai).params)
    extra.update({k: tuple(v) if isinstance(v, list) else v for k, v in team.items()})
    return PlayParams(pass_speed=s.speeds.pass_, redirect_speed=s.speeds.redirect, shot_speed=s.speeds.shot,
                      b_control=s.b_control, play=s.play, positioning=s.positioning, **extra)


def episode_rngs(seed: int) -> tuple[np.random.Generator, np.random.Generator, np.random.Generator]:
    """(simulator, start jitter, our AI) generators of an episode seeded ``seed``; the first two as
    with ``spawn(2)``, so earlier episodes are unchanged. ``sslcombo ai`` in a scenario episode
    over UDP draws its AI's from the same seed."""
    sim_rng, jitter_rng, ai_rng = np.random.default_rng(int(seed)).spawn(3)
    return sim_rng, jitter_rng, ai_rng


def our_team_ai(fld: Field, ours: RobotProfile, beliefs, team: str, dt: float, s: Scenario | None = None, *,
                rng: np.random.Generator | None = None, learner=None):
    """Our ``TeamAI`` on ``fld`` for robots of profile ``ours`` with ``beliefs``
    (``calibration.beliefs.Beliefs``), ticking every ``dt`` [s], drawing from ``rng`` (the
    positioning search's candidates, the adaptive selector's choices), picking its plays with
    ``learner`` (``stp.adaptive.PlayLearner``, for ``selector = "adaptive"``); with a scenario
    ``s``, its play parameters and its roles (``ROLE_IDS``). The embedded runner and
    ``sslcombo ai`` both build it here."""
    kw = {} if s is None else {"params": play_params(s), "roles": {r: ROLE_IDS[r] for r in s.attackers}}
    return TeamAI(fld, ours, beliefs.ball, team=team, redirect=beliefs.redirect, dt=dt, actuation=beliefs.actuation,
                  rng=rng, learner=learner, **kw)


def _first_target(s: Scenario, pos: dict, fld: Field) -> np.ndarray:
    """What A faces at the start: B in the 1-2-3 shoot, C in the direct play, else the goal."""
    if s.play == "123":
        return pos["B"]
    if s.play == "direct-pass":
        return pos["C"]
    return fld.their_goal


def start_poses(s: Scenario, rng: np.random.Generator, profile: RobotProfile, ball: TwoPhaseBall) -> StartPoses:
    """The jittered start poses of scenario ``s`` (``rng`` draws the jitter).

    A draw that makes two robots overlap (the scenario only checks the nominal poses) is drawn
    again, up to ``REDRAWS`` times; then the nominal poses are used.
    """
    for _ in range(REDRAWS):
        poses, problem = _draw(s, rng, profile, ball, s.jitter)
        if problem is None:
            return poses
    poses, problem = _draw(s, rng, profile, ball, 0.0)
    if problem is not None:
        raise ConfigError(f"scenario {s.name!r}: {problem}")
    return poses


def _draw(s: Scenario, rng: np.random.Generator, profile: RobotProfile, ball: TwoPhaseBall,
          sigma: float) -> tuple[StartPoses, str | None]:
    fld = s.field
    roles = sorted(s.attackers)

    def jitter(p) -> np.ndarray:
        d = rng.normal(0.0, 1.0, 2) if sigma > 0 else np.zeros(2)
        d = np.clip(d, -JITTER_CLIP, JITTER_CLIP) * sigma
        return np.array([p.x, p.y], dtype=float) + d

    pos = {r: jitter(s.attackers[r]) for r in roles}
    opp = [jitter(o.start) for o in s.opponents]
    a_target = _first_target(s, pos, fld)
    d = a_target - pos["A"]
    theta_a = s.attackers["A"].theta if s.attackers["A"].theta is not None else math.atan2(d[1], d[0])
    ball_xy = pos["A"] + (profile.kicker_offset + ball.radius + BALL_GAP) * np.array([math.cos(theta_a), math.sin(theta_a)])

    def facing(p: np.ndarray, given: float | None) -> float:
        if given is not None:
            return float(given)
        v = ball_xy - p
        return math.atan2(v[1], v[0])

    attackers = {r: Pose(float(pos[r][0]), float(pos[r][1]),
                         theta_a if r == "A" else facing(pos[r], s.attackers[r].theta)) for r in roles}
    opponents = tuple(Pose(float(p[0]), float(p[1]), facing(p, o.start.theta)) for p, o in zip(opp, s.opponents))
    poses = StartPoses(attackers, opponents, (float(ball_xy[0]), float(ball_xy[1])))
    if not fld.in_walls(ball_xy, margin=ball.radius):
        return poses, (f"the ball at A's kicker ({ball_xy[0]:.3f}, {ball_xy[1]:.3f}) is outside the walls; "
                       f"turn A towards the field")
    return poses, _clash(attackers, opponents, ball_xy, profile, ball, fld)


def _clash(attackers: dict, opponents, ball_xy, profile: RobotProfile, ball: TwoPhaseBall, fld: Field) -> str | None:
    """What is wrong with jittered poses (overlaps, robots on the ball or outside), or None."""
    spots = [(f"robot {r}", np.array([p.x, p.y])) for r, p in attackers.items()]
    spots += [(f"opponent {i}", np.array([p.x, p.y])) for i, p in enumerate(opponents)]
    r = profile.radius
    for label, p in spots:
        if not fld.in_walls(p, margin=r):
            return f"{label} at ({p[0]:.3f}, {p[1]:.3f}) is outside the walls"
    for i in range(len(spots)):
        for j in range(i + 1, len(spots)):
            d = float(np.hypot(*(spots[i][1] - spots[j][1])))
            if d < 2 * r:
                return f"{spots[i][0]} and {spots[j][0]} overlap ({d:.3f} m apart, need >= {2 * r:.3f} m)"
    for label, p in spots:
        if label == "robot A":
            continue
        d = float(np.hypot(*(p - np.asarray(ball_xy))))
        if d < r + ball.radius:
            return f"{label} stands on the ball at A's kicker ({d:.3f} m away)"
    return None
