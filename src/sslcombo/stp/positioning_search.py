"""Where to stand: a real-time search over B's and C's spots and the kick speeds (issue 15).

Every frame ``PositioningSearch.step`` rates a batch of candidates with the success model
(``stp.success_model`` on ``stp.success_features``) and returns the best 1-2-3 shoot (B's spot,
C's spot, A's and B's kick speeds) and the best direct pass (C's spot, A's kick speed):

- spots: ``b_spots`` for B and ``c_spots`` for C, a share ``local_share`` of them drawn around
  the incumbent (last frame's best, Gaussian ``local_sigma``), the rest uniformly over the
  field (C: from A's depth less ``c_behind`` to the goal line); the incumbent's own spots are
  always in; ``candidates`` (B, C) pairs and speeds are drawn from them;
- rules as constraints: inside the field by ``field_margin``, out of both defence areas, clear of
  every other robot, legs between ``PlayParams.min_pass`` and ``max_pass``, and each robot able to
  reach its spot within ``travel_budget`` (the trapezoid time from rest with the robot profile);
- warm start and hysteresis: the incumbent is rated again on the new world; a new best replaces
  it only if it is better by ``hysteresis`` (a probability), so the targets do not jitter
  between near-equal spots from frame to frame.

One ``numpy.random.Generator`` (given) draws the candidates, so a run is reproducible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import ConfigError
from ..profiles import RobotProfile
from ..world.ball_model import TwoPhaseBall
from .params import PlayParams
from .success_features import (FEATURES_123, FEATURES_DIRECT, Scene, features_123_pairs, features_direct_pairs,
                               shot_terms)
from .success_model import SuccessModel


@dataclass(frozen=True, slots=True)
class SearchParams:
    """How the search samples and what it allows. SI units."""

    candidates: int = 2048  #: (B, C, speeds) candidates of the 1-2-3 shoot rated per frame
    b_spots: int = 64  #: B spots drawn per frame (pairs are drawn among them)
    c_spots: int = 64  #: C spots drawn per frame (each also rated for the direct pass, at every pass speed)
    local_share: float = 0.3  #: share of the spots drawn around the incumbent
    local_sigma: float = 0.2  #: [m]
    pass_speeds: tuple = (2.0, 2.5, 3.0, 3.5)  #: [m/s] A's kick speeds considered
    redirect_speeds: tuple = (1.5, 2.0, 2.5, 3.0, 3.5)  #: [m/s] B's kick speeds considered
    hysteresis: float = 0.03  #: [1] a new best must beat the incumbent by this probability
    field_margin: float = 0.1  #: [m] beyond the robot radius, inside the field lines and out of defence areas
    clearance: float = 0.1  #: [m] beyond two robot radii, from every other robot
    c_behind: float = 1.0  #: [m] C's spots start this far behind A's depth
    travel_budget: float = 3.0  #: [s] B and C must be able to reach their spots within this

    def __post_init__(self) -> None:
        for k in ("candidates", "b_spots", "c_spots"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ConfigError(f"search parameter {k} must be an integer >= 1, got {v!r}")
        if not 0.0 <= self.local_share <= 1.0:
            raise ConfigError(f"search parameter local_share must be in [0, 1], got {self.local_share!r}")
        for k in ("local_sigma", "travel_budget"):
            if not (math.isfinite(getattr(self, k)) and getattr(self, k) > 0):
                raise ConfigError(f"search parameter {k} must be a finite number > 0, got {getattr(self, k)!r}")
        for k in ("pass_speeds", "redirect_speeds"):
            v = getattr(self, k)
            if not v or not all(isinstance(s, (int, float)) and math.isfinite(s) and s > 0 for s in v):
                raise ConfigError(f"search parameter {k} must be positive speeds [m/s], got {v!r}")
        for k in ("hysteresis", "field_margin", "clearance", "c_behind"):
            v = getattr(self, k)
            if not (math.isfinite(v) and v >= 0):
                raise ConfigError(f"search parameter {k} must be a finite number >= 0, got {v!r}")


@dataclass(frozen=True, slots=True)
class Choice:
    """The best candidate of one play."""

    play: str  #: "123" or "direct-pass"
    c: np.ndarray  #: [m] C's spot
    pass_speed: float  #: [m/s] A's kick
    p: float  #: predicted P(success)
    b: np.ndarray | None = None  #: [m] B's spot (1-2-3 shoot)
    redirect_speed: float | None = None  #: [m/s] B's kick (1-2-3 shoot)
    features: dict = field(default_factory=dict)  #: the model's raw features of this candidate
    rated: int = 0  #: candidates rated this frame for this play

    def to_dict(self) -> dict:
        d = {"play": self.play, "c_spot": [float(v) for v in self.c], "pass_speed": self.pass_speed,
             "p_success": self.p, "rated": self.rated, "features": {k: float(v) for k, v in self.features.items()}}
        if self.b is not None:
            d.update(b_spot=[float(v) for v in self.b], redirect_speed=self.redirect_speed)
        return d


def travel_time(start, spots, profile: RobotProfile) -> np.ndarray:
    """[s] trapezoid time from rest at ``start`` to each spot (acceleration, top speed of ``profile``)."""
    d = np.hypot(spots[:, 0] - start[0], spots[:, 1] - start[1])
    a, v = profile.acceleration, profile.max_speed
    d_acc = v * v / (2 * a)
    return np.where(d <= d_acc, np.sqrt(2 * d / a), v / a + (d - d_acc) / v)


class PositioningSearch:
    """The search with its memory (the incumbents); one per team AI."""

    def __init__(self, model: SuccessModel, params: PlayParams, rng: np.random.Generator,
                 search: SearchParams = SearchParams()) -> None:
        self.model = model
        self.params = params
        self.search = search
        self.rng = rng
        self.best_123: Choice | None = None
        self.best_direct: Choice | None = None

    def reset(self) -> None:
        """Forget the incumbents (a new attack)."""
        self.best_123 = self.best_direct = None

    # -- candidates ---------------------------------------------------------------------------
    def _spots(self, n: int, box, around) -> np.ndarray:
        sp = self.search
        n_loc = int(round(sp.local_share * n)) if around is not None else 0
        lo, hi = box
        pts = self.rng.uniform(lo, hi, size=(n, 2))
        if n_loc:
            pts[:n_loc] = np.asarray(around, dtype=float) + self.rng.normal(0.0, sp.local_sigma, size=(n_loc, 2))
            pts[0] = around
        return pts

    def _legal(self, field, spots, others, profile: RobotProfile) -> np.ndarray:
        sp = self.search
        m = profile.radius + sp.field_margin
        ok = np.asarray(field.in_field(spots, margin=m), dtype=bool)
        ok &= ~np.asarray(field.in_defense_area(spots, True, m), dtype=bool)
        ok &= ~np.asarray(field.in_defense_area(spots, False, m), dtype=bool)
        if len(others):
            o = np.asarray(others, dtype=float).reshape(-1, 2)
            d = np.hypot(spots[:, None, 0] - o[None, :, 0], spots[:, None, 1] - o[None, :, 1])
            ok &= d.min(axis=1) >= 2 * profile.radius + sp.clearance
        return ok

    # -- one frame --------------------------------------------------------------------------
    def step(self, field, ball_pos, b_pos, c_pos, others, opponents, profile: RobotProfile, ball: TwoPhaseBall,
             opponent_profile: RobotProfile | None = None, *, plays=("123", "direct-pass")) -> dict:
        """The best choice of each play in ``plays`` this frame ({play: Choice or None}).

        ``ball_pos``: where A kicks from; ``b_pos``, ``c_pos``: where B and C are now (their spots
        must be reachable from there; ``b_pos`` None: no B, no 1-2-3 shoot); ``others``: every
        robot but B and C (ours, A included, and theirs) that a spot must keep clear of;
        ``opponents``: the opponents' positions (the model's defenders).
        """
        sp, pp = self.search, self.params
        a = np.asarray(ball_pos, dtype=float)
        scene = Scene(field, opponents, ball, opponent_profile or profile, profile, pp.shot_speed)
        hl, hw = field.half_length, field.half_width
        c_box = ((max(-hl, a[0] - sp.c_behind), -hw), (hl, hw))
        inc_c = self.best_123.c if (self.best_123 is not None and "123" in plays) else (
            self.best_direct.c if self.best_direct is not None else None)
        C = self._spots(sp.c_spots, c_box, inc_c)
        ok_c = self._legal(field, C, others, profile)
        ok_c &= travel_time(np.asarray(c_pos, dtype=float), C, profile) <= sp.travel_budget
        shots = shot_terms(scene, C)
        out = {}
        if "direct-pass" in plays:
            out["direct-pass"] = self._direct(scene, a, C, ok_c, shots)
        if "123" in plays and b_pos is not None:
            inc_b = self.best_123.b if self.best_123 is not None else None
            B = self._spots(sp.b_spots, ((-hl, -hw), (hl, hw)), inc_b)
            ok_b = self._legal(field, B, others, profile)
            ok_b &= travel_time(np.asarray(b_pos, dtype=float), B, profile) <= sp.travel_budget
            out["123"] = self._one_two_three(scene, a, B, ok_b, C, ok_c, shots)
        return out

    def _keep(self, best: Choice, incumbent: Choice | None) -> Choice:
        if incumbent is None or best.p > incumbent.p + self.search.hysteresis:
            return best
        return incumbent

    def _direct(self, scene: Scene, a, C, ok_c, shots) -> Choice | None:
        pp, sp = self.params, self.search
        speeds = np.asarray(sp.pass_speeds, dtype=float)
        ic = np.repeat(np.arange(C.shape[0]), speeds.size)
        vp = np.tile(speeds, C.shape[0])
        F = features_direct_pairs(scene, a, C, ic, vp, shots)
        leg = F[:, FEATURES_DIRECT.index("leg_ac")]
        valid = ok_c[ic] & (leg >= pp.min_pass) & (leg <= pp.max_pass)
        p = np.where(valid, self.model.predict("direct-pass", F), -1.0)
        inc = None
        if self.best_direct is not None:  # the incumbent, rated again on this frame's world
            inc = self._rate_direct(scene, a, self.best_direct, pp)
        k = int(np.argmax(p))
        if p[k] < 0:
            self.best_direct = inc
            return inc
        best = Choice("direct-pass", C[ic[k]].copy(), float(vp[k]), float(p[k]),
                      features=dict(zip(FEATURES_DIRECT, F[k])), rated=int(p.size))
        self.best_direct = self._keep(best, inc)
        return self.best_direct

    def _rate_direct(self, scene, a, c: Choice, pp) -> Choice | None:
        F = features_direct_pairs(scene, a, c.c[None], np.zeros(1, dtype=np.int64), np.array([c.pass_speed]))
        leg = F[0, FEATURES_DIRECT.index("leg_ac")]
        if not pp.min_pass <= leg <= pp.max_pass:
            return None
        return Choice("direct-pass", c.c, c.pass_speed, float(self.model.predict("direct-pass", F)[0]),
                      features=dict(zip(FEATURES_DIRECT, F[0])), rated=c.rated)

    def _one_two_three(self, scene: Scene, a, B, ok_b, C, ok_c, shots) -> Choice | None:
        pp, sp = self.params, self.search
        n = sp.candidates
        VP = np.asarray(sp.pass_speeds, dtype=float)
        VR = np.asarray(sp.redirect_speeds, dtype=float)
        inc = self.best_123
        if inc is not None:  # its speeds are the last entries; its spots are B[0] and C[0]
            VP, VR = np.append(VP, inc.pass_speed), np.append(VR, inc.redirect_speed)
        ib = self.rng.integers(0, B.shape[0], n)
        ic = self.rng.integers(0, C.shape[0], n)
        ivp = self.rng.integers(0, len(sp.pass_speeds), n)
        ivr = self.rng.integers(0, len(sp.redirect_speeds), n)
        if inc is not None:  # the incumbent, rated exactly on this frame's world
            ib[0], ic[0], ivp[0], ivr[0] = 0, 0, VP.size - 1, VR.size - 1
        F = features_123_pairs(scene, a, B, C, ib, ic, ivp, ivr, VP, VR, shots)
        vp, vr = VP[ivp], VR[ivr]
        lab = F[:, FEATURES_123.index("leg_ab")]
        lbc = F[:, FEATURES_123.index("leg_bc")]
        valid = ok_b[ib] & ok_c[ic] & (lab >= pp.min_pass) & (lab <= pp.max_pass) & (lbc >= pp.min_pass) \
            & (lbc <= pp.max_pass)
        p = np.where(valid, self.model.predict("123", F), -1.0)
        incumbent = None
        if inc is not None and valid[0]:
            incumbent = Choice("123", C[0].copy(), float(vp[0]), float(p[0]), B[0].copy(), float(vr[0]),
                               dict(zip(FEATURES_123, F[0])), int(n))
        k = int(np.argmax(p))
        if p[k] < 0:
            self.best_123 = incumbent
            return incumbent
        best = Choice("123", C[ic[k]].copy(), float(vp[k]), float(p[k]), B[ib[k]].copy(), float(vr[k]),
                      dict(zip(FEATURES_123, F[k])), int(n))
        self.best_123 = self._keep(best, incumbent)
        return self.best_123
