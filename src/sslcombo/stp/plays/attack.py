"""Our team's three attacking plays of the selection procedure (paper sec. 4.4).

``ShootPlay``: A shoots at the widest open interval of the goal.

``DirectPlay`` (A -> C): C takes its spot (pre-aimed at the goal), A lines up and passes to
C's kicker, C shoots the moving ball at the goal mouth with a direct play (one touch).

``OneTwoThreePlay`` (the 1-2-3 shoot, Steps 1-4): C takes its open spot with a shoot line,
B takes the vertex of the near-equilateral triangle turned towards C (both chosen at selection
time), A kicks to B, B redirects to C with the direct play (its control mode from
``PlayParams.b_control``), C shoots at the goal mouth.

Each is a ``stp.play.Play`` with roles, applicability (``applicable``: the selection
procedure's test for it, whose details it keeps in ``judgement``), termination conditions and
steps; the 1-2-3 shoot's steps are the Enum ``Step123`` (the direct play's are ``StepDirect``).
"""

from __future__ import annotations

import enum
from dataclasses import replace

import numpy as np

from ...errors import StateError
from ...world.state import WorldState
from .. import evaluation as ev
from ..evaluation import POST_MARGIN
from ..finish_choice import c_turn_deg, choose, shipped_table
from ..play import Play, PlayStep, Role
from ..skills.shot_target import best_shot
from ..tactics.holding import Hold
from ..tactics.kicking import Pass, PrepareKick, Shoot
from ..tactics.receiving import PivotShoot, Receive
from ..tactics.redirecting import (Every, PositionForRedirect, PositionForShot, ReceiveAndRedirect,
                                   RedirectCourse)
from .common import PlayContext, Termination, TimeTo, pass_time, step_timeout


AIM_REFRESH = 0.1  #: [s] the goal aim and the next robot's contact point are refreshed this often


class StepShoot(enum.Enum):
    SHOOT = "shoot"


class StepDirect(enum.Enum):
    SETUP = "setup"  #: C to its spot, A lines up
    PASS = "pass"  #: A kicks to C
    SHOOT = "shoot"  #: C shoots the moving ball


class Step123(enum.Enum):
    SETUP = "setup"  #: Steps 1-2: C to open space, B to the vertex, A lines up
    PASS = "pass"  #: Step 3: A kicks to B
    REDIRECT = "redirect"  #: Step 3: B redirects to C (direct play)
    SHOOT = "shoot"  #: Step 4: C kicks towards the goal mouth (after a "receive" step if c_finish="receive")


class _Attack(Play):
    """Shared machinery: the termination conditions and the first kick's bookkeeping."""

    def __init__(self, ctx: PlayContext, roles: dict | None = None) -> None:
        super().__init__()
        self.ctx = ctx
        self.ids = dict(roles or {})  #: role -> robot id the applicability is judged for
        self.termination = Termination(ctx)
        self.first_kick: Pass | Shoot | None = None
        self.why = ""  #: what the last ``applicable`` decided, for a person
        self.judgement: dict = {}  #: what it rests on (JSON-able: margins [s], angles [rad], spots [m])
        #: (passer, receiver) -> (the receiver's contact point, planned pass time [s]) once built
        self._plan: dict = {}

    def pass_plan(self) -> dict:
        """What the play plans for each of its passes: (passer, receiver) -> (target (x, y) [m],
        planned time from the passer's kick to the arrival [s]). Empty before its steps are built."""
        out = {}
        for key, (target, duration) in self._plan.items():
            p = np.asarray(target(), dtype=float)
            out[key] = ((float(p[0]), float(p[1])), float(duration))
        return out

    def _kicked(self) -> bool:
        k = self.first_kick
        if isinstance(k, Pass):
            return k.kicked_at is not None
        if isinstance(k, Shoot):
            return k.skill.kicker.state.value == "kicked"
        return False

    def terminated(self, world: WorldState, step: PlayStep, assignment: dict[str, int]) -> str | None:
        return self.termination.check(world, self._kicked())

    def goal_aim(self, origin_fn):
        """A target function: the middle of the widest open goal interval seen from ``origin_fn(world)``."""
        ctx = self.ctx

        def aim(world: WorldState) -> np.ndarray:
            obs = np.asarray([r.pos for r in world.theirs], dtype=float).reshape(-1, 2)
            return best_shot(world.field, origin_fn(world), obs, ctx.profile.radius + ctx.ball.radius,
                             POST_MARGIN).point
        return Every(aim, AIM_REFRESH)


