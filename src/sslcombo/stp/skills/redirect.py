"""The direct play's redirect skill (robot B): meet a moving pass and kick it on to a target.

Paper sec. 3, with B's two control modes of sec. 5.3 (see ``meeting``):

* **Step 1** -- ``POSITION``: go to the spot (an open spot with a free line to the target, e.g.
  from ``open_spot.find_open_spot_in``), already turned for the expected pass.
* ``WAIT``: hold the spot, kicker armed, until a pass comes: the filtered ball moves faster
  than ``pass_detect_speed`` and its path passes the spot within ``capture_distance``.
* **Steps 3-4** -- ``INTERCEPT``: every frame, from the filtered ball (``WorldState.ball``)
  predict where and when it meets B (the mode's rule), and drive B so that its *kicker face*
  is there on time. **Orientation**: turn B so that the outgoing ball goes to the target,
  taking the incoming ball (and B's own motion) into account: the inverse of the shared
  ``RedirectModel`` (``aim``). **Step 5**: the command arms the kicker (``KickMode.ON_CONTACT``)
  with the redirect kick speed, so it fires when the ball sensor feels the ball.
* The ``paper-2006`` AI (``face_target``, ``geometric_meeting``): B's heading is the direction
  from the meeting point to the target (no compensation for the incoming ball, no prediction of
  B's own state at contact), and in the ``along-pass-line`` mode the meeting point is the point
  of the path nearest B's kicker (``meeting.nearest_meeting``), not a search over what B can reach.
* ``KICKED`` / ``MISSED``: the ball has left B towards the target (within ``success_angle``),
  or it passed, bounced off elsewhere or stopped. Both end the skill (``done``).

The kick speed is either given (``kick_speed``: the kick added on contact, as in a scenario's
``speeds.redirect``), or chosen so the ball reaches the target at ``arrival_speed``, or the
profile's maximum (a shot).
"""

from __future__ import annotations

import enum
import math
from collections import deque
from dataclasses import dataclass, replace

import numpy as np

from ... import debug as dbg
from ...errors import ConfigError
from ...frames import KickMode
from ...motion.bangbang import Trajectory1D, state_after
from ...world.state import RobotState, WorldState
from .aim import RedirectAim, aim_for_kick, aim_for_speed, face_target
from .ball_path import BallPath, ball_path
from .base import (SkillContext, SkillOutput, as_tuple, command, find_robot, heading_vector, require_point, stop,
                   wrap_angle)
from .meeting import ControlMode, Meeting, along_line_meeting, nearest_meeting, perpendicular_meeting
from .spin_aim import aim_with_spin
from .motion_step import drive_to


#: [s] beyond this every trajectory of a robot on the field has ended (B is at rest on its spot)
CONTACT_HORIZON = 30.0
SPIN_HISTORY = 40  #: ball velocities kept (frames) to know how the ball rolled before a kick
SPIN_BEFORE = 0.02  #: [s] the velocity before a kick is taken at least this long before it
SPIN_MIN_SPEED = 0.3  #: [m/s] a ball slower than this before the kick kept no spin worth modelling
#: [s] the world model's ball reached the robot at t: vision has shown what happened there once
#: its detections are this much newer (two to three frames: a kick is detected on the second)
SEEN_AFTER = 0.04


def seen_past(ball, t: float | None) -> bool:
    """Vision has shown the ball after ``t`` [s] (``SEEN_AFTER`` later, so a kick there could be
    detected): its newest accepted detection, or a kick it detected, is that recent."""
    if t is None:
        return True
    b = ball.seen if ball.kick_predicted else ball
    return b.t_seen >= t + SEEN_AFTER or (b.kicked_at is not None and b.kicked_at >= t - SEEN_AFTER)


class RedirectState(enum.Enum):
    POSITION = "position"
    WAIT = "wait"
    INTERCEPT = "intercept"
    KICKED = "kicked"
    MISSED = "missed"


