"""Where to stand: a real-time search over B's and C's spots and the kick speeds (issue 15).

Every frame ``PositioningSearch.step`` rates a batch of candidates with the success model
(``stp.success_model`` on ``stp.success_features``) and returns the best 1-2-3 shoot (B's spot,
C's spot, A's and B's kick speeds) and the best direct pass (C's spot, A's kick speed):

- spots: ``b_spots`` for B and ``c_spots`` for C, a share ``local_share`` of them drawn around
  the incumbent (last frame's best, Gaussian ``local_sigma``), the rest uniformly over the
  field (C: from A's depth less ``c_behind`` to the goal line); the incumbent's own spots are
  always in; (B, C) pairs and kick speeds are drawn from them until ``candidates`` candidates
  (with the direct passes: every C spot at every pass speed) have been rated in full;
- rules as constraints: inside the field by ``field_margin``, out of both defence areas, clear of
  every other robot, legs between ``PlayParams.min_pass`` and ``max_pass``, each robot able to
  reach its spot within ``travel_budget`` (the trapezoid time from rest with the robot profile;
  a set-up passes what is left of it since it began, so that spots re-searched every frame cannot
  drift out of reach of the set-up's time limit), no opponent on either pass (``opponent_clear``),
  C within ``max_shot`` of the goal (inside the model's training data), our own robots off
  the ball's path by ``min_clear``, and the ball reaching B and C before it stops; the model
  itself holds each feature inside the range of its training data (no extrapolation);
- warm start and hysteresis: the incumbent is rated again on the new world; a new best replaces
  it only if it is better by ``hysteresis`` (a probability), so the targets do not jitter
  between near-equal spots from frame to frame.

One ``numpy.random.Generator`` (given) draws the candidates, so a run is reproducible.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import ConfigError
from ..profiles import RobotProfile
from ..world.ball_model import TwoPhaseBall
from .params import PlayParams
from .success_features import FEATURES_123, FEATURES_DIRECT, Scene, rate_123, rate_direct, shot_terms, spot_rules
from .success_model import SuccessModel


@dataclass(frozen=True, slots=True)
class SearchParams:
    """How the search samples and what it allows. SI units."""

    #: candidates rated in full per frame (1-2-3 shoots and direct passes together): the 1-2-3
    #: shoot's (B, C, speeds) pairs are drawn among the allowed spots in up to ``batches`` batches
    #: until the count is reached (the first ``first_batch`` x what the last yield says is missing,
    #: then the shortfall); the kernel stops rating at the count, so a generous batch costs only its draw
    candidates: int = 2000
    first_batch: float = 1.5
    batches: int = 3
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
    #: [m] C shoots from at most this far from the goal centre: the model is fitted on trials with
    #: C within 3.5 m (``situations_positioning``); its edge has few trials, and a maximiser goes
    #: where the model errs high, so the search stays inside
    max_shot: float = 3.0
    #: [m] our own robots keep this far from the ball's path (``own_clearance``: C off A->B, A off
    #: B->C, A and B off C's shot): a robot radius plus the ball's plus a margin for aim errors
    min_clear: float = 0.25
    #: [m] beyond an opponent's radius plus the ball's, every opponent keeps this far from both
    #: passes: a robot standing on a pass stops the ball where it stands. The model cannot see
    #: this: its training trials never have a still robot on a line (``check_lines_clear``), so
    #: it is a rule of the search, as the model's domain
    opponent_clear: float = 0.05
    #: [s] the least travel budget once the set-up's deadline (``step``'s ``budget``) has nearly
    #: run out: small corrections of the spots stay allowed
    min_budget: float = 0.5
    #: [m] the incumbent keeps its place while no opponent comes nearer to its passes than
    #: ``opponent_clear`` less this: a maximiser picks passes at the rule's edge, where the
    #: opponents' vision noise would drop and re-admit them frame after frame
    rule_grace: float = 0.03

    def __post_init__(self) -> None:
        for k in ("candidates", "b_spots", "c_spots", "batches"):
            v = getattr(self, k)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ConfigError(f"search parameter {k} must be an integer >= 1, got {v!r}")
        if not 0.0 <= self.local_share <= 1.0:
            raise ConfigError(f"search parameter local_share must be in [0, 1], got {self.local_share!r}")
        for k in ("local_sigma", "travel_budget", "max_shot", "first_batch"):
            if not (math.isfinite(getattr(self, k)) and getattr(self, k) > 0):
                raise ConfigError(f"search parameter {k} must be a finite number > 0, got {getattr(self, k)!r}")
        for k in ("pass_speeds", "redirect_speeds"):
            v = getattr(self, k)
            if not v or not all(isinstance(s, (int, float)) and math.isfinite(s) and s > 0 for s in v):
                raise ConfigError(f"search parameter {k} must be positive speeds [m/s], got {v!r}")
        for k in ("hysteresis", "field_margin", "clearance", "c_behind", "min_clear", "opponent_clear", "min_budget",
                  "rule_grace"):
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
    #: candidates rated by the model this frame for this play (features and P computed: those whose
    #: spots and legs are within the rules; the own-clearance rule is checked on them)
    rated: int = 0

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
        self._rated_direct = 0
        self._yield = 1.0  #: share of the drawn 1-2-3 pairs that were rated in full, last frame
        self._grids: dict = {}  #: the direct passes' index arrays, by (C spots, speeds, incumbent)
        self._scene = None  #: (ids of the field, ball and profiles, the scene built from them)
        self._block = 0.0  #: [m] how far opponents keep from the passes (set each frame)
        #: the pass speeds, and one slot for the direct pass's incumbent's
        self._direct_speeds = np.append(np.asarray(search.pass_speeds, dtype=float), 0.0)
        self._speeds_123 = (self._direct_speeds.copy(), np.append(np.asarray(search.redirect_speeds, dtype=float), 0.0))

    def reset(self) -> None:
        """Forget the incumbents (a new attack)."""
        self.best_123 = self.best_direct = None

    # -- candidates ---------------------------------------------------------------------------
    def _spots(self, n: int, box, around) -> np.ndarray:
        """``n`` spots in ``box``; with an incumbent, the first is it and a share are drawn around it."""
        sp = self.search
        lo, hi = np.asarray(box[0], dtype=float), np.asarray(box[1], dtype=float)
        u = self.rng.random((n, 2))
        pts = lo + u * (hi - lo)
        if around is not None:
            k = max(1, int(round(sp.local_share * n)))
            pts[:k] = np.asarray(around, dtype=float) + self.rng.normal(0.0, sp.local_sigma, size=(k, 2))
            pts[0] = around
        return pts

    def _allowed(self, field, spots, start, others, profile: RobotProfile, centre, r_lo, r_hi,
                 budget: float) -> np.ndarray:
        """The rules of each spot (``_spot_rules``) for a robot now at ``start``."""
        sp = self.search
        ok = np.empty(spots.shape[0], dtype=np.bool_)
        spot_rules(spots, np.asarray(start, dtype=float), others, self._scene[1].area, profile.radius + sp.field_margin,
                    (2 * profile.radius + sp.clearance) ** 2, profile.acceleration, profile.max_speed,
                    budget, np.asarray(centre, dtype=float), float(r_lo), float(r_hi), ok)
        return ok

    # -- one frame --------------------------------------------------------------------------
    def step(self, field, ball_pos, b_pos, c_pos, others, opponents, profile: RobotProfile, ball: TwoPhaseBall,
             opponent_profile: RobotProfile | None = None, *, plays=("123", "direct-pass"),
             budget: float | None = None) -> dict:
        """The best choice of each play in ``plays`` this frame ({play: Choice or None}).

        ``ball_pos``: where A kicks from; ``b_pos``, ``c_pos``: where B and C are now (their spots
        must be reachable from there; ``b_pos`` None: no B, no 1-2-3 shoot); ``others``: every
        robot but B and C (ours, A included, and theirs) that a spot must keep clear of;
        ``opponents``: the opponents' positions (the model's defenders). ``budget`` [s]: the time
        B and C have left to reach their spots (default ``travel_budget``; at least ``min_budget``).
        """
        sp = self.search
        budget = sp.travel_budget if budget is None else max(min(float(budget), sp.travel_budget), sp.min_budget)
        a = np.asarray(ball_pos, dtype=float)
        key = (id(field), id(ball), id(opponent_profile), id(profile))
        if self._scene is None or self._scene[0] != key:  # the parts of the scene that stay from frame to frame
            self._scene = (key, Scene(field, opponents, ball, opponent_profile or profile, profile,
                                      self.params.shot_speed))
        scene = self._scene[1].with_opponents(opponents)
        hl, hw = field.half_length, field.half_width
        c_box = ((max(-hl, a[0] - sp.c_behind), -hw), (hl, hw))
        inc = self.best_123 if "123" in plays else None
        inc_c = inc.c if inc is not None else (self.best_direct.c if self.best_direct is not None else None)
        C = self._spots(sp.c_spots, c_box, inc_c)
        if self.best_direct is not None and inc is not None:  # the direct pass's incumbent spot too
            C[-1] = self.best_direct.c
        with_b = "123" in plays and b_pos is not None
        B = self._spots(sp.b_spots, ((-hl, -hw), (hl, hw)), inc.b if inc is not None else None) if with_b else C[:0]
        others = np.ascontiguousarray(np.asarray(others, dtype=float).reshape(-1, 2))
        ok_c = self._allowed(field, C, c_pos, others, profile, field.their_goal, 0.0, sp.max_shot, budget)
        self._block = scene.rob[0] + sp.opponent_clear
        shots = shot_terms(scene, C)
        out = {}
        rated = 0
        if "direct-pass" in plays:
            out["direct-pass"] = self._direct(scene, a, C, ok_c, shots)
            rated = self._rated_direct
        if with_b:
            ok_b = self._allowed(field, B, b_pos, others, profile, a, *self._legs(), budget)  # the first leg: B's only
            out["123"] = self._one_two_three(scene, a, B, ok_b, C, ok_c, shots, max(sp.candidates - rated, 1))
        return out

    def _keep(self, best: Choice | None, incumbent: Choice | None) -> Choice | None:
        """The incumbent, unless the new best beats it by the hysteresis."""
        if incumbent is None or (best is not None and best.p > incumbent.p + self.search.hysteresis):
            return best
        return incumbent

    def _legs(self):
        return (self.params.min_pass, self.params.max_pass)

    def _direct(self, scene: Scene, a, C, ok_c, shots) -> Choice | None:
        sp = self.search
        inc = self.best_direct
        VP = self._direct_speeds
        n_c, n_v = C.shape[0], len(sp.pass_speeds)
        key = (n_c, n_v, inc is not None)
        if key not in self._grids:  # every C spot at every pass speed (and one slot for the incumbent)
            ic = np.repeat(np.arange(n_c), n_v)
            ivp = np.tile(np.arange(n_v), n_c)
            if inc is not None:
                ic, ivp = np.append(ic, 0), np.append(ivp, n_v)
            self._grids[key] = (ic, ivp)
        ic, ivp = self._grids[key]
        if inc is not None:  # rated again exactly: C's spot (C[0] or C[-1]) at its own speed
            VP[n_v] = inc.pass_speed
            ic[-1] = 0 if (C[0, 0] == inc.c[0] and C[0, 1] == inc.c[1]) else n_c - 1
        P, F, rated = rate_direct(scene, a, C, ic, ivp, VP, model=self.model.plays["direct-pass"], ok_c=ok_c,
                                  legs=self._legs(), shots=shots, arrive=True, block=self._block)
        self._rated_direct = rated
        incumbent = None
        if inc is not None and P[-1] < 0:  # dropped: again with the pass rule's grace (vision noise)
            p1, f1, _ = rate_direct(scene, a, C, ic[-1:], ivp[-1:], VP, model=self.model.plays["direct-pass"],
                                    ok_c=ok_c, legs=self._legs(), shots=shots, arrive=True,
                                    block=self._block - sp.rule_grace)
            P[-1], F[-1] = p1[0], f1[0]
        if inc is not None and P[-1] >= 0:
            incumbent = Choice("direct-pass", C[ic[-1]].copy(), float(VP[-1]), float(P[-1]),
                               features=dict(zip(FEATURES_DIRECT, F[-1])), rated=rated)
        k = int(np.argmax(P))
        best = None if P[k] < 0 else Choice("direct-pass", C[ic[k]].copy(), float(VP[ivp[k]]), float(P[k]),
                                            features=dict(zip(FEATURES_DIRECT, F[k])), rated=rated)
        self.best_direct = self._keep(best, incumbent)
        return self.best_direct

    def _one_two_three(self, scene: Scene, a, B, ok_b, C, ok_c, shots, target: int) -> Choice | None:
        """The best 1-2-3 shoot among pairs drawn until at least ``target`` were rated in full; each
        drawn (B spot, C spot, pass speed) is rated at every redirect speed (the spots' terms shared)."""
        sp = self.search
        inc = self.best_123
        VP, VR = self._speeds_123
        nvp = len(sp.pass_speeds)
        ip_inc = ir_inc = 0
        if inc is not None:  # its spots are B[0] and C[0]; its speeds are grid entries (else extra slots)
            ip_inc, ir_inc = _slot(VP, nvp, inc.pass_speed), _slot(VR, len(sp.redirect_speeds), inc.redirect_speed)
        VR = VR if ir_inc == VR.size - 1 else VR[:-1]
        nvr = VR.size
        # pairs among the allowed spots only (the rules are checked per spot once)
        jb, jc = np.flatnonzero(ok_b), np.flatnonzero(ok_c)
        if jb.size == 0 or jc.size == 0:
            self.best_123 = None
            return None
        # the first batch from the last frame's yield (rated / looked at), so that one batch nearly always does
        batches, rated = [], 0
        highs = np.array([[jb.size], [jc.size], [nvp]], dtype=float)
        n = int(math.ceil(target / nvr * min(sp.first_batch / max(self._yield, 0.2), 2.5)))
        empty = _NO_INDEX
        model = self.model.plays["123"]
        for _ in range(sp.batches):
            r = (self.rng.random((3, n)) * highs).astype(np.int64)  # uniform indices (faster than integers)
            ib, ic, ivp = jb[r[0]], jc[r[1]], r[2]
            if inc is not None and not batches:  # the incumbent, rated exactly on this frame's world
                ib[0], ic[0], ivp[0] = 0, 0, ip_inc
            P, F, k_rated, looked = rate_123(scene, a, B, C, ib, ic, ivp, empty, VP, VR, model=model, ok_b=ok_b, ok_c=ok_c,
                                     legs=self._legs(), min_clear=sp.min_clear, shots=shots, arrive=True,
                                     block=self._block, limit=target - rated)
            batches.append((P, F, ib, ic, ivp))
            rated += k_rated
            # the yield, smoothed over frames: one frame's odd draw does not overshoot the next one
            self._yield = 0.5 * self._yield + 0.5 * max(k_rated / (max(looked, 1) * nvr), 0.05)
            if rated >= target or k_rated == 0:
                break
            n = int(math.ceil((target - rated) * looked / k_rated * sp.first_batch)) + 4  # the shortfall at this yield
        incumbent = None
        P0, F0 = batches[0][0], batches[0][1]
        if inc is not None and P0[ir_inc] < 0:  # dropped: again with the pass rule's grace (vision noise)
            one = np.zeros(1, dtype=np.int64)
            p1, f1, _ = rate_123(scene, a, B, C, one, one, one + ip_inc, one + ir_inc, VP, VR, model=model,
                                 ok_b=ok_b, ok_c=ok_c, legs=self._legs(), min_clear=sp.min_clear, shots=shots,
                                 arrive=True, block=self._block - sp.rule_grace)
            P0[ir_inc], F0[ir_inc] = p1[0], f1[0]
        if inc is not None and P0[ir_inc] >= 0:
            incumbent = Choice("123", C[0].copy(), float(VP[ip_inc]), float(P0[ir_inc]), B[0].copy(),
                               float(VR[ir_inc]), dict(zip(FEATURES_123, F0[ir_inc])), rated)
        best = None
        for P, F, ib, ic, ivp in batches:
            k = int(np.argmax(P))
            if P[k] >= 0 and (best is None or P[k] > best.p):
                q = k // nvr
                best = Choice("123", C[ic[q]].copy(), float(VP[ivp[q]]), float(P[k]), B[ib[q]].copy(),
                              float(VR[k % nvr]), dict(zip(FEATURES_123, F[k])), rated)
        self.best_123 = self._keep(best, incumbent)
        if self.best_123 is not None and self.best_123.rated != rated:
            self.best_123 = replace(self.best_123, rated=rated)
        return self.best_123


_NO_INDEX = np.zeros(0, dtype=np.int64)  #: rate_123's ivr: every redirect speed


def _slot(speeds: np.ndarray, n_grid: int, v: float) -> int:
    """The index of speed ``v`` in the grid ``speeds[:n_grid]``, else (written there) the extra last slot."""
    for i in range(n_grid):
        if speeds[i] == v:
            return i
    speeds[-1] = v
    return speeds.size - 1
