"""The ``along-pass-line`` meeting search (``meeting.along_line_meeting``), compiled (numba, cached).

Two kernels around the bang-bang arrival times (``motion.bangbang.time_to_reach``, itself
compiled): ``meeting_goals`` samples the ball's straight path as ``np.linspace`` does and puts the
robot's goal at each sample (its centre for the ball there, within the tolerance counted as
there); ``meeting_crossing`` takes the robot's times, the ball's (the two-phase model's
``time_to_distance``) and finds the earliest reachable sample, interpolated. The same operations
in the same order as the numpy code they replace, so the same numbers
(``tests/stp/test_skill_meeting.py`` compares them).
"""

from __future__ import annotations

import math

import numba
import numpy as np


@numba.njit(cache=True, error_model="numpy")
def meeting_goals(ox, oy, dx, dy, px, py, offx, offy, s_end, samples, tolerance):
    """(s (n,), goals (n, 2), dist (n,)): arc lengths ``linspace(0, s_end, samples)`` of the path from
    (ox, oy) along the unit (dx, dy), the robot's goal for each (its centre for the ball there, less
    what lies within ``tolerance`` of the robot at (px, py)) and the robot's distance to the centre."""
    s = np.empty(samples)
    goals = np.empty((samples, 2))
    dist = np.empty(samples)
    div = samples - 1
    step = s_end / div
    for i in range(samples):
        si = (i / div) * s_end if step == 0 else i * step
        si = si + 0.0
        if i == samples - 1:
            si = s_end
        s[i] = si
        cx = (ox + si * dx) - offx
        cy = (oy + si * dy) - offy
        gx, gy = cx - px, cy - py
        d = math.hypot(gx, gy)
        pull = min(d, tolerance) / max(d, 1e-12)
        dist[i] = d
        goals[i, 0] = cx - gx * pull
        goals[i, 1] = cy - gy * pull
    return s, goals, dist


@numba.njit(cache=True, error_model="numpy")
def meeting_crossing(s, t_robot, dist, tolerance, margin, speed, switch, has_switch, k_switch, acc_slide, acc_roll,
                     t0):
    """(arc length [m], robot time [s] from now) of the meeting: the first sample where the ball
    (speed ``speed`` at ``t0``, rolling below ``switch`` if ``has_switch``) comes no earlier than the
    robot plus ``margin``, linearly interpolated from the sample before; none: the least late sample."""
    n = s.shape[0]
    v = max(speed, 0.0)
    vs = k_switch * v if not has_switch else max(switch, 0.0)
    v1 = min(v, vs)
    ts = (v - v1) / acc_slide
    ds = (v * v - v1 * v1) / (2.0 * acc_slide)
    slack = np.empty(n)
    tr = np.empty(n)
    for i in range(n):
        d = max(s[i], 0.0)
        m = min(d, ds)
        t_s = 0.0 if d <= 0 else 2.0 * m / (v + math.sqrt(max(v * v - 2.0 * acc_slide * m, 0.0)))
        dr = d - ds
        disc_r = v1 * v1 - 2.0 * acc_roll * max(dr, 0.0)
        t_r = 2.0 * max(dr, 0.0) / (v1 + math.sqrt(max(disc_r, 0.0))) if disc_r >= 0 else np.inf
        if math.isnan(t_r):
            t_r = np.inf
        if math.isnan(t_s):
            t_s = 0.0
        t_ball = ((t0 + (t_s if d <= ds else ts + t_r)) - t0)
        tr[i] = 0.0 if dist[i] <= tolerance else t_robot[i]
        slack[i] = t_ball - (tr[i] + margin)
    for i in range(n):
        if slack[i] >= 0.0:
            if i == 0:
                return 0.0, tr[0]
            f = slack[i - 1] / (slack[i - 1] - slack[i])
            return s[i - 1] + f * (s[i] - s[i - 1]), tr[i - 1] + f * (tr[i] - tr[i - 1])
    j = 0  # np.argmax: the first maximum, a nan counting as the maximum
    for i in range(n):
        if math.isnan(slack[i]):
            j = i
            break
        if slack[i] > slack[j]:
            j = i
    return s[j], tr[j]
