"""The judgements of the selection procedure: shoot lines, pass lines, C's open space, B's vertex.

Pure functions of a ``WorldState`` (our frame, we attack +x), evaluated at decision points only
(when a play is selected or re-checked), never per tick for every candidate:

* ``shoot_line``: does a ball at a point have a shoot line (paper sec. 3, Step 1: no opponent on
  the line to the goal), i.e. an open interval of the goal mouth at least ``min_open_angle``
  wide (``stp.skills.shot_target.best_shot``); with ``shot_test="ball-aware"`` no opponent may
  reach the shot's path before the ball either.
* ``pass_line_ok`` / ``pass_lines``: the pass test of sec. 4.3: no opponent reaches the ball's
  path before the ball (``pass_test="ball-aware"``, the default: the two-phase ball at the pass
  speed), or the pass line lies in our team's dominant region (``"region"``, the paper's literal
  test: every point of the segment is reached first by one of ours, by ``region_margin``), or
  both. Batched over many lines.
* ``incidences``: whether a one-touch kick can send a pass on to its target at all (the ball
  must meet the kicker face, not the robot's back or rim).
* ``open_space_for_shot``: Step 1 of the 1-2-3 shoot: where C goes -- candidates over the
  attacking part of the field, scored (see ``SpotScore``), each with a shoot line.
* ``triangle_vertex``: Step 2: B's spot, the apex of a near-equilateral triangle on A-C (Fig. 6),
  searched over both sides of A-C and a range of side lengths, such that both pass lines (A->B
  and B->C) pass the pass test with B standing there; scored (``VertexScore``); None: re-schedule.

The pass tests are ``sslcombo.analysis.passing`` (``pass_lines_in_region``, ``passes_are_safe``),
the arrival times of the spot scores ``analysis.dominant_region.point_times``, both with the
arrival-time model of ``PlayParams.region_model``; the shoot line is the shoot skill's
``best_shot``; the one-touch check inverts the redirect model with the skills' ``aim_for_kick``.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..analysis.arrival import RobotMotion
from ..analysis.dominant_region import point_times
from ..analysis.passing import pass_lines_in_region, passes_are_safe
from ..kick_model import RedirectModel
from ..profiles import RobotProfile
from ..world.ball_model import TwoPhaseBall
from ..world.state import RobotState, WorldState
from .params import PlayParams
from .skills.aim import aim_for_kick
from .skills.base import segment_distances
from .skills.shot_target import ShotChoice, best_shot

LINE_STEP = 0.05  #: [m] spacing of the sample points on a pass line
POST_MARGIN = 0.05  #: [m] shots aim this far inside the posts (as the shoot skill)


# -- scores (documented design choices, see docs/plays.md) --------------------------------------
@dataclass(frozen=True, slots=True)
class SpotScore:
    """Weights of C's open-space score (higher wins). Units: per the term's unit."""

    open_angle: float = 2.0  #: [1/rad] per radian of open goal interval (capped at ``open_cap``)
    open_cap: float = 0.35  #: [rad]
    margin: float = 1.0  #: [1/s] per second C reaches the spot before any opponent (clipped to +-1 s)
    travel: float = 0.3  #: [1/s] lost per second C needs to get there
    shot_distance: float = 0.5  #: [1/m] lost per metre from the spot to the goal centre
    pass_clearance: float = 0.6  #: [1/m] per metre of opponent clearance of the line A->spot (capped 0.5 m)


@dataclass(frozen=True, slots=True)
class VertexScore:
    """Weights of B's vertex score (higher wins)."""

    margin: float = 1.0  #: [1/s] per second of the worse pass line's margin (capped at 0.6 s)
    length: float = 0.5  #: [1/m] per metre of the shorter pass (capped at ``length_cap``): longer passes
    #: leave B more time to meet the ball (paper sec. 5.3)
    length_cap: float = 1.6  #: [m]
    travel: float = 0.5  #: [1/s] lost per second B needs to get there
    turn: float = 0.3  #: [1/rad] lost per radian the ball turns at B (sharper redirects are harder)
    shape: float = 1.0  #: [1] lost per unit of (longest side / shortest side - 1): near-equilateral


