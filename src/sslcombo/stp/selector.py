"""The play selector: the selection procedure of the paper's sec. 4.4, as a state machine.

::

    if (A has a shoot line)                      -> ShootPlay
    else: C moves to open space with a shoot line -> OpenSpacePlay, then with C in place:
          if (pass line A->C in our dominant region) -> DirectPlay (A -> C)
          else: B moves to the vertex of the near-equilateral triangle whose pass lines both
                lie in our dominant region           -> OneTwoThreePlay
                (no such vertex: re-schedule -- C tries another open spot; after
                ``reschedules`` spots the team waits ``retry_delay`` and starts over)

The tests are the plays' applicability conditions (``ShootPlay.applicable``: a shoot line;
``DirectPlay.applicable``: the pass test and a feasible one-touch shot;
``OneTwoThreePlay.applicable``: B's vertex with both lines passing); the selector asks them in
the procedure's order. A forced play (``PlayParams.play``) skips the tests that would choose another play, and
``positioning="fixed"`` keeps C and B where they stand (the spots are their positions);
``positioning="search"`` replaces the open-space and vertex rules by the real-time search
(``SearchSetupPlay``: B and C move to the searched spots, re-searched every frame), then starts
the 1-2-3 shoot or the direct pass (the one with the higher predicted success when the play is
"auto") with the searched spots and kick speeds; the dominant-region tests are not asked. With
``PlayParams.selector = "adaptive"`` a ``stp.adaptive.PlayLearner`` picks the play at the first
decision of the attack, from the situation's class (``situation_class``), and that play then runs
as a forced one (``choice`` says which, for the update after the outcome). Every
decision is logged as a ``Decision`` (``Selector.decisions``), with the judgements it rests on.
The judgements run only here, at decision points, never per tick.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field, replace

import numpy as np

from ..errors import StateError
from ..world.state import WorldState
from . import evaluation as ev
from .adaptive import PlayLearner, situation_class
from .play import Play, PlayStatus
from .plays.attack import DirectPlay, OneTwoThreePlay, ShootPlay
from .plays.common import PlayContext
from .plays.search_setup import SearchSetupPlay
from .plays.support import OpenSpacePlay
from .positioning_search import PositioningSearch
from .success_model import load_success_model

IN_PLACE = 0.1  #: [m] C closer than this to its spot needs no open-space move
BALL_AT_REST = 0.2  #: [m/s] the procedure starts only with the ball (nearly) at rest


class Phase(enum.Enum):
    SELECT = "select"  #: choose what to do with the ball at A
    OPEN_SPACE = "open-space"  #: C moves to its open spot
    SEARCHED = "searched"  #: B and C stand on the searched spots: start the searched play
    RUN = "run"  #: an attacking play runs
    WAIT = "wait"  #: every spot failed; wait, then select again
    DONE = "done"  #: the attack is over (shot away or ball lost); wait for the ball to come to rest


@dataclass(frozen=True, slots=True)
class Decision:
    """One decision of the selection procedure and what it rests on."""

    t: float  #: [s]
    branch: str  #: "shoot", "direct-pass", "123", "open-space", "reschedule", "wait"
    reason: str
    a: int | None = None  #: robot ids of the roles
    b: int | None = None
    c: int | None = None
    c_spot: tuple | None = None  #: [m]
    b_spot: tuple | None = None  #: [m]
    judgements: dict = field(default_factory=dict)  #: JSON-able details (margins, open angles, ...)

    def to_dict(self) -> dict:
        d = {"t": self.t, "branch": self.branch, "reason": self.reason, "a": self.a, "b": self.b, "c": self.c}
        if self.c_spot is not None:
            d["c_spot"] = list(self.c_spot)
        if self.b_spot is not None:
            d["b_spot"] = list(self.b_spot)
        d.update(self.judgements)
        return d


def _xy(p) -> tuple[float, float]:
    return (float(p[0]), float(p[1]))


class Selector:
    """Chooses the next play whenever none is running (see the module docstring)."""

    def __init__(self, ctx: PlayContext, roles: dict | None = None, learner: PlayLearner | None = None,
                 rng: np.random.Generator | None = None) -> None:
        """``rng``: our AI's generator (the search's candidates, the adaptive selector's choices)."""
        if ctx.params.selector == "adaptive" and (learner is None or rng is None):
            raise StateError("selector 'adaptive' needs a PlayLearner and a random generator (TeamAI(learner=..., "
                             "rng=...))")
        if ctx.params.positioning == "search" and rng is None:
            raise StateError("positioning 'search' needs a random generator for its candidates (TeamAI(rng=...))")
        self.ctx = ctx
        self.learner = learner
        self.rng = rng
        #: the adaptive selector's pick for this attack: {"class", "play", "values"} (None: not yet / not adaptive)
        self.choice: dict | None = None
        #: the real-time search (``positioning="search"``), drawing its candidates from ``rng``
        self.search = (PositioningSearch(load_success_model(), ctx.params, rng)
                       if ctx.params.positioning == "search" else None)
        self._searched = None
        self.fixed_roles = dict(roles) if roles else None
        self.phase = Phase.SELECT
        self.decisions: list[Decision] = []
        self.tried: list[np.ndarray] = []  #: C spots that failed since the last fresh start
        self.roles: dict[str, int] = {}  #: the roles of the current decision
        self.c_spot: np.ndarray | None = None
        self._wait_until = -math.inf
        self._forced_reason = ""

    # -- helpers ---------------------------------------------------------------------------
    def _log(self, world: WorldState, branch: str, reason: str, **kw) -> None:
        self.decisions.append(Decision(float(world.time), branch, reason, self.roles.get("A"), self.roles.get("B"),
                                       self.roles.get("C"), **kw))

    def _pick_roles(self, world: WorldState) -> dict[str, int] | None:
        """A: the fixed A, or the robot nearest (in time) to the ball; C: the most advanced other; B: the rest."""
        ids = sorted(r.robot_id for r in world.ours)
        if self.fixed_roles:
            roles = {k: v for k, v in self.fixed_roles.items() if v in ids}
            return roles if "A" in roles else None
        if not ids:
            return None
        prof = self.ctx.profile
        from .plays.common import TimeTo
        cost = TimeTo(prof)
        a = min(ids, key=lambda i: (cost(world, world.our(i)), i))
        rest = sorted((i for i in ids if i != a), key=lambda i: (-world.our(i).pos[0], i))
        roles = {"A": a}
        if rest:
            roles["C"] = rest[0]
        if len(rest) > 1:
            roles["B"] = rest[1]
        return roles

    @property
    def mode(self) -> str:
        """The play the procedure runs: the adaptive pick, else ``PlayParams.play``."""
        return self.choice["play"] if self.choice is not None else self.ctx.params.play

    def _adapt(self, world: WorldState, roles: dict) -> None:
        """The adaptive selector's pick for this attack (once), from what the team sees now."""
        if self.learner is None or self.choice is not None:
            return
        shoot = ShootPlay(self.ctx, roles)
        cls = situation_class(world, shoot.applicable(world))
        values = self.learner.values(cls)
        arm = self.learner.choose(cls, self.rng)
        self.choice = {"class": cls, "play": arm, "values": values}
        self._log(world, "adaptive", f"the learner picks {arm} in class {cls}", judgements={
            "adaptive_class": cls, "adaptive_play": arm, "adaptive_values": values, "adaptive_rule":
            self.learner.config.rule})

    def _ball_ready(self, world: WorldState) -> bool:
        return world.ball.status != "lost" and world.ball.speed < BALL_AT_REST

    # -- the procedure --------------------------------------------------------------------
    def next_play(self, world: WorldState, finished: Play | None) -> Play | None:
        """The play to start now (None: nothing to run this tick; robots hold)."""
        p = self.ctx.params
        if finished is not None:
            self._after(world, finished)
        if self.phase is Phase.WAIT:
            if world.time < self._wait_until:
                return None
            self.phase, self.tried = Phase.SELECT, []
        if self.phase is Phase.DONE:
            if not self._ball_ready(world):
                return None
            self.phase, self.tried = Phase.SELECT, []
        if self.phase is Phase.OPEN_SPACE:  # C is in place: the dominant region decides
            return self._decide(world)
        if self.phase is Phase.SEARCHED:
            return self._start_searched(world)
        if self.phase is not Phase.SELECT or not self._ball_ready(world):
            return None
        roles = self._pick_roles(world)
        if roles is None:
            return None
        self.roles = roles
        ball = np.asarray(world.ball.pos, dtype=float)
        if p.selector == "adaptive":
            self._adapt(world, roles)
        mode = self.mode
        if mode == "shoot":
            return self._start(world, ShootPlay(self.ctx, roles), "shoot", "forced")
        if mode == "auto":
            shoot = ShootPlay(self.ctx, roles)
            if shoot.applicable(world):
                return self._start(world, shoot, "shoot", shoot.why, judgements=shoot.judgement)
        if "C" not in roles:
            self._log(world, "wait", "no robot for C")
            return self._wait(world)
        c = world.our(roles["C"])
        if p.positioning == "search":
            return self._start_search(world)
        if p.positioning == "fixed":
            spot = np.asarray(c.pos, dtype=float).copy()
        else:
            found = ev.open_space_for_shot(world, c.robot_id, ball, self.ctx.profile, self.ctx.ball, p,
                                           exclude=self.tried, opponent_profile=self.ctx.opponent_profile,
                                           redirect=self.ctx.skill.redirect)
            if found is None:
                self._log(world, "reschedule", "no open space with a shoot line for C")
                return self._reschedule(world, None)
            spot = found.pos
        self.c_spot = spot
        if mode == "123":  # forced: B's vertex now; C and B move in the play's set-up
            return self._start_123(world, forced=True, before={})
        self.phase = Phase.OPEN_SPACE
        if math.hypot(*(c.pos - spot)) > IN_PLACE:
            return self._start(world, OpenSpacePlay(self.ctx, spot), "open-space", "C moves to open space",
                               keep_phase=True, c_spot=_xy(spot))
        return self._decide(world)

    def _decide(self, world: WorldState) -> Play | None:
        """With C on its spot: the direct play if it is applicable, else the 1-2-3 shoot."""
        self.phase = Phase.SELECT
        spot = self.c_spot
        direct = DirectPlay(self.ctx, spot, self.roles)
        if self.mode == "direct-pass":
            return self._start(world, direct, "direct-pass", "forced", c_spot=_xy(spot))
        if direct.applicable(world):
            return self._start(world, direct, "direct-pass", direct.why, c_spot=_xy(spot),
                               judgements=direct.judgement)
        before = {"a_to_c": direct.judgement["a_to_c"], "c_incidence_from_a": direct.judgement["c_incidence"]}
        return self._start_123(world, forced=False, before=before, why=direct.why)

    def _start_123(self, world: WorldState, forced: bool, before: dict, why: str = "") -> Play | None:
        p = self.ctx.params
        spot = self.c_spot
        b = world.our(self.roles["B"]) if "B" in self.roles else None
        b_spot = np.asarray(b.pos, dtype=float).copy() if (b is not None and p.positioning == "fixed") else None
        play = OneTwoThreePlay(self.ctx, b_spot, spot, self.roles, require_safe=not forced)
        ok = play.applicable(world)
        extra = {**before, **play.judgement}
        if not ok:
            self._log(world, "reschedule", play.why, c_spot=_xy(spot),
                      b_spot=None if play.b_spot is None else _xy(play.b_spot), judgements=extra)
            return self._reschedule(world, spot)
        reason = "forced" if forced else f"{why}; {play.why}"
        return self._start(world, play, "123", reason, c_spot=_xy(spot), b_spot=_xy(play.b_spot), judgements=extra)

    def _start_search(self, world: WorldState) -> Play:
        """B and C to the searched spots (``SearchSetupPlay``); the plays the search may choose."""
        p = self.ctx.params
        has_b = "B" in self.roles
        plays = {"123": ("123",), "direct-pass": ("direct-pass",)}.get(p.play, ("123", "direct-pass") if has_b
                                                                       else ("direct-pass",))
        if plays == ("123",) and not has_b:
            self._log(world, "wait", "no robot for B")
            return self._wait(world)
        self.search.reset()
        setup = SearchSetupPlay(self.ctx, self.search, self.roles, plays)
        self.phase = Phase.SELECT
        return self._start(world, setup, "search", f"B and C to the searched spots ({'/'.join(plays)})",
                           keep_phase=True)

    def _start_searched(self, world: WorldState) -> Play | None:
        """The searched play, with the searched spots and kick speeds."""
        ch = self._searched
        self.phase = Phase.SELECT
        p = self.ctx.params
        ctx = replace(self.ctx, params=replace(p, pass_speed=ch.pass_speed,
                                               redirect_speed=ch.redirect_speed if ch.redirect_speed is not None
                                               else p.redirect_speed))
        self.c_spot = ch.c
        judgements = {"search": ch.to_dict()}
        if ch.play == "123":
            play = OneTwoThreePlay(ctx, ch.b, ch.c, self.roles, require_safe=False)
            play.applicable(world)
            return self._start(world, play, "123", f"searched: P(success) {ch.p:.2f}", c_spot=_xy(ch.c),
                               b_spot=_xy(ch.b), judgements=judgements)
        return self._start(world, DirectPlay(ctx, ch.c, self.roles), "direct-pass", f"searched: P(success) {ch.p:.2f}",
                           c_spot=_xy(ch.c), judgements=judgements)

    def _start(self, world: WorldState, play: Play, branch: str, reason: str, keep_phase: bool = False,
               **kw) -> Play:
        self._log(world, branch, reason, **kw)
        if not keep_phase:
            self.phase = Phase.RUN
        return play

    def _reschedule(self, world: WorldState, spot) -> Play | None:
        if spot is not None:
            self.tried.append(np.asarray(spot, dtype=float))
        if len(self.tried) >= self.ctx.params.reschedules or spot is None or self.ctx.params.positioning == "fixed":
            return self._wait(world)
        self.phase = Phase.SELECT
        return None  # select again on the next tick, with the tried spots excluded

    def _wait(self, world: WorldState) -> None:
        self.phase = Phase.WAIT
        self._wait_until = world.time + self.ctx.params.retry_delay
        return None

    def _after(self, world: WorldState, play: Play) -> None:
        """Bookkeeping when ``play`` ended."""
        if isinstance(play, SearchSetupPlay):
            if play.status is PlayStatus.SUCCEEDED and play.choice is not None:
                self._searched = play.choice
                self.phase = Phase.SEARCHED
            else:
                self._log(world, "reschedule", f"the searched set-up did not finish ({play.reason})")
                self._wait(world)
            return
        if isinstance(play, OpenSpacePlay):
            if play.status is PlayStatus.SUCCEEDED:
                self.phase = Phase.OPEN_SPACE
            else:
                self._log(world, "reschedule", f"C did not reach its open spot ({play.reason})")
                self._reschedule(world, play.c_spot)
            return
        kicked = getattr(play, "_kicked", lambda: True)()
        if play.status is PlayStatus.FAILED and not kicked:
            self._log(world, "reschedule", f"{play.name} ended before the first kick ({play.reason})")
            self._reschedule(world, self.c_spot)
        else:
            self.phase = Phase.DONE
