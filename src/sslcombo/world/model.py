"""The world model: vision frames in, a filtered ``WorldState`` in our team's frame out.

``update(frame)`` checks the frame, turns it into our frame (we attack +x: if our team attacks
-x in the producer's frame, x, y and the headings are rotated by pi), and feeds the ball
tracker and one tracker per robot. ``state(now)`` predicts everything from the last capture
times to ``now`` (latency compensation) and lists in ``notes`` what was rejected, coasted or
reset during the last ``notes_window`` seconds.

Bad input never raises: a malformed frame, a frame with a NaN capture time, a duplicate frame
or one captured before the track it would update (stale, out of order) is dropped; a detection
with a NaN or infinite value is dropped; of several detections of one robot id in a frame the
one nearest the track is used; a frame far older than the newest seen means the producer's
clock restarted, and every track is cleared. Each of these leaves a note.
"""

from __future__ import annotations

import math
import statistics
from collections import deque
from dataclasses import replace
from collections.abc import Mapping

import numpy as np

from ..errors import InputError
from ..frames import TEAMS
from ..geometry.field import Field
from .ball_model import TwoPhaseBall
from .ball_tracker import BallTracker
from .own_kicks import ArmedRobot, OwnKickModel, kick_through
from .response import RobotResponse
from .robot_tracker import RobotTracker
from .state import BallState, WorldState
from .tracking_config import TrackingConfig


def _finite(*vals) -> bool:
    for v in vals:  # a loop rather than all(generator): this runs for every detection
        if type(v) is not float:
            try:
                v = float(v)
            except (TypeError, ValueError):
                return False
        if not math.isfinite(v):
            return False
    return True


_HISTORY = 128  #: commands kept per robot (1.28 s at 100 Hz: longer than a robot stays tracked unseen)
_DETECTIONS = 240  #: ball detections kept (4 s at 60 Hz): what the online adaptation fits kicks to
#: states whose age of vision (``now`` minus the newest capture time) ``WorldState.vision_age`` is
#: the median of (1 s at 100 Hz: several frames and drops, steady within a pass)
_AGES = 100