class ShootPlay(_Attack):
    """A shoots."""

    name = "shoot"

    def roles(self) -> tuple[Role, ...]:
        return (Role("A", TimeTo(self.ctx.profile)),)

    def applicable(self, world: WorldState) -> bool:
        """A has a shoot line (sec. 3 Step 1: no opponent on the line to the goal)."""
        ctx = self.ctx
        line = ev.shoot_line(world, world.ball.pos, self.ids.get("A"), ctx.profile, ctx.ball, ctx.params,
                             ctx.opponent_profile)
        self.judgement = {"open_angle": line.choice.width}
        if ctx.params.shot_test == "ball-aware":
            self.judgement["shot_margin"] = ev.json_float(line.margin)
        self.why = "A has a shoot line" if line.ok else "A has no shoot line"
        return line.ok

    def build_steps(self, world: WorldState, assignment: dict[str, int]) -> list[PlayStep]:
        shoot = Shoot(self.ctx.skill, self.ctx.params.shot_speed)
        self.first_kick = shoot
        return [PlayStep(StepShoot.SHOOT.value, {"A": shoot}, ("A",), self.ctx.params.setup_timeout)]


class DirectPlay(_Attack):
    """A passes to C, C shoots the moving ball (one touch)."""

    name = "direct-pass"

    def __init__(self, ctx: PlayContext, c_spot, roles: dict | None = None) -> None:
        super().__init__(ctx, roles)
        self.c_spot = np.asarray(c_spot, dtype=float)
        self.c_finish = "receive" if ctx.params.c_finish == "receive" else "one-touch"

    def roles(self) -> tuple[Role, ...]:
        return (Role("A", TimeTo(self.ctx.profile)), Role("C", TimeTo(self.ctx.profile, self.c_spot)))

    def applicable(self, world: WorldState) -> bool:
        """The pass A->C passes the pass test with C on its spot, and C can shoot it with one touch."""
        ctx, p = self.ctx, self.ctx.params
        ball = np.asarray(world.ball.pos, dtype=float)
        j = ev.pass_line_ok(world, ball, self.c_spot, p.pass_speed, ctx.profile, ctx.ball, p,
                            moved={self.ids.get("C"): self.c_spot}, opponent_profile=ctx.opponent_profile)
        v_in = float(ctx.ball.speed_after_distance(p.pass_speed, _dist(ball, self.c_spot)))
        aim = aim_from(ctx, world, self.c_spot, self.ids.get("C"))
        inc = float(ev.incidences(ctx.skill.redirect, self.c_spot, ball, aim, v_in, p.shot_speed)[0])
        self.judgement = {"a_to_c": j.to_dict(), "c_incidence": inc}
        if not j.ok:
            self.why = f"the pass A->C fails the {p.pass_test} test"
        elif inc > p.max_incidence:
            self.why = "C could not shoot A's pass with one touch"
        else:
            self.why = f"the pass A->C passes the {p.pass_test} test"
        return j.ok and inc <= p.max_incidence

    def build_steps(self, world: WorldState, assignment: dict[str, int]) -> list[PlayStep]:
        ctx, p = self.ctx, self.ctx.params
        ball0 = np.asarray(world.ball.pos, dtype=float).copy()
        c = RedirectCourse(ctx.skill, self.c_spot, self.goal_aim(lambda w: self.c_spot),
                           lambda w: np.asarray(w.ball.pos, dtype=float), p.shot_speed,
                           p.c_control, float(ctx.ball.speed_after_distance(p.pass_speed, _dist(ball0, self.c_spot))),
                           face_passer=self.c_finish == "receive", **_course_options(p))
        prepare = PrepareKick(ctx.skill, c.contact_point)
        kick = Pass(ctx.skill, c.contact_point, p.pass_speed)
        self.first_kick = kick
        t_ac = pass_time(ctx.ball, ball0, self.c_spot, p.pass_speed)
        self._plan = {("A", "C"): (c.contact_point, t_ac)}
        hold_a = Hold(ctx.skill)
        pos_c = PositionForRedirect(c, "position-for-shot")  # C is the pass's receiver: it reacts to it
        return [
            PlayStep(StepDirect.SETUP.value, {"A": prepare, "C": pos_c}, ("A", "C"), p.setup_timeout),
            PlayStep(StepDirect.PASS.value, {"A": kick, "C": pos_c}, ("A",), p.kick_timeout),
        ] + _finish(ctx, self.c_finish, StepDirect.SHOOT.value, {"A": hold_a}, ReceiveAndRedirect(c, "shoot"),
                    step_timeout(t_ac, p.arrival_slack))


