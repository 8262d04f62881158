"""``positioning = "search"``: B and C go where the real-time search says, re-searched every frame.

``SearchSetupPlay`` is the set-up before the 1-2-3 shoot or the direct pass: every tick it runs
``stp.positioning_search.PositioningSearch`` on the world (warm-started from the last frame's
best, with hysteresis), moves B and C towards the current best spots (facing the ball) and lines
A up towards the first receiver. It succeeds when A is lined up and B and C hold their spots;
``choice`` is then the candidate the selector starts the attacking play with (its spots and its
kick speeds). Its debug shapes show the chosen spots, the pass lines and the predicted success.
"""

from __future__ import annotations

import enum

import numpy as np

from ... import debug as dbg
from ...world.state import WorldState
from ..play import Play, PlayOutput, PlayStep, Role
from ..positioning_search import Choice, PositioningSearch
from ..tactics.holding import Hold
from ..tactics.kicking import PrepareKick
from .common import PlayContext, Termination, TimeTo


class StepSearch(enum.Enum):
    MOVE = "search-setup"


class HoldSearched(Hold):
    """``Hold`` of a spot that the play moves every frame (``spot_fn()``)."""

    def __init__(self, ctx, spot_fn, name: str) -> None:
        super().__init__(ctx, spot_fn(), None, name)
        self.spot_fn = spot_fn

    def tick(self, world, robot):
        spot = self.spot_fn()
        if spot is not None:
            self.spot = np.asarray(spot, dtype=float)
        return super().tick(world, robot)


class SearchSetupPlay(Play):
    """A lines up, B and C take the searched spots; ``choice`` is the plan once they are there."""

    name = "search-setup"

    def __init__(self, ctx: PlayContext, search: PositioningSearch, roles: dict, plays: tuple) -> None:
        super().__init__()
        self.ctx = ctx
        self.search = search
        self.ids = dict(roles)
        self.plays = tuple(plays)
        self.termination = Termination(ctx)
        self.choice: Choice | None = None
        self.frames = 0  #: frames searched
        self.t0: float | None = None  #: [s] when the set-up began (its spots must be reachable by its deadline)

    def _others(self, world: WorldState, skip) -> np.ndarray:
        pts = [r.pos for r in world.ours if r.robot_id not in skip] + [r.pos for r in world.theirs]
        return np.asarray(pts, dtype=float).reshape(-1, 2)

    def update(self, world: WorldState) -> Choice | None:
        """Search on ``world``; keeps and returns the best choice over the allowed plays."""
        b = world.our(self.ids["B"]) if "B" in self.ids else None
        c = world.our(self.ids["C"])
        if c is None:
            return self.choice
        opp = np.asarray([r.pos for r in world.theirs], dtype=float).reshape(-1, 2)
        if self.t0 is None:
            self.t0 = float(world.time)
        left = self.search.search.travel_budget - (float(world.time) - self.t0)
        found = self.search.step(world.field, np.asarray(world.ball.pos, dtype=float), None if b is None else b.pos,
                                 c.pos, self._others(world, {self.ids.get("B"), self.ids["C"]}), opp,
                                 self.ctx.profile, self.ctx.ball, self.ctx.opponent_profile, plays=self.plays,
                                 budget=left)
        best = [ch for ch in found.values() if ch is not None]
        self.frames += 1
        if not best:
            return self.choice
        top = max(best, key=lambda ch: ch.p)
        # the play switches only for a clear gain, like the spots (the search's hysteresis)
        cur = None if self.choice is None else found.get(self.choice.play)
        if cur is not None and top.play != cur.play and top.p <= cur.p + self.search.search.hysteresis:
            top = cur
        self.choice = top
        return top

    def roles(self) -> tuple[Role, ...]:
        prof = self.ctx.profile
        return tuple(Role(r, TimeTo(prof)) for r in ("A", "B", "C") if r in self.ids)

    def _spot(self, role: str):
        def spot():
            ch = self.choice
            if ch is None:
                return None
            if role == "B":  # a direct pass leaves B where it holds (it used to send B onto C's spot)
                return ch.b if ch.play == "123" else None
            return ch.c
        return spot

    def _first_receiver(self, world: WorldState) -> np.ndarray:
        ch = self.choice
        if ch is None:
            return world.field.their_goal
        return ch.b if ch.play == "123" else ch.c

    def build_steps(self, world: WorldState, assignment: dict[str, int]) -> list[PlayStep]:
        if self.choice is None:
            self.update(world)
        tactics = {"A": PrepareKick(self.ctx.skill, self._first_receiver),
                   "C": HoldSearched(self.ctx.skill, self._spot("C"), "position-for-shot")}
        if "B" in self.ids:
            tactics["B"] = HoldSearched(self.ctx.skill, self._spot("B"), "position-for-redirect")
        return [PlayStep(StepSearch.MOVE.value, tactics, tuple(tactics), self.ctx.params.setup_timeout)]

    def tick(self, world: WorldState, assignment: dict[str, int]) -> PlayOutput:
        self.update(world)
        out = super().tick(world, assignment)
        ch = self.choice
        if ch is not None:
            a = tuple(float(v) for v in world.ball.pos)
            spots = ([ch.b] if ch.b is not None and ch.play == "123" else []) + [ch.c]
            pts = [a] + [(float(p[0]), float(p[1])) for p in spots]
            shapes = [dbg.Path(tuple(pts), "#7fdfff", f"search: {ch.play} P={ch.p:.2f}", "positioning")]
            shapes += [dbg.Point(p, "#7fdfff", lbl, "positioning") for p, lbl in
                       zip(pts[1:], (["B", "C"] if len(pts) == 3 else ["C"]))]
            out.debug.extend(shapes)
        return out

    def terminated(self, world: WorldState, step: PlayStep, assignment: dict[str, int]) -> str | None:
        if self.choice is None:
            return "the search found no spot within the rules"
        return self.termination.check(world, kicked=False)
