"""Kicks seen in play, from what the AI knows: what it told its robot, and the ball before and after.

``KickObserver.tick`` is called once per control step with the world state the AI played on,
the ball detections the world model logged (``WorldModel.ball_detections``: as seen, unfiltered,
in our frame) and the commands the team sent. When the world model reports a new kick
(``BallState.kicked_at`` changes) the observer looks for the robot of ours that kicked it: one
whose kicker was armed in the steps before (the command's ``kick_mode`` and ``kick_speed``, as
sent, after the actuation) and whose kicker face was within ``FACE_REACH`` of the ball at the
kick. The ball before the kick is the world model's filtered one (its velocity relative to the
robot is the redirect law's ``v_in``); the ball after is fitted, once ``WINDOW`` seconds of
detections have arrived (or the next touch cuts them), with the same two-phase-with-spin fit the
calibration uses (``calibration.fit_redirect.fit_outgoing``) on the AI's current ball model.
Nothing here reads the simulator: the frames, the commands and the AI's own models only.

A kick by nobody of ours (an opponent, a bounce) or without enough detections gives no
observation; it is counted in ``skipped`` with the reason.
"""

from __future__ import annotations

import math
from collections import Counter, deque
from dataclasses import dataclass

import numpy as np

from ..calibration.fit_redirect import fit_outgoing
from ..frames import KickMode
from ..world.ball_model import TwoPhaseBall

WINDOW = 0.45  #: [s] of the outgoing ball fitted after a kick
TRACK = 1.0  #: [s] of a kick from rest kept for the ball's fit (``learner``): until the next touch at most
REST_BEFORE = (0.3, 0.03)  #: [s] a ball at rest this long before the kick ...
REST_SPREAD = 0.01  #: [m] ... whose detections stay this close (a pass from rest)
ARMED_BEFORE = 0.25  #: [s] a kick command this long before the kick counts (radio delay, contact)
FACE_REACH = 0.08  #: [m] the ball within this of the robot's kicker face at the kick
BEFORE = 0.03  #: [s] the incoming ball is the filtered one at least this long before the kick
MIN_DETECTIONS = 10  #: outgoing detections needed for a fit
MIN_TRAVEL = 0.15  #: [m] the outgoing ball must travel this far within the window
MAX_RMS = 0.01  #: [m] a fit worse than this is not an observation (a touch, a bounce)
_HISTORY = 60  #: control steps of world states kept (0.6 s at 100 Hz)


@dataclass(frozen=True, slots=True)
class KickObservation:
    """One kick of ours, measured from vision."""

    robot_id: int
    t: float  #: [s] kick time (the world model's)
    commanded: float  #: [m/s] kick speed sent to the robot
    heading: np.ndarray  #: (2,) unit kicker normal at the kick
    v_in: np.ndarray  #: [m/s] (2,) incoming ball velocity relative to the robot (0 for a ball at rest)
    v_ball: np.ndarray  #: [m/s] (2,) incoming ball velocity on the ground (its rolling spin)
    v_robot: np.ndarray  #: [m/s] (2,) the kicking robot's velocity (the law acts relative to it)
    v_out: np.ndarray  #: [m/s] (2,) outgoing velocity on the ground just after the kick
    spin: float  #: [1] share of the incoming rolling spin the fit says the kick kept
    v_settled: np.ndarray  #: [m/s] (2,) velocity when the ball rolls again
    detections: int  #: outgoing detections fitted
    rms: float  #: [m] rms residual of the fit
    #: a kick of a ball at rest: (rest point [m] (2,), detections (n, 3) t, x, y from before the kick
    #: to the next touch) for the ball's fit; None for a kick of a moving ball
    track: tuple | None = None

    def to_dict(self) -> dict:
        return {"robot_id": self.robot_id, "t": self.t, "commanded": self.commanded,
                "heading": self.heading.tolist(), "v_in": self.v_in.tolist(), "v_robot": self.v_robot.tolist(), "v_out": self.v_out.tolist(),
                "spin": self.spin, "detections": self.detections, "rms": self.rms}


@dataclass(frozen=True, slots=True)
class _Step:
    t: float
    ball_pos: np.ndarray
    ball_vel: np.ndarray
    switch: float | None
    robots: dict  #: id -> (pos, theta, vel)
    armed: dict  #: id -> kick speed sent


@dataclass
class _Pending:
    t_kick: float
    history: tuple  #: the steps before the kick was reported


