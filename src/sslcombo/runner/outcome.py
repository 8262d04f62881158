"""Referee of an episode: watches the simulator's truth and events and says how the play ended.

The one authority on how an episode (a Monte Carlo trial) ended: ``EpisodeReferee`` judges,
its ``Verdict`` is the result, and ``trial_class`` is what the experiments count.

An explicit state machine over the ball's journey (``Stage``): waiting for the first kick,
travelling to the redirector (B in the 1-2-3 shoot), travelling to the shooter, shot away.
It ends the episode at the first of: a goal, an opponent touching the ball, the ball leaving the
field, the ball stopping after it was kicked, or the timeout; and it classifies why a play
failed:

- ``missed_redirect``: the ball never got to the shooter (B did not redirect it, or its kick
  did not reach C; in a direct play, the pass did not reach C); also a goal scored straight
  from another robot's kick (B's redirect going in), which is a goal but not the play's;
- ``body_bounce``: in the 1-2-3 shoot, the ball touched B but B's kicker never fired on it (it
  bounced off B's body or face) and the play then failed in a way that would otherwise be a
  missed redirect; C's kick of such a ball (or a goal from it) is not a 1-2-3: C's kick counts
  only after B's kicker fired;
- ``intercepted``: an opponent touched the ball before the shot;
- ``saved``: an opponent touched the ball after the shot;
- ``wide``: the shot left the field or stopped outside the goal;
- ``timeout``: the time limit came first.

"Held" (a ball at rest that does not end the play: the shooter has it at its kicker and will
shoot from rest) is measured from the shooter's kicker face, not from its centre.

It also measures per-episode figures (``metrics``): kick times, redirect angle at B, how close
the ball came to B's and C's kickers, the direction error of B's redirect, and per pass the
league's criteria (``passes``, see ``PassPlan``): the ball within one robot radius of the
receiver's kicker, the receiver's kicker within ``ON_TARGET`` of the planned target, the
arrival within ``ON_TIME`` of the planned time. Every scoring rule is decided here and only here.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass, field

import numpy as np

from ..errors import InputError

OUTCOMES = ("goal", "intercepted", "out_of_field", "ball_stopped", "timeout")
#: why a play failed, in the order tables show them
FAILURE_CLASSES = ("missed_redirect", "body_bounce", "intercepted", "saved", "wide", "timeout")
FAILURES = (None, *FAILURE_CLASSES)  #: a verdict's failure: None for a success
TRIAL_CLASSES = ("success", *FAILURE_CLASSES)  #: what ``trial_class`` returns

STOP_SPEED = 0.03  #: [m/s] below this the ball counts as stopped ...
STOP_TIME = 0.25  #: [s] ... once it stayed so slow this long after a kick
#: [m] a ball at rest whose centre is within this of its resting place against the middle of the
#: shooter's kicker face is held (inside the face's half width, ~4 cm for cmrd2006, plus 1 cm
#: of gap in front of it); a ball resting against the robot's side or back is not
HELD_REACH = 0.03
DAMPING_KICK = 0.1  #: [m/s] a kick commanded at most this fast is a receiver damping the ball, not a kick
BALL_RADIUS = 0.0215  #: [m] the league's ball (data/ball.toml), the referee's default
ROBOT_RADIUS = 0.09  #: [m] the league's largest robot (180 mm), the referee's default
ON_TARGET = 0.5  #: [m] a pass's receiver (its kicker) within this of the planned target at arrival
ON_TIME = 0.35  #: [s] a pass's arrival within this of the planned arrival time
PASSES = {"123": (("A", "B"), ("B", "C")), "direct-pass": (("A", "C"),)}  #: (passer, receiver) of each play


class Stage(enum.Enum):
    """Where the ball is in the play."""

    HELD = "held"  #: not kicked yet
    TO_REDIRECT = "to_redirect"  #: kicked by the passer, on its way to the redirector
    TO_SHOOTER = "to_shooter"  #: on its way to the shooter
    SHOT = "shot"  #: the shooter has kicked it


def trial_class(outcome: str, failure: str | None) -> str:
    """The class of an episode the referee ended: "success" (a goal from the shooter's shot, the
    only ending without a failure) or its failure class."""
    if failure is None:
        if outcome != "goal":
            raise InputError(f"an episode without a failure must end in a goal, got outcome {outcome!r}")
        return "success"
    if failure not in FAILURE_CLASSES:
        raise InputError(f"unknown failure class {failure!r}; expected None or one of {list(FAILURE_CLASSES)}")
    return failure


@dataclass(frozen=True, slots=True)
class Verdict:
    """How an episode ended, as its referee judged it."""

    outcome: str  #: one of OUTCOMES
    failure: str | None  #: None (a goal from the shooter's shot) or one of FAILURE_CLASSES
    time: float  #: [s] simulated time of the end

    def __post_init__(self) -> None:
        if self.outcome not in OUTCOMES:
            raise InputError(f"unknown episode outcome {self.outcome!r}; expected one of {list(OUTCOMES)}")
        trial_class(self.outcome, self.failure)

    @property
    def success(self) -> bool:
        return self.failure is None

    @property
    def trial_class(self) -> str:
        """"success" or the failure class (see ``trial_class``)."""
        return trial_class(self.outcome, self.failure)


@dataclass(frozen=True, slots=True)
class Kick:
    """One kick of ours or theirs, with the ball velocity just before and after it."""

    t: float  #: [s]
    team: str
    robot_id: int
    v_in: tuple[float, float]  #: [m/s]
    v_out: tuple[float, float] | None = None  #: [m/s], filled one step later


@dataclass(frozen=True, slots=True)
class PassPlan:
    """What the AI planned for one pass, as it stood when the passer kicked."""

    target: tuple[float, float]  #: [m] where the ball meets the receiver's kicker
    duration: float  #: [s] planned time from the passer's kick to the arrival


@dataclass(slots=True)
class _PassWatch:
    """One pass while it travels: its plan and the ball's closest approach to the receiver."""

    passer: str
    receiver: str
    t_kick: float
    plan: PassPlan | None
    closest: float = math.inf
    t_closest: float | None = None
    receiver_at: tuple[float, float] | None = None  #: the receiver's ball contact point then

    def summary(self, robot_radius: float) -> dict:
        d = {"pass": f"{self.passer}-{self.receiver}", "t_kick": self.t_kick,
             "closest": None if not math.isfinite(self.closest) else self.closest, "t_arrival": self.t_closest}
        d["ball_at_kicker"] = bool(math.isfinite(self.closest) and self.closest <= robot_radius)
        if self.plan is not None:
            t_plan = self.t_kick + self.plan.duration
            d["t_planned"] = t_plan
            d["target"] = list(self.plan.target)
            off = (None if self.receiver_at is None else
                   float(math.hypot(self.receiver_at[0] - self.plan.target[0], self.receiver_at[1] - self.plan.target[1])))
            d["receiver_offset"] = off
            d["receiver_on_target"] = off is not None and off <= ON_TARGET
            d["on_time"] = self.t_closest is not None and abs(self.t_closest - t_plan) <= ON_TIME
        return d