# -- robots as the arrival-time models see them ----------------------------------------------
def motion_of(robot: RobotState, profile: RobotProfile, pos=None, still: bool = False) -> RobotMotion:
    """``robot`` as a ``RobotMotion`` (optionally moved to ``pos`` and/or at rest)."""
    p = robot.pos if pos is None else pos
    v = np.zeros(2) if still else robot.vel
    return RobotMotion(np.asarray(p, dtype=float), np.asarray(v, dtype=float), profile.acceleration,
                       profile.braking, profile.max_speed)


def motions(robots, profile: RobotProfile) -> list[RobotMotion]:
    return [motion_of(r, profile) for r in robots]


# -- shoot line -------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class ShootLine:
    """A shot from ``origin``: the best open interval and whether it counts as a shoot line."""

    choice: ShotChoice
    ok: bool
    margin: float  #: [s] ball-aware margin of the shot path (inf when not tested)

    @property
    def target(self) -> np.ndarray:
        return self.choice.point


def shoot_line(world: WorldState, origin, shooter_id: int | None, profile: RobotProfile, ball: TwoPhaseBall,
               params: PlayParams, opponent_profile: RobotProfile | None = None) -> ShootLine:
    """Whether a ball at ``origin`` has a shoot line (opponents and our other robots block it)."""
    o = np.asarray(origin, dtype=float)
    obs = [r.pos for r in world.theirs] + [r.pos for r in world.ours if r.robot_id != shooter_id]
    obs = np.asarray(obs, dtype=float).reshape(-1, 2)
    choice = best_shot(world.field, o, obs, profile.radius + ball.radius, POST_MARGIN)
    ok = choice.width >= params.min_open_angle
    margin = math.inf
    if ok and params.shot_test == "ball-aware" and world.theirs:
        opp = motions(world.theirs, opponent_profile or profile)
        chk = passes_are_safe(ball, o, choice.point, params.shot_speed, opp, min_margin=params.region_margin,
                              model=params.region_model, reach=(opponent_profile or profile).radius + ball.radius,
                              step=LINE_STEP)
        margin = float(chk.margin[0])
        ok = bool(chk.safe[0])
    return ShootLine(choice, bool(ok), margin)


# -- pass lines -------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class PassJudgement:
    """The pass test on one line."""

    ok: bool
    region_margin: float  #: [s] geometric test's margin (nan when not tested)
    ball_margin: float  #: [s] ball-aware test's margin (nan when not tested)

    def to_dict(self) -> dict:
        return {"ok": self.ok, "region_margin": json_float(self.region_margin),
                "ball_margin": json_float(self.ball_margin)}


def json_float(v: float):
    """A float for JSON: None for nan, a string for infinities."""
    if math.isnan(v):
        return None
    return float(v) if math.isfinite(v) else ("inf" if v > 0 else "-inf")


def pass_lines(ours: list[RobotMotion], theirs: list[RobotMotion], starts, ends, speeds, ball: TwoPhaseBall,
               params: PlayParams, reach: float) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """The pass test on many lines with one team: (ok (N,), region margins (N,), ball margins (N,)).

    ``"region"``: ``analysis.passing.pass_lines_in_region`` (every point ours by ``region_margin``);
    ``"ball-aware"``: ``analysis.passing.passes_are_safe`` at the kick ``speeds`` [m/s];
    ``"both"``: both must hold.
    """
    starts = np.asarray(starts, dtype=float).reshape(-1, 2)
    ends = np.asarray(ends, dtype=float).reshape(-1, 2)
    n = starts.shape[0]
    rm = np.full(n, np.nan)
    bm = np.full(n, np.nan)
    ok = np.ones(n, dtype=bool)
    if n == 0:
        return ok, rm, bm
    if params.pass_test in ("region", "both"):
        chk = pass_lines_in_region(starts, ends, ours, theirs, margin=params.region_margin,
                                   model=params.region_model, step=LINE_STEP)
        rm = np.asarray(chk.margin, dtype=float)
        ok &= np.asarray(chk.inside, dtype=bool)
    if params.pass_test in ("ball-aware", "both"):
        sp = np.broadcast_to(np.asarray(speeds, dtype=float), (n,))
        chk = passes_are_safe(ball, starts, ends, sp, theirs, min_margin=params.region_margin,
                              model=params.region_model, reach=reach, step=LINE_STEP)
        bm = np.asarray(chk.margin, dtype=float)
        ok &= np.asarray(chk.safe, dtype=bool)
    return ok, rm, bm


