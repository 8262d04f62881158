"""Fit one robot's response -- radio delay, drive lag, drive gain -- to its step commands seen by vision.

The model is the AI's own (``sslcombo.world.response.RobotResponse``): a command sent at ``t``
arrives ``command_delay`` later, the velocity moves by ``1 - exp(-period / time_constant)`` of the
way to ``gain`` times the command (``period``: how long the command was held, from the send times;
the bed's control step on an engine, a frame on a network bed) (world frame at the robot's heading, within the profile's
speed, acceleration and braking limits, which a team knows and which are not fitted) and is held
until the next command. The positions it predicts at the frames' capture times are fitted to the
robot's detections as *displacements over ``LAG`` s* (the drive's own random error, a few per cent
redrawn every ~0.1 s, makes the positions a random walk about the model: their differences over a
short lag have independent errors, the positions do not) by robust least squares (soft-L1: lost
packets make outliers), after a coarse scan over the delay (the cost is not convex in it).
The detections are on the capture clock, the commands on the bed's clock: where the two agree
(simulators) the delay is the radio's alone; the vision delay is in the frames themselves.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..errors import ConfigError
from ..world.response import RobotResponse
from .tracks import Series

DELAY_SCAN = np.arange(0.0, 0.201, 0.01)  #: [s] delays of the coarse scan
TAU_BOUNDS = (0.002, 0.5)  #: [s] drive time constant
GAIN_BOUNDS = (0.5, 1.5)  #: [1]
DELAY_BOUNDS = (0.0, 0.3)  #: [s]
LAG = 0.05  #: [s] displacements between detections about this far apart are fitted
SUB_STEP = 0.0105  #: [s] commands held longer are followed in sub-steps of at most this (an engine's step: one)


@dataclass(frozen=True, slots=True)
class StepData:
    """One robot's step commands and its detections while it ran them."""

    robot: tuple[str, int]
    sends: np.ndarray  #: [s] (K,) when each command was sent (the bed's clock), one per control step
    commands: np.ndarray  #: [m/s] (K, 2) forward, left (robot frame)
    track: Series  #: the robot's detections over the same time
    steps: int  #: how many step commands (non-zero segments) the schedule had


@dataclass(frozen=True, slots=True)
class ResponseResult:
    """The fitted response of one robot."""

    command_delay: float  #: [s] from sending a command to the robot acting on it
    time_constant: float  #: [s] first-order lag of the drive
    gain: float  #: [1] achieved / commanded velocity
    rms: float  #: [m] rms residual of the displacements over ``LAG``
    median_abs: float  #: [m] median absolute residual


def predicted_positions(data: StepData, limits: RobotResponse, delay: float, tau: float, gain: float,
                        p0: np.ndarray, theta: float) -> np.ndarray:
    """[m] (n, 2) positions at the detections' capture times under the response model."""
    sends = data.sends + delay
    seg = np.diff(sends, append=sends[-1] + limits.period)
    # a command held longer than ``SUB_STEP`` (a network bed's frame) is followed in sub-steps: the
    # drive does not wait for the next command to move on (on an engine's 10 ms steps: one each)
    parts = np.maximum(1, np.ceil(seg / SUB_STEP - 1e-6)).astype(int)
    first = np.repeat(np.cumsum(parts) - parts, parts)
    arrive = np.repeat(sends, parts) + (np.arange(len(first)) - first) * np.repeat(seg / parts, parts)
    vel = np.empty((len(arrive), 2))
    vx = vy = 0.0
    models: dict = {}  # one per sub-step duration (to 1 ms)
    j = 0
    for (f, l), n, dt in zip(data.commands.tolist(), parts.tolist(), np.round(seg / parts, 3).tolist()):
        respond = models.get(dt)
        if respond is None:
            respond = models[dt] = RobotResponse(time_constant=tau, command_delay=0.0, period=dt if dt > 0 else limits.period,
                                                 max_speed=limits.max_speed, acceleration=limits.acceleration,
                                                 braking=limits.braking).respond
        for _ in range(n):
            vx, vy, _ = respond(vx, vy, 0.0, theta, gain * f, gain * l, 0.0)
            vel[j] = vx, vy
            j += 1
    seg = np.diff(arrive, append=arrive[-1] + seg[-1] / parts[-1])
    cum = np.vstack([np.zeros(2), np.cumsum(vel * seg[:, None], axis=0)])  # position at arrive[i] - p0
    t = data.track.t
    i = np.searchsorted(arrive, t, side="right") - 1
    inside = i >= 0
    ii = np.maximum(i, 0)
    out = cum[ii] + vel[ii] * (t - arrive[ii])[:, None]
    return p0 + np.where(inside[:, None], out, 0.0)


def fit_response(data: StepData, limits: RobotResponse, scale: float = 0.002) -> ResponseResult:
    """Fit (command delay, time constant, gain) of one robot; ``limits``: its nominal limits and period."""
    tr = data.track
    if len(tr) < 30:
        raise ConfigError(f"response fit of {data.robot}: needs >= 30 detections, got {len(tr)}")
    moving = np.flatnonzero(np.any(data.commands != 0.0, axis=1))
    if not len(moving):
        raise ConfigError(f"response fit of {data.robot}: the schedule has no non-zero command")
    theta = math.atan2(float(np.mean(np.sin(tr.theta))), float(np.mean(np.cos(tr.theta))))
    before = tr.t < data.sends[moving[0]]
    p0 = np.median(tr.xy[before], axis=0) if before.sum() >= 3 else tr.xy[0]

    j = np.searchsorted(tr.t, tr.t + LAG)
    i = np.flatnonzero(j < len(tr))
    j = j[i]
    moved = tr.xy[j] - tr.xy[i]

    def residuals(p):
        pos = predicted_positions(data, limits, p[0], math.exp(p[1]), p[2], p0, theta)
        return (pos[j] - pos[i] - moved).ravel()

    lo = [DELAY_BOUNDS[0], math.log(TAU_BOUNDS[0]), GAIN_BOUNDS[0]]
    hi = [DELAY_BOUNDS[1], math.log(TAU_BOUNDS[1]), GAIN_BOUNDS[1]]

    def robust_cost(p):
        r = residuals(p) / scale
        return float(np.sum(np.sqrt(1.0 + r * r) - 1.0))

    scan = [(robust_cost([d, math.log(0.04), 1.0]), d) for d in DELAY_SCAN]
    best = None
    for _, d in sorted(scan)[:2]:
        for tau in (0.015, 0.06):
            r = least_squares(residuals, [d, math.log(tau), 1.0], bounds=(lo, hi), loss="soft_l1",
                              f_scale=scale, x_scale=[0.01, 0.5, 0.05], max_nfev=100)
            if best is None or r.cost < best.cost:
                best = r
    p = best.x
    err = np.linalg.norm(residuals(p).reshape(-1, 2), axis=1)
    return ResponseResult(float(p[0]), float(math.exp(p[1])), float(p[2]), float(np.sqrt(np.mean(err ** 2))),
                          float(np.median(err)))
