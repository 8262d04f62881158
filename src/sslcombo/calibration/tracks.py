"""The vision log of a calibration run: every delivered frame as arrays, and the robots' feedback.

The fits read ball and robot detections over time windows from here (capture times, the vision
noise and dropped frames as delivered), never a filtered estimate or a simulator's state.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from .bed import BedObservation, RobotKey


@dataclass(frozen=True, slots=True)
class Series:
    """Detections of one object over a time window (capture times ascending)."""

    t: np.ndarray  #: [s] (n,) capture times
    xy: np.ndarray  #: [m] (n, 2) positions
    theta: np.ndarray  #: [rad] (n,) orientations (robots; zeros for the ball)

    def __len__(self) -> int:
        return int(self.t.shape[0])


class VisionLog:
    """Frames and feedback appended step by step; windows read as ``Series``."""

    def __init__(self) -> None:
        self._ball: list[tuple[float, float, float]] = []
        self._robots: dict[RobotKey, list[tuple[float, float, float, float]]] = {}
        self._frames: list[tuple[int, float, float, float, int]] = []  # number, t_capture, t_sent, arrival, balls
        self._kicks: dict[RobotKey, list[float]] = {}
        self._contacts: dict[RobotKey, list[float]] = {}
        self._cache: dict = {}

    def add(self, obs: BedObservation) -> None:
        """Record one step's frames (ball and robot detections, blue robots only) and feedback."""
        for f in obs.frames:
            self._frames.append((int(f.frame_number), float(f.t_capture), float(f.t_sent), obs.time, len(f.balls)))
            for b in f.balls:
                self._ball.append((f.t_capture, b.x, b.y))
            for r in f.robots_blue:
                self._robots.setdefault(("blue", r.robot_id), []).append((f.t_capture, r.x, r.y, r.orientation))
            for r in f.robots_yellow:
                self._robots.setdefault(("yellow", r.robot_id), []).append((f.t_capture, r.x, r.y, r.orientation))
        for key, fb in obs.feedback.items():
            if fb.kicked:
                self._kicks.setdefault(key, []).append(obs.time)
            if fb.ball_contact:
                self._contacts.setdefault(key, []).append(obs.time)
        if obs.frames:
            self._cache.clear()

    def _arrays(self, what):
        arr = self._cache.get(what)
        if arr is None:
            rows = self._ball if what == "ball" else self._robots.get(what, [])
            arr = np.array(rows, dtype=float).reshape(-1, 3 if what == "ball" else 4)
            if len(arr):
                arr = arr[np.argsort(arr[:, 0], kind="stable")]
            self._cache[what] = arr
        return arr

    def ball(self, t0: float, t1: float) -> Series:
        """Ball detections captured in [t0, t1] [s]."""
        a = self._arrays("ball")
        m = (a[:, 0] >= t0) & (a[:, 0] <= t1)
        return Series(a[m, 0], a[m, 1:3], np.zeros(int(m.sum())))

    def robot(self, key: RobotKey, t0: float, t1: float) -> Series:
        """Detections of robot ``key`` captured in [t0, t1] [s]."""
        a = self._arrays(key)
        m = (a[:, 0] >= t0) & (a[:, 0] <= t1)
        return Series(a[m, 0], a[m, 1:3], a[m, 3])

    def kicks(self, key: RobotKey, t0: float, t1: float) -> list[float]:
        """[s] ends of the steps in [t0, t1] in which robot ``key``'s kicker fired."""
        return [t for t in self._kicks.get(key, []) if t0 <= t <= t1]

    def contacts(self, key: RobotKey, t0: float, t1: float) -> list[float]:
        """[s] ends of the steps in [t0, t1] in which robot ``key``'s ball sensor felt the ball."""
        return [t for t in self._contacts.get(key, []) if t0 <= t <= t1]

    def frames(self) -> np.ndarray:
        """(n, 5): frame number, t_capture, t_sent [s], arrival (the bed's clock) [s], ball detections."""
        return np.array(self._frames, dtype=float).reshape(-1, 5)

    def latest_ball(self) -> tuple[float, np.ndarray] | None:
        """(capture time [s], position [m]) of the latest ball detection, or None."""
        if not self._ball:
            return None
        t, x, y = self._ball[-1]
        return t, np.array([x, y])


def until_slow(s: Series, t_from: float, v_min: float, span: float = 0.1) -> Series:
    """``s`` cut where, after ``t_from`` [s], the ball's speed over ``span`` [s] first falls below ``v_min`` [m/s].

    The speed is the displacement between detections ``span`` apart (robust to the vision noise
    for any ``v_min * span`` well above it); nothing is cut before ``t_from + span``.
    """
    if len(s) < 3:
        return s
    j = np.searchsorted(s.t, s.t + span)
    ok = j < len(s)
    jj = np.minimum(j, len(s) - 1)
    dt = s.t[jj] - s.t
    with np.errstate(invalid="ignore", divide="ignore"):
        speed = np.where(ok & (dt > 0), np.linalg.norm(s.xy[jj] - s.xy, axis=1) / np.where(dt > 0, dt, 1.0), np.inf)
    slow = np.flatnonzero((s.t >= t_from + span) & (speed < v_min))
    if not len(slow):
        return s
    k = int(slow[0]) + 1
    return Series(s.t[:k], s.xy[:k], s.theta[:k])