class OneTwoThreePlay(_Attack):
    """The 1-2-3 shoot: A -> B -> C -> goal, without stopping the ball."""

    name = "123"

    def __init__(self, ctx: PlayContext, b_spot, c_spot, roles: dict | None = None, *,
                 require_safe: bool = True) -> None:
        super().__init__(ctx, roles)
        self.b_spot = None if b_spot is None else np.asarray(b_spot, dtype=float)
        self.c_spot = np.asarray(c_spot, dtype=float)
        self.require_safe = require_safe  #: False (a forced play): the best vertex even if its lines fail
        self.c_finish: str | None = None  #: C's finish, once chosen (``choose_finish``)

    def choose_finish(self, world: WorldState) -> str:
        """C's finish (``PlayParams.c_finish``; "auto": from the measured table, ``stp.finish_choice``),
        kept in ``judgement["c_finish"]`` with what it rests on."""
        if self.c_finish is None:
            mode = self.ctx.params.c_finish
            turn = c_turn_deg(self.b_spot, self.c_spot, aim_from(self.ctx, world, self.c_spot, self.ids.get("C")))
            if mode == "auto":
                self.c_finish, why = choose(shipped_table(), turn)
            else:
                self.c_finish, why = mode, {"c_turn_deg": round(turn, 2), "why": "given"}
            self.judgement["c_finish"] = {"finish": self.c_finish, **why}
        return self.c_finish

    def roles(self) -> tuple[Role, ...]:
        if self.b_spot is None:
            raise StateError("the 1-2-3 shoot has no vertex for B yet: call applicable() first, or give b_spot")
        prof = self.ctx.profile
        return (Role("A", TimeTo(prof)), Role("B", TimeTo(prof, self.b_spot)), Role("C", TimeTo(prof, self.c_spot)))

    def applicable(self, world: WorldState) -> bool:
        """Step 2: B's vertex (searched, or the given spot) has both pass lines passing the pass
        test and both one-touch kicks feasible; without a given spot the best vertex is kept."""
        ctx, p = self.ctx, self.ctx.params
        ball = np.asarray(world.ball.pos, dtype=float)
        b_id, c_id = self.ids.get("B"), self.ids.get("C")
        if b_id is None or world.our(b_id) is None:
            self.why, self.judgement = "no robot for B", {}
            return False
        aim = aim_from(ctx, world, self.c_spot, c_id)
        if self.b_spot is None:
            v = ev.triangle_vertex(world, b_id, ball, self.c_spot, c_id, ctx.profile, ctx.ball, p,
                                   opponent_profile=ctx.opponent_profile, require_safe=self.require_safe,
                                   goal_aim=aim, redirect=ctx.skill.redirect)
            if v is None:
                self.why = f"no vertex whose pass lines both pass the {p.pass_test} test"
                return False
            self.b_spot = v.pos
            self.judgement["vertex"] = v.to_dict()
            self.why = "B's vertex found"
            self.choose_finish(world)
            return True
        if not self.require_safe:
            self.why = "B's spot given"
            self.choose_finish(world)
            return True
        moved = {c_id: self.c_spot, b_id: self.b_spot}
        ab = ev.pass_line_ok(world, ball, self.b_spot, p.pass_speed, ctx.profile, ctx.ball, p, moved=moved,
                             opponent_profile=ctx.opponent_profile)
        bc_speed = max(p.redirect_speed, 0.5)
        bc = ev.pass_line_ok(world, self.b_spot, self.c_spot, bc_speed, ctx.profile, ctx.ball, p, moved=moved,
                             opponent_profile=ctx.opponent_profile)
        v_b = float(ctx.ball.speed_after_distance(p.pass_speed, _dist(ball, self.b_spot)))
        v_c = float(ctx.ball.speed_after_distance(bc_speed, _dist(self.b_spot, self.c_spot)))
        red = ctx.skill.redirect
        inc_b = float(ev.incidences(red, self.b_spot, ball, self.c_spot, v_b, p.redirect_speed)[0])
        inc_c = float(ev.incidences(red, self.c_spot, self.b_spot, aim, v_c, p.shot_speed)[0])
        self.judgement.update(a_to_b=ab.to_dict(), b_to_c=bc.to_dict(), b_incidence=inc_b, c_incidence=inc_c)
        if max(inc_b, inc_c) > p.max_incidence:
            self.why = "B or C could not kick the ball on with one touch"
            return False
        if not (ab.ok and bc.ok):
            self.why = f"B's pass lines fail the {p.pass_test} test"
            return False
        self.why = "B's pass lines pass"
        self.choose_finish(world)
        return True

    def build_steps(self, world: WorldState, assignment: dict[str, int]) -> list[PlayStep]:
        ctx, p = self.ctx, self.ctx.params
        ball0 = np.asarray(world.ball.pos, dtype=float).copy()
        arrive_b = float(ctx.ball.speed_after_distance(p.pass_speed, _dist(ball0, self.b_spot)))
        # C's course: the ball comes from B's spot at about B's kick speed (docs/plays.md)
        c = RedirectCourse(ctx.skill, self.c_spot, self.goal_aim(lambda w: self.c_spot), lambda w: self.b_spot,
                           p.shot_speed, p.c_control, max(p.redirect_speed, 0.5),
                           face_passer=self.choose_finish(world) == "receive", **_course_options(p))
        b = RedirectCourse(ctx.skill, self.b_spot, Every(c.contact_point, AIM_REFRESH),
                           lambda w: np.asarray(w.ball.pos, dtype=float), p.redirect_speed, p.b_control, arrive_b,
                           **_course_options(p))
        prepare = PrepareKick(ctx.skill, b.contact_point)
        kick = Pass(ctx.skill, b.contact_point, p.pass_speed)
        self.first_kick = kick
        t_ab = pass_time(ctx.ball, ball0, self.b_spot, p.pass_speed)
        t_bc = pass_time(ctx.ball, self.b_spot, self.c_spot, max(p.redirect_speed, 0.5))
        self._plan = {("A", "B"): (b.contact_point, t_ab), ("B", "C"): (c.contact_point, t_bc)}
        hold_a = Hold(ctx.skill)
        hold_b = Hold(ctx.skill)
        pos_b, pos_c = PositionForRedirect(b), PositionForShot(c)
        return [
            PlayStep(Step123.SETUP.value, {"A": prepare, "B": pos_b, "C": pos_c}, ("A", "B", "C"), p.setup_timeout),
            PlayStep(Step123.PASS.value, {"A": kick, "B": pos_b, "C": pos_c}, ("A",), p.kick_timeout),
            PlayStep(Step123.REDIRECT.value, {"A": hold_a, "B": ReceiveAndRedirect(b), "C": pos_c}, ("B",),
                     step_timeout(t_ab, p.arrival_slack)),
        ] + _finish(ctx, self.c_finish, Step123.SHOOT.value, {"A": hold_a, "B": hold_b},
                    ReceiveAndRedirect(c, "shoot"), step_timeout(t_bc, p.arrival_slack))