@dataclass(frozen=True, slots=True)
class RedirectParams:
    """Parameters of the redirect skill. SI units."""

    mode: ControlMode = ControlMode.PERPENDICULAR  #: B's control (a ControlMode or its string value)
    kick_speed: float | None = None  #: [m/s] fixed kick added on contact (None: see arrival_speed)
    arrival_speed: float | None = None  #: [m/s] wanted ball speed at the target (None and no kick_speed: max kick)
    expected_pass_speed: float = 2.0  #: [m/s] incoming speed assumed for pre-aiming before the pass
    pass_detect_speed: float = 0.4  #: [m/s] a ball faster than this may be the pass
    capture_distance: float = 0.5  #: [m] ... if its path passes the spot within this
    line_weight: float = 100.0  #: [1] perpendicular mode: cost of leaving M relative to moving along it
    #: [s] along-pass-line mode: arrive at least this early; None: one perception-action loop
    #: of the robot (``SkillContext.loop_time``), so that it stands on the path before the ball
    #: comes and its last corrections take effect where it meets the ball rather than chasing it
    along_margin: float | None = None
    along_samples: int = 40  #: along-pass-line mode: path samples for the earliest reachable point
    spot_tolerance: float = 0.03  #: [m] at the spot
    success_angle: float = math.radians(25.0)  #: [rad] outgoing ball within this of the target: KICKED
    miss_behind: float = 0.3  #: [m] the ball is this far past B along its path without a kick: MISSED
    judge_distance: float = 0.2  #: [m] judge the outgoing direction once the ball is this far from the kicker
    face_target: bool = False  #: the paper's aim: face the target (True), or invert the redirect model
    geometric_meeting: bool = False  #: along-pass-line: the paper's nearest point (True), or the reachability search

    def __post_init__(self) -> None:
        object.__setattr__(self, "mode", ControlMode.parse(self.mode))
        for key in ("kick_speed", "arrival_speed"):
            v = getattr(self, key)
            if v is not None and not (isinstance(v, (int, float)) and math.isfinite(v) and v >= 0):
                raise ConfigError(f"redirect {key} must be None or a finite number >= 0 m/s, got {v!r}")
        if self.kick_speed is not None and self.arrival_speed is not None:
            raise ConfigError("redirect: give kick_speed or arrival_speed, not both")
        for key in ("expected_pass_speed", "pass_detect_speed", "capture_distance", "line_weight", "spot_tolerance",
                    "success_angle", "miss_behind", "judge_distance"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
                raise ConfigError(f"redirect {key} must be a finite number > 0, got {v!r}")
        if self.along_margin is not None and not (isinstance(self.along_margin, (int, float))
                                                  and math.isfinite(self.along_margin)):
            raise ConfigError(f"redirect along_margin must be None or a finite number of seconds, "
                              f"got {self.along_margin!r}")
        if not (isinstance(self.along_samples, int) and self.along_samples >= 2):
            raise ConfigError(f"redirect along_samples must be an int >= 2, got {self.along_samples!r}")


class Redirect:
    """Robot B of the direct play. One instance per pass; ``tick`` every frame."""

    def __init__(self, ctx: SkillContext, params: RedirectParams = RedirectParams()) -> None:
        self.ctx = ctx
        self.params = params
        self.state = RedirectState.POSITION
        self.spot: np.ndarray | None = None  #: [m] B's spot (Step 1), fixed at the first tick
        self.meeting: Meeting | None = None  #: the last predicted meeting
        self.aim: RedirectAim | None = None  #: the last aim (heading, kick)
        self.t_pass: float | None = None  #: [s] when the pass was detected
        self._heading: float | None = None  # last commanded heading [rad]
        self._closest = math.inf  # [m] closest ball-robot distance since the pass
        self._t_left: float | None = None  # [s] when the ball (as the world model has it) first left the robot
        self._spot_contact = np.zeros(2)  # [m] ball centre at contact with B on its spot (perpendicular's M)
        self._history: deque = deque(maxlen=SPIN_HISTORY)  # (t [s], filtered ball velocity [m/s])
        self._kick_seen: float | None = None  # [s] the last kick whose kept spin was worked out
        self._spin: tuple[np.ndarray, float] | None = None  # (kept spin-equivalent velocity [m/s], kick time [s])

    @property
    def receive_point(self) -> np.ndarray | None:
        """[m] where the passer should aim: the ball's centre touching B's kicker on its spot, B
        turned for the expected pass (None before the first tick)."""
        if self.spot is None:
            return None
        if self.state is RedirectState.INTERCEPT:
            return self._spot_contact.copy()
        heading = self.aim.heading if self.aim is not None else 0.0
        return self.spot + self.ctx.contact_offset * heading_vector(heading)

    # -- helpers -------------------------------------------------------------------------
    def _kept_spin(self, world: WorldState) -> tuple[np.ndarray, float] | None:
        """(spin-equivalent velocity [m/s] the ball kept through its last kick, the kick's time [s]),
        when the redirect model says kicks keep the spin (``spin_kept`` > 0); else None. The
        spin is the share ``spin_kept`` of the velocity the ball rolled in with before the kick."""
        sigma = self.ctx.redirect.spin_kept
        if sigma <= 0.0:
            return None
        ball = world.ball
        tk = ball.kicked_at
        if tk is not None and tk != self._kick_seen:
            self._kick_seen = tk
            before = [v for t, v in self._history if t < tk - SPIN_BEFORE]
            rolled = before[-1] if before else None
            self._spin = (sigma * rolled, float(tk)) if rolled is not None and math.hypot(*rolled) > SPIN_MIN_SPEED \
                else None
        if not self._history or world.time > self._history[-1][0]:
            # what vision has shown: a kick of ours the world model only predicts is not the roll before it
            seen = ball.seen if ball.kick_predicted else ball
            self._history.append((float(world.time), np.asarray(seen.vel, dtype=float).copy()))
        return self._spin

    def watch(self, world: WorldState) -> None:
        """Follow the ball without acting (a receiver holding its pose while the ball goes to someone
        else): the skill must have seen how the ball rolled *before* the kick that sends it here to
        know the spin that kick kept (``_kept_spin``)."""
        self._kept_spin(world)

    def _kick_for(self, v_ball, v_contact, point, target) -> RedirectAim:
        ctx, p = self.ctx, self.params
        d = target - point
        if math.hypot(d[0], d[1]) < 1e-6:
            d = np.asarray(v_ball, dtype=float) if np.any(v_ball) else np.array([1.0, 0.0])
        vb = np.asarray(v_ball, dtype=float)
        model, kmax = ctx.redirect, ctx.profile.max_kick_speed
        if p.face_target:
            return face_target(vb, d, min(kmax if p.kick_speed is None else p.kick_speed, kmax))
        if p.kick_speed is not None:
            def plain(direction):
                return aim_for_kick(model, vb, direction, min(p.kick_speed, kmax), v_contact)
        elif p.arrival_speed is not None:
            want = max(float(ctx.ball.kick_speed_for(math.hypot(d[0], d[1]), p.arrival_speed)), 1e-3)

            def plain(direction):
                return aim_for_speed(model, vb, direction, want, kmax, v_contact)
        else:
            def plain(direction):
                return aim_for_kick(model, vb, direction, kmax, v_contact)
        if model.spin_kept > 0.0 and math.hypot(vb[0], vb[1]) > 0.05:
            # the incoming pass rolls by the time it reaches a receiver: its spin is its velocity
            return aim_with_spin(model, ctx.ball, plain, vb, v_contact, point, point + d, model.spin_kept * vb)
        return plain(d)

    def _pre_aim(self, spot: np.ndarray, target: np.ndarray, passer) -> RedirectAim:
        """The aim for the pass we expect: from ``passer`` to the spot at ``expected_pass_speed``."""
        src = spot - np.array([1.0, 0.0]) if passer is None else require_point("redirect passer", passer)
        u = spot - src
        n = math.hypot(u[0], u[1])
        v_in = u / n * self.params.expected_pass_speed if n > 1e-6 else np.zeros(2)
        return self._kick_for(v_in, None, spot, target)

    def _pass_for_us(self, path: BallPath | None, contact: np.ndarray) -> bool:
        p = self.params
        if path is None or path.speed < p.pass_detect_speed:
            return False
        return path.along(contact) > 0.0 and abs(path.lateral(contact)) < p.capture_distance \
            and path.along(contact) < path.length + p.capture_distance

    def _at_contact(self, robot: RobotState, centre: np.ndarray, heading: float, t_left: float):
        """B at contact, as its own motion will take it there: (centre [m], heading [rad], body
        velocity at the ball [m/s]).

        ``drive_to`` replans the bang-bang trajectory to ``centre`` every frame, so B's centre
        ``t_left`` [s] from now is that trajectory's state then (``bangbang.state_after``): on
        ``centre`` at rest when B has the time, short of it and still moving when it has not. The
        heading follows its own bang-bang profile towards ``heading``. The velocity at the ball
        is the translation plus the rotation's ``omega x r`` (``r`` from B's centre to the ball's
        centre on the kicker), which the simulator's kick adds as well.
        """
        prof = self.ctx.profile
        t = float(t_left)
        # a ball that never reaches B (meeting time inf): B ends its trajectory at rest on centre
        t = min(max(t, 0.0), CONTACT_HORIZON) if math.isfinite(t) else CONTACT_HORIZON
        pos, vel = state_after(robot.pos, robot.vel, centre, prof.max_speed, prof.acceleration, prof.braking, t)
        wmax, alpha = float(prof.max_angular_speed), float(prof.angular_acceleration)
        w0 = min(max(float(robot.omega), -wmax), wmax)
        turn = Trajectory1D.plan(0.0, w0, wrap_angle(heading - robot.theta), wmax, alpha, alpha)
        turned, w = turn.state_at_one(t)
        theta = robot.theta + turned
        r = self.ctx.contact_offset * heading_vector(theta)
        return pos, theta, vel + w * np.array([-r[1], r[0]])

    def _touch_point(self, path: BallPath, meet: Meeting, pos: np.ndarray, theta: float):
        """Where the kicker will hit the ball, and the ball's velocity then, for aiming.

        The ball meets B's face where the predicted path crosses the kicker as B will stand at
        contact (``_at_contact``) -- the planned meeting point when B gets there in time, else
        wherever B's trajectory leaves it (the ball cannot wait for B). The velocity is the
        ball's just before the sensor feels it (the one the simulator's kick uses). The plate
        hits ``profile.kick_delay`` later; the ball does not measurably slide along the face
        meanwhile (measured: its offset along the face at the kick is 0 +- 4 mm against this
        point, docs/direct-play.md), so no slide is added.
        """
        ctx = self.ctx
        n = heading_vector(theta)
        face = pos + ctx.contact_offset * n  # the ball's centre touching the middle of the face
        closing = float(path.direction @ n)  # < 0: the ball comes at the face
        point, vel = meet.ball_point, meet.ball_vel
        if closing < -1e-6:
            s = float((face - path.origin) @ n) / closing  # where the path crosses the face's line
            half_face = math.sqrt(max(ctx.profile.radius ** 2 - ctx.profile.kicker_offset ** 2, 0.0))
            if 0.0 < s < path.length and abs(float((path.point(s) - face) @ np.array([-n[1], n[0]]))) < half_face:
                point, vel = path.point(s), path.direction * float(path.speed_at(s))
        return point, vel

    def _finish(self, world: WorldState, robot: RobotState, target: np.ndarray) -> tuple[RedirectState | None, bool]:
        """(KICKED / MISSED once the ball's fate is clear else None, the ball has left B)."""
        p = self.params
        ball = world.ball
        rel = np.asarray(ball.pos) - robot.pos
        dist = math.hypot(rel[0], rel[1])
        self._closest = min(self._closest, dist)
        speed = ball.speed
        touched = self._closest < self.ctx.contact_offset + 0.06
        leaving = touched and speed > 0.3 and float(rel @ ball.vel) > 0
        if leaving and self._t_left is None:
            self._t_left = world.time
        if leaving and not seen_past(ball, self._t_left):
            return None, True  # past the kicker as predicted from old frames: wait for vision to show it
        if leaving and dist > self.ctx.contact_offset + p.judge_distance:
            to_t = target - np.asarray(ball.pos)
            err = abs(wrap_angle(math.atan2(ball.vel[1], ball.vel[0]) - math.atan2(to_t[1], to_t[0])))
            return (RedirectState.KICKED if err <= p.success_angle else RedirectState.MISSED), True
        if leaving:
            return None, True
        path = ball_path(ball, self.ctx.ball, world.time)
        if path is None or speed < 0.05:
            return RedirectState.MISSED, False
        if not touched and path.along(robot.pos) < -p.miss_behind:
            return RedirectState.MISSED, False
        return None, False

    # -- the skill -----------------------------------------------------------------------
    def tick(self, world: WorldState, robot_id: int, target, *, spot=None, passer=None) -> SkillOutput:
        """One frame. ``target`` [m]: where the ball must go (goal point or robot C), every frame;
        ``spot`` [m]: B's Step-1 spot (default: where B stands at the first tick); ``passer`` [m]:
        where the pass comes from (default: the ball), used to pre-aim before the pass.

        A kick by this robot that the world model predicts but vision does not show yet is not
        taken for done: the skill goes on meeting the ball as vision has shown it until it does."""
        ctx, p = self.ctx, self.params
        if world.ball.predicted_kick_by == robot_id:
            world = replace(world, ball=world.ball.seen)
        target = require_point("redirect target", target)
        robot = find_robot(world, robot_id)
        if robot is None:
            return stop(ctx, robot_id, "robot not seen")
        if spot is not None:
            self.spot = require_point("redirect spot", spot)
        elif self.spot is None:
            self.spot = np.asarray(robot.pos, dtype=float).copy()
        if passer is None and self.state in (RedirectState.POSITION, RedirectState.WAIT):
            passer = world.ball.pos
        shapes: list = [dbg.Point(as_tuple(target), "#ffcc00", "target", "pass")]
        if self.state in (RedirectState.KICKED, RedirectState.MISSED):
            return SkillOutput(command(ctx, robot_id), shapes, True, self.state.value,
                               {"meeting": self.meeting, "aim": self.aim})

        path = ball_path(world.ball, ctx.ball, world.time, spin=self._kept_spin(world))
        if self.state in (RedirectState.POSITION, RedirectState.WAIT):
            pre = self._pre_aim(self.spot, target, passer)
            n_pre = heading_vector(pre.heading)
            contact = self.spot + ctx.contact_offset * n_pre
            if self._pass_for_us(path, contact):
                self.state = RedirectState.INTERCEPT
                self.t_pass = world.time
                self._heading = pre.heading if self._heading is None else self._heading
                self._spot_contact = contact
            else:
                at_spot = math.hypot(*(robot.pos - self.spot)) < p.spot_tolerance
                if self.state is RedirectState.POSITION and at_spot:
                    self.state = RedirectState.WAIT
                self.aim = pre
                self._heading = pre.heading
                vel = drive_to(ctx, robot, self.spot, pre.heading, world, robot_id)
                mode = KickMode.ON_CONTACT if self.state is RedirectState.WAIT else KickMode.NONE
                shapes += [dbg.Line(as_tuple(passer), as_tuple(contact), "#00ccff", "pass line", "pass"),
                           dbg.Line(as_tuple(contact), as_tuple(target), "#ffcc00", "kick line", "pass"),
                           dbg.Point(as_tuple(self.spot), "#00ff88", "spot", "pass")]
                return SkillOutput(command(ctx, robot_id, vel, kick_speed=pre.kick_speed, kick_mode=mode), shapes,
                                   False, self.state.value, {"aim": pre})

        # INTERCEPT: Steps 3-4 (where and when), orientation, Step 5 (armed kicker)
        outcome, left = self._finish(world, robot, target)
        if outcome is not None:
            self.state = outcome
            return SkillOutput(command(ctx, robot_id), shapes, True, outcome.value,
                               {"meeting": self.meeting, "aim": self.aim})
        if left:  # the ball is on its way out: stand still until its direction is known ...
            # ... with the kicker armed until vision has shown the ball after it reached the robot:
            # the world model's ball runs on frames ``delay`` old, and a ball predicted past the
            # kicker may not have reached it yet (at 100+ ms of latency, often)
            arm = {} if seen_past(world.ball, self._t_left) or self.aim is None else {"kick_speed": self.aim.kick_speed,
                                                        "kick_mode": KickMode.ON_CONTACT}
            return SkillOutput(command(ctx, robot_id, **arm), shapes, False, self.state.value,
                               {"meeting": self.meeting, "aim": self.aim})
        if p.mode is ControlMode.PERPENDICULAR:
            k = target - self._spot_contact
            kn = math.hypot(k[0], k[1])
            k = k / kn if kn > 1e-9 else heading_vector(self._heading)
            meet = perpendicular_meeting(path, self._spot_contact, k, p.line_weight)
            m = np.array([-k[1], k[0]])
            shapes.append(dbg.Line(as_tuple(self._spot_contact - 0.6 * m), as_tuple(self._spot_contact + 0.6 * m),
                                   "#888888", "M (perpendicular to the kick line)", "debug"))
        elif p.geometric_meeting:
            meet = nearest_meeting(path, robot.pos + ctx.contact_offset * heading_vector(self._heading))
        else:
            offset = ctx.contact_offset * heading_vector(self._heading)
            margin = ctx.loop_time(world, robot) if p.along_margin is None else p.along_margin
            meet = along_line_meeting(path, robot.pos, robot.vel, offset, ctx.profile, margin, p.along_samples)
        t_left = meet.t - world.time
        if p.face_target:  # the paper's B: turn to the target from where it meets the ball
            aim = self._kick_for(meet.ball_vel, None, meet.ball_point, target)
        else:
            planned = meet.ball_point - ctx.contact_offset * heading_vector(self._heading)
            pos_c, theta_c, v_c = self._at_contact(robot, planned, self._heading, t_left)
            aim_point, aim_vel = self._touch_point(path, meet, pos_c, theta_c)
            aim = self._kick_for(aim_vel, v_c, aim_point, target)
        self.meeting, self.aim, self._heading = meet, aim, aim.heading
        centre = meet.ball_point - ctx.contact_offset * heading_vector(aim.heading)
        vel = drive_to(ctx, robot, centre, aim.heading, world, robot_id, avoid_ball=False)
        shapes += [
            dbg.Path(path.sample(meet.s, 12), "#ff8800", "predicted ball path", "pass"),
            dbg.Point(as_tuple(meet.ball_point), "#ff0000", f"meet t={meet.t:.2f}s (in {t_left:.2f}s)", "pass"),
            dbg.Line(as_tuple(meet.ball_point), as_tuple(target), "#ffcc00", "kick line", "pass"),
            dbg.Circle(as_tuple(centre), ctx.profile.radius, "#00ff88", "B at contact", "pass"),
        ]
        return SkillOutput(command(ctx, robot_id, vel, kick_speed=aim.kick_speed, kick_mode=KickMode.ON_CONTACT),
                           shapes, False, self.state.value, {"meeting": meet, "aim": aim})
