"""The simulated camera: captures at the profile's rate, with noise, misses, frame drops and delay.

``Camera.capture`` turns a true state into a ``VisionFrame`` (or None when the frame is dropped),
drawing from the simulator's generator in a fixed order; ``Camera.deliver`` hands out the frames
whose delivery step has come. Captures happen on physics steps: capture k is taken at step
``round(k / (rate * physics_dt))``; it is delivered ``ceil(delay / physics_dt)`` steps later with
``t_sent = t_capture + delay``.
"""

from __future__ import annotations

import math
from collections import deque

import numba
import numpy as np

from ..frames import BallDetection, RobotDetection, VisionFrame
from ..profiles import VisionProfile
from .records import ball_detection, robot_detection, vision_frame


@numba.njit(cache=True)
def noisy_poses(q, noise, sigma):
    """(n, 3) poses ``q`` plus ``sigma`` (3,) times ``noise[2:]`` (row-major), heading wrapped into [-pi, pi).

    The same arithmetic as ``Camera.capture`` (bit for bit)."""
    n = q.shape[0]
    out = np.empty((n, 3))
    for i in range(n):
        out[i, 0] = q[i, 0] + sigma[0] * noise[2 + 3 * i]
        out[i, 1] = q[i, 1] + sigma[1] * noise[3 + 3 * i]
        th = q[i, 2] + sigma[2] * noise[4 + 3 * i]
        out[i, 2] = np.remainder(th + math.pi, 2 * math.pi) - math.pi
    return out


class Camera:
    """One camera covering the whole field."""

    def __init__(self, profile: VisionProfile, physics_dt: float, robot_ids: list[tuple[str, int]] | None = None) -> None:
        self.profile = profile
        self._dt = physics_dt
        self._steps_per_frame = 1.0 / (profile.rate * physics_dt)
        self._delay_steps = int(math.ceil(profile.delay / physics_dt - 1e-9))
        self._next = 1  # index of the next capture
        self._cap_for, self._cap = 0, 0  # capture_step() cache: for capture number, its physics step
        self._pending: deque[tuple[int, VisionFrame]] = deque()
        self._ids: list[tuple[str, int]] = list(robot_ids or [])  #: the robots of ``capture_poses``, in row order
        self._blue = [k for k, (team, _) in enumerate(self._ids) if team == "blue"]
        self._yellow = [k for k, (team, _) in enumerate(self._ids) if team != "blue"]
        self._sigma = np.array([profile.robot_sigma, profile.robot_sigma, profile.robot_angle_sigma])

    def capture_step(self) -> int:
        """The physics step index of the next capture."""
        if self._next != self._cap_for:
            self._cap_for = self._next
            self._cap = int(round(self._next * self._steps_per_frame))
        return self._cap

    def capture(self, step: int, ball_pos, robot_ids: list[tuple[str, int]], x: np.ndarray, y: np.ndarray,
                theta: np.ndarray, rng: np.random.Generator) -> None:
        """Take capture number ``self._next`` of the state at physics ``step``.

        ``x``, ``y``, ``theta`` (n,) are the poses of the robots ``robot_ids`` (team, id).
        """
        p = self.profile
        number = self._next
        self._next += 1
        n = len(robot_ids)
        u = rng.random(2 + n)  # frame drop, ball miss, robot misses
        noise = rng.standard_normal(2 + 3 * n)
        if u[0] < p.frame_drop:
            return
        t = step * self._dt
        balls: tuple[BallDetection, ...] = ()
        if u[1] >= p.ball_miss:
            balls = (BallDetection(float(ball_pos[0] + p.ball_sigma * noise[0]),
                                   float(ball_pos[1] + p.ball_sigma * noise[1])),)
        rn = noise[2:]
        xs = (x + p.robot_sigma * rn[0::3]).tolist()
        ys = (y + p.robot_sigma * rn[1::3]).tolist()
        th = theta + p.robot_angle_sigma * rn[2::3]
        th = (np.remainder(th + math.pi, 2 * math.pi) - math.pi).tolist()
        miss = (u[2:] < p.robot_miss).tolist() if p.robot_miss > 0 else None
        blue, yellow = [], []
        for i, (team, rid) in enumerate(robot_ids):
            if miss is not None and miss[i]:
                continue
            det = RobotDetection(rid, xs[i], ys[i], th[i])
            (blue if team == "blue" else yellow).append(det)
        frame = VisionFrame(frame_number=number, t_capture=t, t_sent=t + p.delay, camera_id=0, balls=balls,
                            robots_blue=tuple(blue), robots_yellow=tuple(yellow))
        self._pending.append((step + self._delay_steps, frame))

    def capture_poses(self, step: int, ball_pos, q: np.ndarray, rng: np.random.Generator) -> None:
        """``capture`` for the robots given at construction, their poses as rows (x, y, theta) of ``q``.

        The same random draws in the same order, and the same frame, as ``capture``.
        """
        p = self.profile
        number = self._next
        self._next += 1
        n = q.shape[0]
        u = rng.random(2 + n)  # frame drop, ball miss, robot misses
        noise = rng.standard_normal(2 + 3 * n)
        if u[0] < p.frame_drop:
            return
        t = step * self._dt
        balls: tuple[BallDetection, ...] = ()
        if u[1] >= p.ball_miss:
            balls = (ball_detection(float(ball_pos[0] + p.ball_sigma * noise[0]),
                                    float(ball_pos[1] + p.ball_sigma * noise[1])),)
        rows = noisy_poses(q, noise, self._sigma).tolist()
        ids = self._ids
        seen = (u[2:] >= p.robot_miss).tolist() if p.robot_miss > 0 else None
        teams = ([], [])
        det = robot_detection  # the same records as RobotDetection(...), a third of the time (sim.records)
        for team, rows_of in zip(teams, (self._blue, self._yellow)):  # plain loops: no comprehension frames
            for k in rows_of:
                if seen is None or seen[k]:
                    r = rows[k]
                    team.append(det(ids[k][1], r[0], r[1], r[2]))
        frame = vision_frame(number, t, t + p.delay, 0, balls, tuple(teams[0]), tuple(teams[1]))
        self._pending.append((step + self._delay_steps, frame))

    def has_due(self, step: int) -> bool:
        """A frame is due for delivery at or before physics ``step``."""
        return bool(self._pending) and self._pending[0][0] <= step

    def deliver(self, step: int) -> tuple[VisionFrame, ...]:
        """Frames whose delivery step is at or before physics ``step``, oldest first."""
        out = []
        while self._pending and self._pending[0][0] <= step:
            out.append(self._pending.popleft()[1])
        return tuple(out)