def pass_line_ok(world: WorldState, start, end, speed: float, profile: RobotProfile, ball: TwoPhaseBall,
                 params: PlayParams, *, moved: dict | None = None,
                 opponent_profile: RobotProfile | None = None) -> PassJudgement:
    """The pass test on the line ``start`` -> ``end`` in ``world``; ``moved`` (robot id -> spot)
    puts some of our robots at their spots, at rest (the region with C or B where it will stand)."""
    moved = moved or {}
    ours = [motion_of(r, profile, moved.get(r.robot_id), r.robot_id in moved) for r in world.ours]
    theirs = motions(world.theirs, opponent_profile or profile)
    ok, rm, bm = pass_lines(ours, theirs, np.asarray(start)[None], np.asarray(end)[None], speed, ball, params,
                            (opponent_profile or profile).radius + ball.radius)
    return PassJudgement(bool(ok[0]), float(rm[0]), float(bm[0]))


def redirect_angles(receivers, passers, targets) -> np.ndarray:
    """[rad] the angle at each receiver between the directions to its passer and to its target.

    0: the ball goes straight back; pi/2: a perpendicular kick; pi: straight on (the angle of
    the experiments' arrangements).
    """
    r = np.asarray(receivers, dtype=float).reshape(-1, 2)
    p = np.broadcast_to(np.asarray(passers, dtype=float), r.shape) - r
    t = np.broadcast_to(np.asarray(targets, dtype=float), r.shape) - r
    cross = p[:, 0] * t[:, 1] - p[:, 1] * t[:, 0]
    return np.abs(np.arctan2(cross, np.sum(p * t, axis=1)))


def incidences(model: RedirectModel, receivers, passers, targets, speed_in, kick_speed: float) -> np.ndarray:
    """[rad] the angle between the incoming ball and the kicker's normal at each receiver, for a
    one-touch kick of ``kick_speed`` [m/s] towards the target of a ball arriving from the passer at
    ``speed_in`` [m/s] (the heading from the skills' inverse of the redirect model). > pi/2: the
    ball would come from behind the kicker."""
    r = np.asarray(receivers, dtype=float).reshape(-1, 2)
    p = np.broadcast_to(np.asarray(passers, dtype=float), r.shape)
    t = np.broadcast_to(np.asarray(targets, dtype=float), r.shape)
    sp = np.broadcast_to(np.asarray(speed_in, dtype=float), (r.shape[0],))
    out = np.full(r.shape[0], np.pi)
    for i in range(r.shape[0]):
        u = r[i] - p[i]
        d = t[i] - r[i]
        nu, nd = math.hypot(u[0], u[1]), math.hypot(d[0], d[1])
        if nu < 1e-6 or nd < 1e-6:
            continue
        u = u / nu
        aim = aim_for_kick(model, u * max(float(sp[i]), 0.1), d, kick_speed)
        n = np.array([math.cos(aim.heading), math.sin(aim.heading)])
        out[i] = math.acos(float(np.clip(-(n @ u), -1.0, 1.0)))
    return out


# -- C: open space with a shoot line ------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Spot:
    """A chosen spot and why."""

    pos: np.ndarray  #: [m] (2,)
    score: float
    terms: dict = field(default_factory=dict)  #: the score's terms, for the record

    def to_dict(self) -> dict:
        return {"pos": [float(self.pos[0]), float(self.pos[1])], "score": float(self.score),
                **{k: float(v) for k, v in self.terms.items()}}


def _clear_of(cand: np.ndarray, pts: np.ndarray, dist: float) -> np.ndarray:
    if pts.shape[0] == 0:
        return np.ones(cand.shape[0], dtype=bool)
    d = np.hypot(cand[:, None, 0] - pts[None, :, 0], cand[:, None, 1] - pts[None, :, 1])
    return d.min(axis=1) >= dist