@dataclass(slots=True)
class EpisodeReferee:
    """Feed it every control step with ``observe``; ``verdict`` is set once the episode is over
    (``time_out`` ends it at the time limit if a loop stops feeding it first).

    ``roles`` (role name -> our robot id) and ``play`` can change while the AI is selecting;
    the stages use the latest: the shooter is C in the direct play and the 1-2-3 shoot, A in the
    shoot play; the redirector is B in the 1-2-3 shoot only.
    """

    timeout: float  #: [s] episode time limit
    kicker_offset: float  #: [m] our robots' centre to kicker face
    team: str = "blue"
    ball_radius: float = BALL_RADIUS  #: [m]
    robot_radius: float = ROBOT_RADIUS  #: [m] our robots' radius (the league's "one robot radius")
    play: str = ""
    roles: dict = field(default_factory=dict)
    stage: Stage = Stage.HELD
    verdict: Verdict | None = None  #: how the episode ended (None while it runs)
    kicks: list = field(default_factory=list)
    events: list = field(default_factory=list)
    metrics: dict = field(default_factory=dict)
    _slow_since: float | None = None
    _prev_ball_vel: tuple[float, float] | None = None
    _pending: list = field(default_factory=list)  #: kicks waiting for their v_out
    _kicked_by: dict = field(default_factory=dict)  #: role -> time of its first kick
    _closest: dict = field(default_factory=dict)  #: role -> closest ball-to-kicker distance [m]
    _touched_by: dict = field(default_factory=dict)  #: role -> time of its first touch without a kick
    _plans: dict = field(default_factory=dict)  #: (passer, receiver) -> PassPlan, until the passer kicks
    _passes: list = field(default_factory=list)  #: _PassWatch of every pass kicked

    # -- roles ------------------------------------------------------------------------------
    def set_play(self, play: str, roles: dict) -> None:
        """The AI's current play and roles (ignored once the ball is kicked: they are committed)."""
        if self.stage is Stage.HELD:
            self.play = play
            self.roles = dict(roles)

    def set_plan(self, plans: dict) -> None:
        """The AI's plan of its passes ((passer, receiver) -> ``PassPlan``); a pass's plan is frozen
        when its passer kicks (later calls do not change it)."""
        kicked = {w.passer for w in self._passes}
        for key, plan in plans.items():
            if key[0] not in kicked:
                self._plans[key] = plan

    def _role_of(self, robot_id: int) -> str | None:
        for name, rid in self.roles.items():
            if rid == robot_id:
                return name
        return None

    @property
    def shooter(self) -> str:
        return "A" if self.play == "shoot" else "C"

    @property
    def redirector(self) -> str | None:
        return "B" if self.play == "123" else None

    @property
    def outcome(self) -> str | None:
        return None if self.verdict is None else self.verdict.outcome

    @property
    def failure(self) -> str | None:
        return None if self.verdict is None else self.verdict.failure

    @property
    def end_time(self) -> float | None:
        """[s] when the episode ended (None while it runs)."""
        return None if self.verdict is None else self.verdict.time

    # -- feeding ----------------------------------------------------------------------------
    def observe(self, truth, events) -> bool:
        """Take one step's truth and events; True once the episode is over."""
        if self.outcome is not None:
            return True
        t = float(truth.time)
        ball_vel = (float(truth.ball_vel[0]), float(truth.ball_vel[1]))  # plain floats: this runs every step
        for k in self._pending:
            self.kicks[k] = _with_out(self.kicks[k], ball_vel)
        self._pending.clear()
        self._track_closest(truth)
        for ev in events:
            self.events.append(_event_dict(ev))
            if self.outcome is None:
                self._on_event(ev, truth)
        if self.outcome is None:
            self._check_motion(t, truth)
        if t >= self.timeout - 1e-9:
            self.time_out(t)
        self._prev_ball_vel = ball_vel
        return self.outcome is not None

    def time_out(self, t: float) -> Verdict:
        """End the episode as a ``timeout`` at ``t`` [s], unless it has ended already; the verdict."""
        if self.verdict is None:
            self._end("timeout", "timeout", t)
        return self.verdict

    def _end(self, outcome: str, failure: str | None, t: float) -> None:
        self.verdict = Verdict(outcome, failure, float(t))

    def _before_shot(self) -> bool:
        return self.stage is not Stage.SHOT

    def _on_event(self, ev, truth) -> None:
        kind = ev.kind
        t = float(ev.t)
        if kind == "goal":
            if _scored_by(ev, float(truth.ball_pos[0]), self.team):
                scorer = self._role_of_last_kick()
                self.metrics["scorer"] = scorer
                # only the shooter's shot, kicked in the play's order, scores: a goal straight from
                # another robot's kick (B's redirect), or from C's kick of a ball B's kicker never
                # fired on, never was the play's
                ok = scorer in (None, self.shooter) and self.stage is Stage.SHOT
                self._end("goal", None if ok else self._pre_shot_failure(), t)
            else:
                self.metrics["own_goal"] = True
                self._end("out_of_field", self._failure_now(), t)
            return
        if kind == "out":
            self._end("out_of_field", self._failure_now(), t)
            return
        if kind in ("kick", "touch") and ev.team is not None and ev.team != self.team:
            self.metrics["touched_by_opponent"] = int(ev.robot_id) if ev.robot_id is not None else -1
            self._end("intercepted", "intercepted" if self._before_shot() else "saved", t)
            return
        if kind == "kick" and ev.team == self.team and _kick_speed(ev) > DAMPING_KICK:
            v_in = self._prev_ball_vel if self._prev_ball_vel is not None else (0.0, 0.0)
            self.kicks.append(Kick(t, ev.team, int(ev.robot_id), (float(v_in[0]), float(v_in[1]))))
            self._pending.append(len(self.kicks) - 1)
            self._advance(self._role_of(int(ev.robot_id)), t)
        elif kind == "touch" and ev.team == self.team and ev.robot_id is not None:
            role = self._role_of(int(ev.robot_id))
            if role is not None and role not in self._kicked_by and role not in self._touched_by:
                self._touched_by[role] = t
                face = (getattr(ev, "detail", None) or {}).get("face")
                if face is not None:
                    self.metrics[f"touch_{role}_face"] = bool(face)

    def _pre_shot_failure(self) -> str:
        """The failure of a play that ended before the shooter's shot counted: a body bounce when
        the ball touched B (the redirector) and B's kicker never fired, else a missed redirect."""
        r = self.redirector
        if r is not None and self.stage is Stage.TO_REDIRECT and r in self._touched_by:
            return "body_bounce"
        return "missed_redirect"

    def _failure_now(self) -> str:
        """The failure of a play that ends now without a goal (out, stopped)."""
        return self._pre_shot_failure() if self._before_shot() else "wide"

    def _advance(self, role: str | None, t: float) -> None:
        if role is not None and role not in self._kicked_by:
            self._kicked_by[role] = t
            for passer, receiver in PASSES.get(self.play, ()):
                if passer == role and self._stage_passes_to(role):
                    self._passes.append(_PassWatch(passer, receiver, t, self._plans.get((passer, receiver))))
        if self.stage is Stage.HELD:
            if role == self.shooter:
                self.stage = Stage.SHOT
            else:
                self.stage = Stage.TO_REDIRECT if self.redirector else Stage.TO_SHOOTER
        elif self.stage is Stage.TO_REDIRECT and role == self.redirector:
            self.stage = Stage.TO_SHOOTER
        elif self.stage is Stage.TO_SHOOTER and role == self.shooter:
            self.stage = Stage.SHOT
        elif self.stage is Stage.TO_REDIRECT and role == self.shooter:
            # C kicked a ball B's kicker never fired on: not a 1-2-3 (the stage stays)
            self.metrics["shooter_kicked_before_redirect"] = t

    def _stage_passes_to(self, role: str) -> bool:
        """Whether a first kick by ``role`` now is its pass of the play (A's from the start, B's
        on the way to it)."""
        return (self.stage is Stage.HELD and role == "A") or (self.stage is Stage.TO_REDIRECT and role == self.redirector)

    def _check_motion(self, t: float, truth) -> None:
        pos = (float(truth.ball_pos[0]), float(truth.ball_pos[1]))
        if not (math.isfinite(pos[0]) and math.isfinite(pos[1])):
            self._end("out_of_field", self._failure_now(), t)
            return
        if self.stage is Stage.HELD:
            return
        speed = math.hypot(float(truth.ball_vel[0]), float(truth.ball_vel[1]))
        if speed < STOP_SPEED and not self._held(truth, pos):
            if self._slow_since is None:
                self._slow_since = t
            elif t - self._slow_since >= STOP_TIME:
                self._end("ball_stopped", self._failure_now(), t)
        else:
            self._slow_since = None

    def _held(self, truth, pos: tuple[float, float]) -> bool:
        """A ball at rest at the shooter's kicker face before its shot is received (it shoots from
        rest next), not stopped; anywhere else a ball at rest ends the play."""
        if self.stage is not Stage.TO_SHOOTER or self.shooter not in self.roles:
            return False
        rt = truth.robots.get((self.team, self.roles[self.shooter]))
        if rt is None:
            return False
        rest = self._contact_point(rt)
        return math.hypot(rest[0] - pos[0], rest[1] - pos[1]) < HELD_REACH

    def _contact_point(self, rt) -> tuple[float, float]:
        """[m] the ball's centre resting against the middle of robot ``rt``'s kicker face."""
        return _ahead(rt, self.kicker_offset + self.ball_radius)

    def _track_closest(self, truth) -> None:
        """Closest approach of the ball to B's and C's kickers while it travels to them (and to
        each pass's receiver, with the time and where the receiver's kicker was then)."""
        watch = {Stage.TO_REDIRECT: self.redirector, Stage.TO_SHOOTER: self.shooter}.get(self.stage)
        if watch is None or watch not in self.roles:
            return
        rt = truth.robots.get((self.team, self.roles[watch]))
        if rt is None:
            return
        kicker = _ahead(rt, self.kicker_offset)
        d = math.hypot(float(truth.ball_pos[0]) - kicker[0], float(truth.ball_pos[1]) - kicker[1])
        if d < self._closest.get(watch, math.inf):
            self._closest[watch] = d
        w = self._passes[-1] if self._passes else None
        if w is not None and w.receiver == watch and d < w.closest:
            c = self._contact_point(rt)
            w.closest, w.t_closest, w.receiver_at = d, float(truth.time), (float(c[0]), float(c[1]))

    def _role_of_last_kick(self) -> str | None:
        ours = [k for k in self.kicks if k.team == self.team]
        return self._role_of(ours[-1].robot_id) if ours else None

    # -- summary ----------------------------------------------------------------------------
    def summary(self, truth_positions: dict | None = None) -> dict:
        """The metrics dict of the episode (JSON-able; times [s], angles [deg], distances [m])."""
        m = dict(self.metrics)
        m["stage"] = self.stage.value
        for role, t in self._kicked_by.items():
            m[f"t_kick_{role}"] = t
        if "A" in self._kicked_by and "B" in self._kicked_by:
            m["t_pass_ab"] = self._kicked_by["B"] - self._kicked_by["A"]
        if "B" in self._kicked_by and "C" in self._kicked_by:
            m["t_pass_bc"] = self._kicked_by["C"] - self._kicked_by["B"]
        if "A" in self._kicked_by and "C" in self._kicked_by and self.play == "direct-pass":
            m["t_pass_ac"] = self._kicked_by["C"] - self._kicked_by["A"]
        for role, d in self._closest.items():
            m[f"closest_{role}"] = d
        b_kick = next((k for k in self.kicks if self.redirector and self._role_of(k.robot_id) == "B"), None)
        if b_kick is not None and b_kick.v_out is not None:
            vin, vout = np.array(b_kick.v_in), np.array(b_kick.v_out)
            m["b_speed_in"] = float(np.hypot(*vin))
            m["b_speed_out"] = float(np.hypot(*vout))
            if m["b_speed_in"] > 1e-6 and m["b_speed_out"] > 1e-6:
                back = -vin / m["b_speed_in"]
                out = vout / m["b_speed_out"]
                m["redirect_angle_deg"] = math.degrees(math.acos(float(np.clip(back @ out, -1.0, 1.0))))
                if truth_positions and "B" in truth_positions and "C" in truth_positions:
                    bc = np.asarray(truth_positions["C"]) - np.asarray(truth_positions["B"])
                    if np.hypot(*bc) > 1e-6:
                        err = math.atan2(out[0] * bc[1] - out[1] * bc[0], float(out @ bc))
                        m["redirect_error_deg"] = math.degrees(err)
        m["kicks"] = [{"t": k.t, "team": k.team, "id": k.robot_id} for k in self.kicks]
        m["passes"] = [w.summary(self.robot_radius) for w in self._passes]
        for role, t in self._touched_by.items():
            m[f"t_touch_{role}"] = t
        return m