class WorldModel:
    """Filters vision frames into a ``WorldState``. One instance per team the AI plays."""

    def __init__(self, field: Field, ball: TwoPhaseBall, our_team: str = "blue", attack_positive_x: bool = True,
                 config: TrackingConfig | None = None,
                 response: RobotResponse | Mapping[int, RobotResponse] | None = None,
                 own_kicks: OwnKickModel | None = None) -> None:
        if our_team not in TEAMS:
            raise InputError(f"our_team must be one of {TEAMS}, got {our_team!r}")
        if response is not None and not isinstance(response, RobotResponse):
            try:
                response = dict(response)
            except (TypeError, ValueError) as exc:
                raise InputError(f"response must be a RobotResponse or a mapping robot id -> RobotResponse, "
                                 f"got {response!r}") from exc
            bad = [k for k, v in response.items() if not isinstance(v, RobotResponse)]
            if bad:
                raise InputError(f"response for robot {bad[0]!r} must be a RobotResponse, got {response[bad[0]]!r}")
        if own_kicks is not None and not isinstance(own_kicks, OwnKickModel):
            raise InputError(f"own_kicks must be an OwnKickModel or None, got {own_kicks!r}")
        self.response = response
        #: predict the ball through our own armed kickers between its last detection and now
        self.own_kicks = own_kicks
        self.field = field
        self.ball_model = ball
        self.our_team = our_team
        self.attack_positive_x = bool(attack_positive_x)
        self.cfg = config or TrackingConfig()
        self.ball = BallTracker(ball, self.cfg)
        self.robots: dict[tuple[bool, int], RobotTracker] = {}
        self._events: deque[tuple[float, str]] = deque(maxlen=self.cfg.max_notes)
        self._latest = -math.inf  #: newest capture time seen [s]
        self._last_frame: dict[int, tuple[int, float]] = {}  # camera -> (frame number, t_capture)
        self._t_event = 0.0
        self._commands: dict[int, deque] = {}  # our robot id -> (t_effective, forward, left, angular)
        #: (capture time [s], x, y [m]) of each frame's most confident ball detection, our frame,
        #: as seen (unfiltered, the kicks' tracks for ``adapt.observer``)
        self.ball_detections: deque[tuple[float, float, float]] = deque(maxlen=_DETECTIONS)
        self._armed: dict[int, deque] = {}  # our robot id -> (t_effective, wanted kick speed or 0)
        self._ages: deque[float] = deque(maxlen=_AGES)  # [s] now - newest capture time, per state asked for

    # -- notes ------------------------------------------------------------------------------------
    def _note(self, msg: str) -> None:
        self._events.append((self._t_event, msg))

    def reset(self) -> None:
        """Forget every track (the notes stay)."""
        self.ball.clear()
        self.robots.clear()
        self._commands.clear()
        self._armed.clear()
        self.ball_detections.clear()
        self._latest = -math.inf
        self._last_frame.clear()
        self._ages.clear()

    # -- input ------------------------------------------------------------------------------------
    def update(self, frame) -> None:
        """Feed one vision frame. Never raises on bad data: it is dropped and noted."""
        try:
            t = frame.t_capture
            cam = frame.camera_id
            num = frame.frame_number
            balls = tuple(frame.balls)
            teams = {"blue": tuple(frame.robots_blue), "yellow": tuple(frame.robots_yellow)}
        except (AttributeError, TypeError) as exc:
            self._note(f"frame: malformed ({type(frame).__name__}: {exc}), dropped")
            return
        if not _finite(t):
            self._note(f"frame {num!r}: capture time {t!r} is not finite, dropped")
            return
        t = float(t)
        self._t_event = t
        if t < self._latest - self.cfg.clock_reset_gap:
            self._note(f"frame {num!r}: capture time {t:.3f} s is {self._latest - t:.1f} s before the newest; "
                       "clock restart assumed, all tracks cleared")
            self.reset()
        last = self._last_frame.get(cam)
        if last is not None and last == (num, t):
            self._note(f"frame {num!r} of camera {cam!r}: duplicate, dropped")
            return
        self._last_frame[cam] = (num, t)
        self._latest = max(self._latest, t)
        sign = 1.0 if self.attack_positive_x else -1.0

        # ball
        cands: list[tuple[float, float]] = []
        for b in balls:
            try:
                x, y, c = b.x, b.y, getattr(b, "confidence", 1.0)
            except AttributeError:
                self._note(f"frame {num}: malformed ball detection dropped")
                continue
            if not _finite(x, y, c):
                self._note(f"frame {num}: ball detection ({x!r}, {y!r}) is not finite, dropped")
                continue
            cands.append((float(c), sign * float(x), sign * float(y)))
        cands.sort(key=lambda z: -z[0])  # most confident first (used when (re-)acquiring)
        if cands:
            self.ball_detections.append((t, cands[0][1], cands[0][2]))
        self.ball.observe(t, [(x, y) for _, x, y in cands], self._note)

        # robots
        for team, dets in teams.items():
            ours = team == self.our_team
            by_id: dict[int, list[tuple[float, float, float]]] = {}
            for d in dets:
                try:
                    rid, x, y, th = d.robot_id, d.x, d.y, d.orientation
                except AttributeError:
                    self._note(f"frame {num}: malformed {team} robot detection dropped")
                    continue
                if not (isinstance(rid, int) and 0 <= rid < 16):
                    self._note(f"frame {num}: {team} robot id {rid!r} is not in 0..15, dropped")
                    continue
                if not _finite(x, y, th):
                    self._note(f"frame {num}: {team} {rid} detection ({x!r}, {y!r}, {th!r}) is not finite, dropped")
                    continue
                th = float(th) + (0.0 if self.attack_positive_x else math.pi)
                by_id.setdefault(rid, []).append((sign * float(x), sign * float(y), th))
            for rid, ds in by_id.items():
                key = (ours, rid)
                label = f"{team} {rid}"
                tr = self.robots.get(key)
                if len(ds) > 1:
                    if tr is not None:
                        ds.sort(key=lambda z: (z[0] - tr.pf.x) ** 2 + (z[1] - tr.pf.y) ** 2)
                    self._note(f"frame {num}: {len(ds)} detections of {label}, kept the one nearest the track")
                x, y, th = ds[0]
                if tr is None:
                    self.robots[key] = RobotTracker(rid, ours, self.cfg, t, x, y, th,
                                                    self.response_of(rid) if ours else None)
                    self._note(f"{label}: acquired")
                else:
                    tr.observe(t, x, y, th, self._note, label, self._commands.get(rid) if ours else None)

    def response_of(self, robot_id: int) -> RobotResponse | None:
        """The response model of our robot ``robot_id`` (None: commands are assumed followed at once)."""
        r = self.response
        if r is None or isinstance(r, RobotResponse):
            return r
        return r.get(robot_id)

    def command_sent(self, commands, t: float) -> None:
        """Record the commands sent to our robots at ``t`` [s] (optional; improves latency compensation).

        Our robots' states are then integrated along these commands from their last detection
        to ``now`` instead of extrapolated at constant velocity: with a ``RobotResponse`` through
        its model of the radio delay and the drive's lag (and ``RobotState.control`` says where the
        robot will be when a command sent now takes effect); without one, the robot is assumed to
        move at the last command's velocity from ``TrackingConfig.command_delay`` on. Commands of
        the other team, or with a non-finite time, are ignored.
        """
        if not _finite(t):
            self._note(f"commands: send time {t!r} is not finite, ignored")
            return
        for c in commands:
            team = getattr(c, "team", None)
            if team != self.our_team:
                continue
            resp = self.response_of(c.robot_id)
            te = float(t) + (resp.command_delay if resp is not None else self.cfg.command_delay)
            q = self._commands.get(c.robot_id)
            if q is None:
                q = self._commands[c.robot_id] = deque(maxlen=_HISTORY if resp is not None else 64)
            if q and te < q[-1][0]:
                q.clear()  # time went backwards: start again
            q.append((te, c.forward, c.left, c.angular))  # local frame: the same on either side
            if self.own_kicks is not None:
                a = self._armed.setdefault(c.robot_id, deque(maxlen=_HISTORY))
                if a and te < a[-1][0]:
                    a.clear()
                mode = getattr(getattr(c, "kick_mode", None), "value", "none")
                speed = float(getattr(c, "kick_speed", 0.0))
                a.append((te, speed if mode != "none" and _finite(speed) and speed > 0 else 0.0))

    def _armed_robots(self, ours, t0: float, now: float) -> list[ArmedRobot]:
        """Our robots whose kicker is armed at some time in [t0, now], with the last such run of commands."""
        ok = self.own_kicks
        out = []
        face = ok.kicker_offset + self.ball_model.radius
        for r in ours:
            q = self._armed.get(r.robot_id)
            if not q:
                continue
            run = None  # (from, to, wanted kick speed) of the last run of armed commands in [t0, now]
            # a command whose successor arrives before t0 ended before t0: skip them (the oldest ones)
            n = len(q)
            first = n
            while first > 0 and q[first - 1][0] >= t0:
                first -= 1
            for k in range(max(first - 1, 0), n):
                te, speed = q[k]
                if te > now:
                    break
                end = min(q[k + 1][0] if k + 1 < n else now, now)
                if speed <= 0 or end < t0:
                    continue
                run = (run[0], end, speed) if run is not None and abs(run[1] - te) < 1e-9 else (te, end, speed)
            if run is None:
                continue
            out.append(ArmedRobot(r.robot_id, np.asarray(r.pos, dtype=float), np.asarray(r.vel, dtype=float),
                                  float(r.theta), float(r.omega), run[2], run[0], run[1], face, ok.half_face))
        return out

    def _through_own_kicks(self, ball: BallState, ours, now: float) -> BallState:
        # from the last accepted detection: rejected ones (a kick not confirmed yet) move the filter on
        t0, x, y, vx, vy = self.ball.last_accepted
        armed = self._armed_robots(ours, t0, now)
        if not armed:
            return ball
        k = kick_through(self.ball_model, self.own_kicks.redirect, (x, y), (vx, vy), self.ball.switch_speed, t0, now,
                         armed)
        if k is None:
            return ball
        return replace(ball, pos=k.pos, vel=k.vel, kicked_at=k.t, switch_speed=k.switch_speed,
                       predicted_kick_by=k.robot_id, seen=ball)

    # -- output -----------------------------------------------------------------------------------
    def state(self, now: float) -> WorldState:
        """The world predicted to ``now`` [s] (same clock as the frames' capture times)."""
        if not _finite(now):
            raise InputError(f"world state time must be finite, got {now!r}")
        now = float(now)
        cfg = self.cfg
        status_notes: list[str] = []
        if now < self._latest:
            status_notes.append(f"state asked for t={now:.4f} s, before the newest frame ({self._latest:.4f} s)")
        ball = self.ball.state(now)
        if ball.status in ("coasting", "lost"):
            status_notes.append(f"ball {ball.status}")
        ours, theirs = [], []
        for key in list(self.robots):
            tr = self.robots[key]
            if now - tr.t_seen > cfg.robot_lost_after:
                del self.robots[key]
                self._t_event = max(self._t_event, now)
                self._note(f"{'ours' if key[0] else 'theirs'} {key[1]}: lost, dropped")
                continue
            cmds = self._commands.get(key[1]) if key[0] else None
            rs = tr.state(now, (cmds if tr.response is not None else list(cmds)) if cmds else None)
            (ours if key[0] else theirs).append(rs)
            if not rs.visible:
                status_notes.append(f"{'ours' if key[0] else 'theirs'} {key[1]}: coasting")
        ours.sort(key=lambda r: r.robot_id)
        theirs.sort(key=lambda r: r.robot_id)
        if self.own_kicks is not None and self.ball.last_accepted is not None and ball.status != "lost":
            ball = self._through_own_kicks(ball, ours, now)
        events = [f"t={te:.3f} {m}" for te, m in self._events if te >= now - cfg.notes_window]
        if now >= self._latest > -math.inf:
            self._ages.append(now - self._latest)
        # statistics.median: the same value as np.median, at a tenth of its cost on 100 floats
        age = statistics.median(self._ages) if self._ages else 0.0
        return WorldState(time=now, field=self.field, ball=ball, ours=tuple(ours), theirs=tuple(theirs),
                          notes=tuple(events + status_notes), vision_age=age)