class KickObserver:
    """Turns the world model's kicks into ``KickObservation``s."""

    def __init__(self, ball: TwoPhaseBall, kicker_face: float, team: str = "blue") -> None:
        self.ball = ball  #: the AI's ball model for the fits (``adapt.Adaptation`` keeps it current)
        self.face = float(kicker_face)  #: [m] robot centre to the ball's centre at the kicker
        self.team = team
        self._steps: deque[_Step] = deque(maxlen=_HISTORY)
        self._last_kick: float | None = None
        self._pending: _Pending | None = None
        self.skipped: Counter = Counter()  #: reason -> kicks that gave no observation

    def tick(self, world, detections, commands) -> list[KickObservation]:
        """One control step: ``world`` (WorldState), ``detections`` ((t, x, y) ball detections, our
        frame), ``commands`` (the RobotCommands sent). Returns the kicks whose fit finished now."""
        armed = {c.robot_id: float(c.kick_speed) for c in commands
                 if getattr(c, "team", None) == self.team and c.kick_mode is not KickMode.NONE and c.kick_speed > 0}
        b = world.ball
        out = []
        if b.kick_predicted:  # a kick of ours vision does not show yet: wait for the one it shows
            b = b.seen
        kicked = b.kicked_at
        if kicked is not None and (self._last_kick is None or abs(kicked - self._last_kick) > 1e-6):
            self._last_kick = kicked
            if self._pending is not None:
                out += self._finish(detections, kicked - BEFORE)
            self._pending = _Pending(float(kicked), tuple(self._steps))
        elif self._pending is not None and detections and detections[-1][0] >= self._pending.t_kick + TRACK:
            out += self._finish(detections, self._pending.t_kick + TRACK)
        robots = {r.robot_id: (np.asarray(r.pos, dtype=float), float(r.theta), np.asarray(r.vel, dtype=float))
                  for r in world.ours}
        self._steps.append(_Step(float(world.time), np.asarray(b.pos, dtype=float), np.asarray(b.vel, dtype=float),
                                 b.switch_speed, robots, armed))
        return out

    def flush(self, detections) -> list[KickObservation]:
        """Fit the pending kick with the detections there are (the episode ended)."""
        if self._pending is None:
            return []
        return self._finish(detections, self._pending.t_kick + TRACK)

    def _finish(self, detections, t_end: float) -> list[KickObservation]:
        p, self._pending = self._pending, None
        obs, reason = self._measure(p, detections, t_end)
        if obs is None:
            self.skipped[reason] += 1
            return []
        return [obs]

    def _measure(self, p: _Pending, detections, t_end: float):
        tk = p.t_kick
        before = [s for s in p.history if s.t <= tk - BEFORE]
        if not before:
            return None, "no state before the kick"
        s = before[-1]
        dt = tk - s.t
        pos, vel = self.ball.predict(s.ball_pos, s.ball_vel, dt, s.switch)
        pos, vel = np.asarray(pos, dtype=float), np.asarray(vel, dtype=float)
        armed = {}
        for st in p.history:
            if tk - ARMED_BEFORE <= st.t <= tk + 0.02:
                armed.update(st.armed)
        best, best_d = None, math.inf
        for rid, (rp, th, rv) in s.robots.items():
            if rid not in armed:
                continue
            n = np.array([math.cos(th), math.sin(th)])
            d = float(np.linalg.norm(rp + rv * dt + self.face * n - pos))
            if d < best_d:
                best, best_d = rid, d
        if best is None or best_d > FACE_REACH:
            return None, "not kicked by an armed robot of ours"
        rp, th, rv = s.robots[best]
        n = np.array([math.cos(th), math.sin(th)])
        every = np.array(detections, dtype=float).reshape(-1, 3)
        det = every[(every[:, 0] > tk + 0.012) & (every[:, 0] <= min(t_end, tk + WINDOW))]
        if len(det) < MIN_DETECTIONS:
            return None, "too few detections after the kick"
        if float(np.linalg.norm(det[-1, 1:] - det[0, 1:])) < MIN_TRAVEL:
            return None, "the ball did not travel"
        o = fit_outgoing(self.ball, det[:, 0] - tk, det[:, 1:], pos, vel)
        if not (o.rms <= MAX_RMS and np.all(np.isfinite(o.v_out))):
            return None, "the outgoing fit is poor"
        return KickObservation(best, tk, armed[best], n, vel - rv, vel, rv, o.v_out, o.spin, o.v_settled, len(det),
                               o.rms, _rest_track(every, tk, t_end)), ""


def _rest_track(every: np.ndarray, tk: float, t_end: float):
    """(rest point, detections) of a kick at ``tk`` of a ball that lay still before it, else None."""
    before = every[(every[:, 0] >= tk - REST_BEFORE[0]) & (every[:, 0] <= tk - REST_BEFORE[1])]
    if len(before) < 4:
        return None
    rest = before[:, 1:].mean(axis=0)
    if float(np.max(np.linalg.norm(before[:, 1:] - rest, axis=1))) > REST_SPREAD:
        return None
    track = every[(every[:, 0] >= tk - REST_BEFORE[0]) & (every[:, 0] <= t_end)]
    return rest, track
