"""Kicks seen in vision: when did robot r's kicker fire, for a bed whose robots do not say so.

grSim's legacy protocol sends no robot feedback and the simulation protocol's ``RobotFeedback``
has only the ball sensor, so a network test bed learns of a kick from the ball's detections:
robot r was told to kick (the bed knows what it sent), the ball came to within ``NEAR`` of r's
kicker face, and then moved away from it for ``POST`` detections in a row (``MIN_STEP`` each,
``MIN_RUN`` in all),
with a velocity change along r's heading of at least ``MIN_DV`` and leaving the face along it at
``MIN_OUT`` or more. The kick time is where the
ball's straight lines before and after meet (least squares on up to ``POST`` detections each
side; a ball at rest has a line of zero velocity), held between the detections around it; the
window given to the routine is that time +- ``HALF_WINDOW``. The kick is known ``POST``
detections after it, plus the camera's delay: ``latency`` says how long that is.

A ball that bounces straight back off the face at more than ``MIN_OUT`` would pass for a weak
kick (measured in the tests: a pass that slid off the face at 41 deg incidence left it at -0.3 m/s
along the normal and is refused). Everything is on the capture clock of the frames, which on a simulator is the bed's.
"""

from __future__ import annotations

import math
from collections import deque

import numpy as np

NEAR = 0.06  #: [m] the ball's centre this close to the point it touches the kicker face
POST = 4  #: detections after the kick, each further from the face than the one before
MIN_RUN = 0.03  #: [m] ... by this much in all, ...
MIN_STEP = 0.005  #: [m] ... and from the second on by this much each (a ball at rest jitters by less)
MIN_DV = 0.5  #: [m/s] velocity change along the kicker's normal that makes it a kick, ...
MIN_OUT = 0.6  #: [m/s] ... leaving the face along its normal at least this fast (a ball sliding off it does not)
ARM_HOLD = 0.3  #: [s] a kick is looked for until this long after the last command that armed the kicker
HALF_WINDOW = 0.008  #: [s] half the kick-time window handed to the routine
_KEEP = 600  #: ball detections kept (10 s at 60 Hz)


class KickSeen:
    """Infers our robots' kicks from vision; see the module docstring.

    ``face``: [m] from a robot's centre to the ball's centre when it touches the kicker face."""

    def __init__(self, face: float) -> None:
        self.face = float(face)
        self.ball: deque = deque(maxlen=_KEEP)  #: (t_capture, x, y) of the most confident ball per frame
        self.poses: dict[int, tuple[float, float, float]] = {}  #: robot id -> its latest (x, y, theta)
        self.armed: dict[int, tuple[float, float]] = {}  #: robot id -> (first, last) time a kick command went out
        self.last_kick: dict[int, float] = {}  #: robot id -> the last kick found [s]
        self.since = -math.inf  #: [s] frames captured before this are ignored (the last placement)

    def reset(self, t: float) -> None:
        """Robots and ball were placed at ``t`` [s]: forget arms, poses and the ball's past, and
        ignore frames captured before then (still on their way)."""
        self.ball.clear()
        self.armed.clear()
        self.poses.clear()
        self.since = float(t)

    def sent(self, robot_id: int, t: float) -> None:
        """A command arming (or firing) robot ``robot_id``'s kicker went out at ``t`` [s]."""
        first, last = self.armed.get(robot_id, (t, t))
        self.armed[robot_id] = (first if t - last <= ARM_HOLD else t, t)

    def add(self, frame, team: str = "blue") -> None:
        """One vision frame (vision frame coordinates)."""
        if frame.t_capture <= self.since:
            return
        if frame.balls:
            b = max(frame.balls, key=lambda d: d.confidence)
            if not self.ball or frame.t_capture > self.ball[-1][0]:
                self.ball.append((float(frame.t_capture), float(b.x), float(b.y)))
        for r in (frame.robots_blue if team == "blue" else frame.robots_yellow):
            self.poses[r.robot_id] = (float(r.x), float(r.y), float(r.orientation))

    def found(self, now: float) -> dict[int, tuple[float, float]]:
        """Kicks found since the last call: robot id -> (t0, t1) window of the kick time [s]."""
        out = {}
        for rid, (first, last) in list(self.armed.items()):
            w = self._look(rid, first)
            if w is not None:
                out[rid] = w
                self.last_kick[rid] = 0.5 * (w[0] + w[1])
                del self.armed[rid]
            elif now - last > ARM_HOLD + 0.5:
                del self.armed[rid]
        return out

    def _look(self, rid: int, since: float):
        pose = self.poses.get(rid)
        if pose is None or len(self.ball) < POST + 2:
            return None
        x, y, th = pose
        n = np.array([math.cos(th), math.sin(th)])
        face = np.array([x, y]) + self.face * n
        start = max(since - 0.05, self.last_kick.get(rid, -math.inf) + 0.1)
        det = np.array([b for b in self.ball if b[0] >= start - 0.15])
        if len(det) < POST + 2:
            return None
        t, p = det[:, 0], det[:, 1:]
        d = np.linalg.norm(p - face, axis=1)
        for m in range(1, len(det) - POST):
            if t[m] < start or d[m] > NEAR:
                continue
            steps = np.diff(d[m:m + POST + 1])
            if not (np.all(steps > 0) and np.all(steps[1:] >= MIN_STEP) and d[m + POST] - d[m] >= MIN_RUN):
                continue
            if m + 2 + POST >= len(det):
                return None  # the split may be one or two detections later: wait for them
            # the last detection before the kick: m, or (noise, a kick just before a frame) one or two after it
            fits = [_split(t, p, c) for c in range(m, m + 3)]
            c, v_pre, v_post, _ = min(fits, key=lambda f: f[3])
            dv = v_post - v_pre
            if float(dv @ n) < MIN_DV or float(v_post @ n) < MIN_OUT:
                return None  # no kick: a touch, or a ball that slid off the face
            pre, post = slice(max(0, c - POST), c + 1), slice(c + 1, c + 1 + POST)
            a_pre = _at(t[pre], p[pre], v_pre, t[c])
            a_post = _at(t[post], p[post], v_post, t[c])
            tk = t[c] - float((a_post - a_pre) @ dv) / float(dv @ dv)
            tk = min(max(tk, t[c]), t[c + 1])
            return (tk - HALF_WINDOW, tk + HALF_WINDOW)
        return None


def _split(t: np.ndarray, p: np.ndarray, c: int):
    """(c, velocity before, after, squared residual) of two straight lines split after detection ``c``."""
    pre, post = slice(max(0, c - POST), c + 1), slice(c + 1, c + 1 + POST)
    v_pre = _velocity(t[pre], p[pre]) if c - pre.start >= 1 else np.zeros(2)
    v_post = _velocity(t[post], p[post])
    res = 0.0
    for sl, v in ((pre, v_pre), (post, v_post)):
        res += float(np.sum((p[sl] - _at(t[sl], p[sl], v, 0.0) - v * t[sl][:, None]) ** 2))
    return c, v_pre, v_post, res


def _velocity(t: np.ndarray, p: np.ndarray) -> np.ndarray:
    """[m/s] the least-squares velocity of positions ``p`` at times ``t``."""
    dt = t - t.mean()
    den = float(dt @ dt)
    return np.zeros(2) if den <= 0 else (dt @ (p - p.mean(axis=0))) / den


def _at(t: np.ndarray, p: np.ndarray, v: np.ndarray, ref: float) -> np.ndarray:
    """[m] the straight line through ``p`` at ``t`` with velocity ``v``, at time ``ref``."""
    return p.mean(axis=0) + v * (ref - t.mean())