def aim_from(ctx: PlayContext, world: WorldState, spot, shooter_id: int | None) -> np.ndarray:
    """[m] where a robot on ``spot`` would shoot: the middle of the widest open goal interval."""
    geometric = replace(ctx.params, shot_test="geometric")
    return ev.shoot_line(world, spot, shooter_id, ctx.profile, ctx.ball, geometric).target


def _finish(ctx: PlayContext, finish: str, name: str, others: dict, one_touch: ReceiveAndRedirect,
            timeout: float) -> list[PlayStep]:
    """C's last step(s): the one-touch shot, or (``finish="receive"``) receive, then shoot from the kicker."""
    if finish == "one-touch":
        return [PlayStep(name, {**others, "C": one_touch}, ("C",), timeout)]
    return [PlayStep("receive", {**others, "C": Receive(ctx.skill)}, ("C",), timeout),
            PlayStep(name, {**others, "C": PivotShoot(ctx.skill, ctx.params.shot_speed)}, ("C",),
                     ctx.params.setup_timeout)]


def _course_options(p) -> dict:
    """The receivers' aim and meeting rule from the play parameters (``kick_aim``, ``meeting_rule``)."""
    return {"face_target": p.kick_aim == "face-target", "geometric_meeting": p.meeting_rule == "geometric"}


def _dist(a, b) -> float:
    return float(np.hypot(b[0] - a[0], b[1] - a[1]))