def _ahead(rt, reach: float) -> tuple[float, float]:
    """[m] the point ``reach`` ahead of robot ``rt``'s centre along its heading."""
    th = float(rt.theta)
    return float(rt.pos[0]) + reach * math.cos(th), float(rt.pos[1]) + reach * math.sin(th)


def _kick_speed(ev) -> float:
    """[m/s] the commanded speed of a kick event (inf when the event does not say)."""
    detail = getattr(ev, "detail", None) or {}
    v = detail.get("commanded_speed", detail.get("speed"))
    return float(v) if isinstance(v, (int, float)) else math.inf


def _with_out(k: Kick, v) -> Kick:
    return Kick(k.t, k.team, k.robot_id, k.v_in, (float(v[0]), float(v[1])))


def _scored_by(ev, ball_x: float, team: str) -> bool:
    """Whether a "goal" event counts for ``team`` (the event names the scoring team; without it,
    the goal at +x is the one blue attacks)."""
    if ev.team is not None:
        return ev.team == team
    return (ball_x > 0) == (team == "blue")


def _event_dict(ev) -> dict:
    d = {"t": float(ev.t), "kind": str(ev.kind)}
    if ev.team is not None:
        d["team"] = ev.team
    if ev.robot_id is not None:
        d["id"] = int(ev.robot_id)
    detail = getattr(ev, "detail", None)
    if detail:
        d["detail"] = {str(k): _jsonable(v) for k, v in detail.items()}
    return d


def _jsonable(v):
    if isinstance(v, (np.floating, np.integer)):
        return v.item()
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, (list, tuple)):
        return [_jsonable(x) for x in v]
    if isinstance(v, dict):
        return {str(k): _jsonable(x) for k, x in v.items()}
    return v