def _allowed(world: WorldState, cand: np.ndarray, radius: float) -> np.ndarray:
    fld = world.field
    ok = fld.in_field(cand, margin=radius + 0.1)
    ok &= ~fld.in_defense_area(cand, True, radius + 0.1)
    ok &= ~fld.in_defense_area(cand, False, radius + 0.1)
    return ok


def open_space_for_shot(world: WorldState, c_id: int, a_pos, profile: RobotProfile, ball: TwoPhaseBall,
                        params: PlayParams, *, exclude=(), weights: SpotScore = SpotScore(),
                        redirect: RedirectModel = RedirectModel(),
                        opponent_profile: RobotProfile | None = None, max_candidates: int = 300,
                        shortlist: int = 48) -> Spot | None:
    """Where C goes: the best-scoring open spot with a shoot line, or None.

    Candidates: a grid over the attacking part of the field (from A's depth minus 1 m to the
    opponents' defence area), at least ``min_pass`` and at most ``max_pass`` from A, clear of
    every other robot and of the spots in ``exclude`` (spots already tried), from where A's
    pass can be shot on with one touch (``incidences`` <= ``max_incidence``). Cheap terms are
    vectorised over all candidates; the shoot line is evaluated on the best ``shortlist``.
    """
    fld = world.field
    c = world.our(c_id)
    if c is None:
        return None
    a = np.asarray(a_pos, dtype=float)
    x_lo = max(-fld.half_length + 0.3, a[0] - 1.0)
    x_hi = fld.half_length - 0.2
    y_lim = fld.half_width - profile.radius - 0.1
    area = max((x_hi - x_lo) * 2 * y_lim, 1e-6)
    step = max(0.1, math.sqrt(area / max_candidates))
    xs = np.arange(x_lo, x_hi + 1e-9, step)
    ys = np.arange(-y_lim, y_lim + 1e-9, step)
    gx, gy = np.meshgrid(xs, ys)
    cand = np.stack([gx.ravel(), gy.ravel()], axis=1)
    d_a = np.hypot(cand[:, 0] - a[0], cand[:, 1] - a[1])
    ok = _allowed(world, cand, profile.radius) & (d_a >= params.min_pass) & (d_a <= params.max_pass)
    others = [r.pos for r in world.theirs] + [r.pos for r in world.ours if r.robot_id != c_id]
    others = np.asarray(others, dtype=float).reshape(-1, 2)
    ok &= _clear_of(cand, others, 2 * profile.radius + 0.1)
    ex = np.asarray(list(exclude), dtype=float).reshape(-1, 2)
    ok &= _clear_of(cand, ex, 0.35)
    cand = cand[ok]
    if cand.shape[0] == 0:
        return None
    mc = motion_of(c, profile)
    t_c = point_times([mc], cand[:, 0], cand[:, 1], params.region_model)[0]
    theirs = motions(world.theirs, opponent_profile or profile)
    if theirs:
        t_o = point_times(theirs, cand[:, 0], cand[:, 1], params.region_model,
                          reach=profile.radius + ball.radius).min(axis=0)
        opp = np.asarray([r.pos for r in world.theirs], dtype=float)
        clear = segment_distances(opp, np.broadcast_to(a, cand.shape), cand).min(axis=1)
    else:
        t_o = np.full(cand.shape[0], np.inf)
        clear = np.full(cand.shape[0], np.inf)
    goal = fld.their_goal
    d_goal = np.hypot(cand[:, 0] - goal[0], cand[:, 1] - goal[1])
    d_a = np.hypot(cand[:, 0] - a[0], cand[:, 1] - a[1])
    w = weights
    margin = np.clip(t_o - t_c, -1.0, 1.0)
    cheap = (w.margin * margin - w.travel * t_c - w.shot_distance * d_goal
             + w.pass_clearance * np.minimum(clear, 0.5))
    order = np.argsort(-cheap, kind="stable")[:shortlist]
    best: Spot | None = None
    obs_all = [r.pos for r in world.theirs] + [r.pos for r in world.ours if r.robot_id not in (c_id,)]
    obs_all = np.asarray(obs_all, dtype=float).reshape(-1, 2)
    for i in order:
        choice = best_shot(fld, cand[i], obs_all, profile.radius + ball.radius, POST_MARGIN)
        if choice.width < params.min_open_angle:
            continue
        v_in = float(ball.speed_after_distance(params.pass_speed, d_a[i]))
        if float(incidences(redirect, cand[i], a, choice.point, v_in, params.shot_speed)[0]) > params.max_incidence:
            continue  # A's pass could not be shot on with one touch from here
        score = float(cheap[i] + w.open_angle * min(choice.width, w.open_cap))
        if best is None or score > best.score:
            best = Spot(cand[i].copy(), score, {"open_angle": choice.width, "margin": float(margin[i]),
                                                "travel": float(t_c[i]), "shot_distance": float(d_goal[i]),
                                                "pass_clearance": float(min(clear[i], 9.99))})
    return best


# -- B: the vertex of the near-equilateral triangle ---------------------------------------------
def triangle_candidates(a, c, params: PlayParams) -> tuple[np.ndarray, np.ndarray]:
    """B candidates (N, 2) on both sides of A-C with legs |AB|, |BC| from ``leg_ratios`` x |AC|,
    and their legs (N, 2); only near-equilateral triangles (longest/shortest <= max_leg_ratio)."""
    a = np.asarray(a, dtype=float)
    c = np.asarray(c, dtype=float)
    base = c - a
    L = math.hypot(base[0], base[1])
    if L < 1e-6:
        return np.zeros((0, 2)), np.zeros((0, 2))
    u = base / L
    nrm = np.array([-u[1], u[0]])
    r = np.asarray(params.leg_ratios, dtype=float) * L
    s1, s2 = np.meshgrid(r, r, indexing="ij")
    s1, s2 = s1.ravel(), s2.ravel()
    # B = A + x u + y n with x = (s1^2 - s2^2 + L^2) / 2L, y = +-sqrt(s1^2 - x^2)
    x = (s1 * s1 - s2 * s2 + L * L) / (2 * L)
    y2 = s1 * s1 - x * x
    sides = np.stack([s1, s2, np.full_like(s1, L)], axis=1)
    near_eq = sides.max(axis=1) / sides.min(axis=1) <= params.max_leg_ratio
    keep = (y2 > 1e-9) & near_eq
    x, y, s1, s2 = x[keep], np.sqrt(y2[keep]), s1[keep], s2[keep]
    pts = np.concatenate([a + x[:, None] * u + y[:, None] * nrm, a + x[:, None] * u - y[:, None] * nrm])
    legs = np.concatenate([np.stack([s1, s2], axis=1)] * 2)
    return pts, legs


def triangle_vertex(world: WorldState, b_id: int, a_pos, c_pos, c_id: int | None, profile: RobotProfile,
                    ball: TwoPhaseBall, params: PlayParams, *, weights: VertexScore = VertexScore(),
                    opponent_profile: RobotProfile | None = None, require_safe: bool = True,
                    goal_aim=None, redirect: RedirectModel = RedirectModel()) -> Spot | None:
    """B's spot: the best-scoring vertex whose pass lines A->B and B->C both pass the pass test
    with B standing there (and C at ``c_pos``); None if there is none (the play re-schedules).

    ``require_safe=False`` returns the best-scoring vertex even if its lines fail (a forced play).
    ``goal_aim`` [m]: where C will shoot (default: the goal centre), for C's one-touch angle.
    """
    b = world.our(b_id)
    if b is None:
        return None
    a = np.asarray(a_pos, dtype=float)
    c = np.asarray(c_pos, dtype=float)
    cand, legs = triangle_candidates(a, c, params)
    if cand.shape[0] == 0:
        return None
    others = [r.pos for r in world.theirs] + [r.pos for r in world.ours if r.robot_id not in (b_id, c_id)]
    others = np.asarray(others, dtype=float).reshape(-1, 2)
    ok = _allowed(world, cand, profile.radius)
    ok &= _clear_of(cand, others, 2 * profile.radius + 0.1)
    ok &= _clear_of(cand, c[None, :], 2 * profile.radius + 0.1)
    ok &= (legs.min(axis=1) >= params.min_pass) & (legs.max(axis=1) <= params.max_pass)
    cand, legs = cand[ok], legs[ok]
    if cand.shape[0] == 0:
        return None
    # one-touch kicks must be possible at B (from A, to C) and at C (from B, to the goal)
    aim_c = goal_aim if goal_aim is not None else world.field.their_goal
    v_b = ball.speed_after_distance(params.pass_speed, legs[:, 0])
    bc_speed = max(params.redirect_speed, 0.5)
    v_c = ball.speed_after_distance(bc_speed, legs[:, 1])
    ok = incidences(redirect, cand, a, c, v_b, params.redirect_speed) <= params.max_incidence
    ok &= incidences(redirect, np.broadcast_to(c, cand.shape), cand, aim_c, v_c, params.shot_speed) <= params.max_incidence
    cand, legs = cand[ok], legs[ok]
    if cand.shape[0] == 0:
        return None
    t_b = point_times([motion_of(b, profile)], cand[:, 0], cand[:, 1], params.region_model)[0]
    theirs = motions(world.theirs, opponent_profile or profile)
    reach = (opponent_profile or profile).radius + ball.radius
    n = cand.shape[0]
    fixed = [motion_of(r, profile, c if r.robot_id == c_id else None, r.robot_id == c_id)
             for r in world.ours if r.robot_id != b_id]
    # the region depends on where B stands: every candidate is evaluated with B there, at rest
    ok_lines = np.ones(2 * n, dtype=bool)
    rm = np.full(2 * n, np.nan)
    bm = np.full(2 * n, np.nan)
    if params.pass_test in ("region", "both"):
        for i in range(n):
            ours = fixed + [RobotMotion(cand[i], np.zeros(2), profile.acceleration, profile.braking, profile.max_speed)]
            chk = pass_lines_in_region(np.stack([a, cand[i]]), np.stack([cand[i], c]), ours, theirs,
                                       margin=params.region_margin, model=params.region_model, step=LINE_STEP)
            rm[[i, n + i]] = chk.margin
            ok_lines[[i, n + i]] &= chk.inside
    if params.pass_test in ("ball-aware", "both"):
        starts = np.concatenate([np.broadcast_to(a, cand.shape), cand])
        ends = np.concatenate([cand, np.broadcast_to(c, cand.shape)])
        speeds = np.concatenate([np.full(n, params.pass_speed), np.full(n, bc_speed)])
        chk = passes_are_safe(ball, starts, ends, speeds, theirs, min_margin=params.region_margin,
                              model=params.region_model, reach=reach, step=LINE_STEP)
        bm = np.asarray(chk.margin, dtype=float)
        ok_lines &= np.asarray(chk.safe, dtype=bool)
    ok_ab, ok_bc = ok_lines[:n], ok_lines[n:]
    worst_line = np.fmin(rm, bm)
    worst_line = np.where(np.isnan(worst_line), np.inf, worst_line)
    m_ab, m_bc = worst_line[:n], worst_line[n:]
    safe = ok_ab & ok_bc
    w = weights  # B's outgoing ball is taken at about its kick speed (bc_speed, docs/plays.md)
    ba = a - cand
    bc = c - cand
    turn = np.pi - np.arccos(np.clip(np.sum(ba * bc, axis=1) / (np.hypot(*ba.T) * np.hypot(*bc.T)), -1.0, 1.0))
    base = math.hypot(*(c - a))
    sides = np.concatenate([legs, np.full((n, 1), base)], axis=1)
    shape = sides.max(axis=1) / sides.min(axis=1) - 1.0
    worst = np.minimum(m_ab, m_bc)
    score = (w.margin * np.minimum(worst, 0.6) + w.length * np.minimum(legs.min(axis=1), w.length_cap)
             - w.travel * t_b - w.turn * turn - w.shape * shape)
    pool = safe if require_safe else np.ones(n, dtype=bool)
    if not np.any(pool):
        return None
    score = np.where(pool, score, -np.inf)
    i = int(np.argmax(score))
    return Spot(cand[i].copy(), float(score[i]), {
        "margin_ab": float(np.clip(m_ab[i], -99, 99)), "margin_bc": float(np.clip(m_bc[i], -99, 99)),
        "leg_ab": float(legs[i, 0]), "leg_bc": float(legs[i, 1]), "turn": float(turn[i]),
        "travel": float(t_b[i]), "safe": float(safe[i]), "candidates": float(n), "safe_candidates": float(safe.sum())})
