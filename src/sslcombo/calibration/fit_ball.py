"""Fit the two-phase ball and each robot's kicker to straight kicks seen by vision.

Each kick ``j`` is a ball at rest at ``rest_j`` (the mean of its detections before the kick),
kicked at an unknown time ``t0_j`` with an unknown speed ``v0_j`` along an unknown angle: its
detections are ``rest_j + u_j * travel(v0_j, t - t0_j)`` with the shared ``TwoPhaseBall``
(``acc_slide``, ``acc_roll``, ``k_switch``). One robust least-squares fit (soft-L1 loss, so a
stray detection cannot pull it) over all kicks, from several starting sliding decelerations
(a grSim-like ball drops at ~14 m/s^2, a real one slides at ~3-4), keeps the best. The kick
speeds then give each robot's kicker: ``v0 = gain * commanded (+ offset)``; the offset is kept
only when the data need it (an F-test at the 1 % level: the per-kick noise of a kicker is a few
per cent, and a spurious offset would bend the slow kicks).
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares
from scipy.sparse import lil_matrix
from scipy.stats import f as f_dist

from ..errors import ConfigError
from ..world.ball_model import TwoPhaseBall
from .tracks import Series

BALL_BOUNDS = ((0.3, 60.0), (0.02, 5.0), (0.3, 0.95))  #: acc_slide, acc_roll [m/s^2], k_switch [1]
SLIDE_STARTS = (2.5, 5.0, 14.0)  #: [m/s^2] starting sliding decelerations of the multi-start
OUTLIER = 3.5  #: [robust sigmas] a kick this far off the kicker's first fit is dropped
OFFSET_P = 0.01  #: an offset is kept when an F-test rejects "no offset" at this level


@dataclass(frozen=True, slots=True)
class KickData:
    """One straight kick as seen: the robot, what it was told, and the ball's detections."""

    robot: tuple[str, int]
    commanded: float  #: [m/s] commanded kick speed
    rest: np.ndarray  #: [m] (2,) the ball at rest before the kick
    #: [s] (lo, hi) when the kick happened: the control step whose feedback said "kicked" (the fit
    #: keeps the kick time inside it; from the shape alone a short early drop is not identifiable)
    t_window: tuple[float, float]
    heading: float  #: [rad] the kicking robot's heading (the kick's expected direction)
    track: Series  #: detections from before the kick until the ball left the usable area


@dataclass(frozen=True, slots=True)
class KickFit:
    """One kick's fitted launch."""

    t0: float  #: [s] kick time
    speed: float  #: [m/s] launch speed
    angle: float  #: [rad] launch direction


@dataclass(frozen=True, slots=True)
class BallResult:
    """The fitted ball, each kick's launch, and the position residuals."""

    ball: TwoPhaseBall
    kicks: tuple[KickFit, ...]
    rms: float  #: [m] rms position residual over all detections (inliers and outliers)
    median_abs: float  #: [m] median absolute position residual


@dataclass(frozen=True, slots=True)
class KickerResult:
    """One robot's kicker: achieved = gain * commanded + offset."""

    gain: float  #: [1]
    offset: float  #: [m/s]
    rms: float  #: [m/s] rms of the achieved speeds about the fit
    kicks: int


def kick_positions(ball: TwoPhaseBall, rest, t0, speed, angle, t) -> np.ndarray:
    """[m] (n, 2) positions at times ``t`` of balls kicked from ``rest`` (broadcast per detection)."""
    tau = np.maximum(np.asarray(t) - t0, 0.0)
    dist, _ = ball.travel(speed, tau)
    return np.asarray(rest) + np.stack([np.cos(angle), np.sin(angle)], axis=-1) * np.asarray(dist)[..., None]


def _guess(k: KickData) -> tuple[float, float, float]:
    """(t0, speed, angle) to start from: the kick window, and the first detections that left the rest point."""
    d = np.linalg.norm(k.track.xy - k.rest, axis=1)
    moved = np.flatnonzero(d > 0.02)
    if len(moved) < 3:
        raise ConfigError(f"kick by {k.robot} at {k.commanded:.2f} m/s: the ball was not seen moving "
                          f"({len(moved)} detections away from its rest point)")
    i, j = moved[0], moved[min(len(moved) - 1, 4)]
    dt = max(k.track.t[j] - k.track.t[i], 1e-3)
    speed = max(float((d[j] - d[i]) / dt), 0.2)
    far = k.track.xy[moved[-1]] - k.rest
    angle = math.atan2(far[1], far[0])
    return 0.5 * (k.t_window[0] + k.t_window[1]), speed, angle


def fit_ball(kicks: list[KickData], scale: float = 0.004) -> BallResult:
    """Fit the shared two-phase ball and every kick's launch; ``scale`` [m]: the soft-L1 inlier scale."""
    if len(kicks) < 2:
        raise ConfigError(f"the ball fit needs at least 2 straight kicks, got {len(kicks)}")
    idx = np.concatenate([np.full(len(k.track), j) for j, k in enumerate(kicks)])
    t = np.concatenate([k.track.t for k in kicks])
    xy = np.concatenate([k.track.xy for k in kicks])
    rest = np.stack([k.rest for k in kicks])[idx]
    starts = np.array([_guess(k) for k in kicks])
    n = len(kicks)
    sparsity = lil_matrix((2 * len(t), 3 + 3 * n), dtype=int)
    sparsity[:, :3] = 1
    for j in range(n):
        rows = np.flatnonzero(idx == j)
        for c in range(3):
            sparsity[2 * rows, 3 + 3 * j + c] = 1
            sparsity[2 * rows + 1, 3 + 3 * j + c] = 1
    lo = [b[0] for b in BALL_BOUNDS] + [v for k in kicks for v in (k.t_window[0], 0.05, -np.inf)]
    hi = [b[1] for b in BALL_BOUNDS] + [v for k in kicks for v in (k.t_window[1], 12.0, np.inf)]

    def residuals(p):
        ball = TwoPhaseBall(acc_slide=p[0], acc_roll=p[1], k_switch=p[2])
        per = p[3:].reshape(n, 3)
        pos = kick_positions(ball, rest, per[idx, 0], per[idx, 1], per[idx, 2], t)
        return (pos - xy).ravel()

    best = None
    for a in SLIDE_STARTS:
        x0 = np.concatenate([[a, 0.4, 0.7], starts.ravel()])
        x0 = np.clip(x0, np.array(lo) + 1e-9, np.array(hi) - 1e-9)
        r = least_squares(residuals, x0, bounds=(lo, hi), loss="soft_l1", f_scale=scale, jac_sparsity=sparsity,
                          x_scale="jac", max_nfev=200)
        if best is None or r.cost < best.cost:
            best = r
    p = best.x
    res = residuals(p).reshape(-1, 2)
    err = np.linalg.norm(res, axis=1)
    ball = TwoPhaseBall(name="calibrated", acc_slide=float(p[0]), acc_roll=float(p[1]), k_switch=float(p[2]))
    fits = tuple(KickFit(float(a), float(b), float(math.remainder(c, 2 * math.pi))) for a, b, c in p[3:].reshape(n, 3))
    return BallResult(ball, fits, float(np.sqrt(np.mean(err ** 2))), float(np.median(err)))


def fit_kicker(commanded, achieved) -> KickerResult:
    """``achieved = gain * commanded`` (+ ``offset`` when it lowers the residual clearly) [m/s].

    A kick more than ``OUTLIER`` robust sigmas off the first fit (a kick the plate met badly) is
    dropped before the final fit, at most a quarter of them.
    """
    c = np.asarray(commanded, dtype=float)
    v = np.asarray(achieved, dtype=float)
    if len(c) >= 5:
        g = float(np.median(v / c))
        res = v - g * c
        sigma = 1.4826 * float(np.median(np.abs(res - np.median(res))))
        bad = np.argsort(-np.abs(res))[: len(c) // 4]
        bad = bad[np.abs(res[bad]) > OUTLIER * max(sigma, 1e-9)]
        keep = np.setdiff1d(np.arange(len(c)), bad)
        c, v = c[keep], v[keep]
        return _kicker_fit(c, v, len(keep) + len(bad))
    return _kicker_fit(c, v, len(c))


def _kicker_fit(c: np.ndarray, v: np.ndarray, kicks: int) -> KickerResult:
    if len(c) < 2 or np.ptp(c) <= 0:
        if len(c) < 1:
            raise ConfigError("a kicker fit needs at least one kick")
        g = float(np.sum(c * v) / np.sum(c * c))
        return KickerResult(g, 0.0, float(np.sqrt(np.mean((v - g * c) ** 2))), kicks)
    g0 = float(np.sum(c * v) / np.sum(c * c))
    ss0 = float(np.sum((v - g0 * c) ** 2))
    g1, o1 = np.polyfit(c, v, 1)
    ss1 = float(np.sum((v - g1 * c - o1) ** 2))
    dof = len(c) - 2
    if len(np.unique(c)) >= 3 and ss1 > 0 and (ss0 - ss1) / (ss1 / dof) > f_dist.ppf(1.0 - OFFSET_P, 1, dof):
        return KickerResult(float(g1), float(o1), math.sqrt(ss1 / len(c)), kicks)
    return KickerResult(g0, 0.0, math.sqrt(ss0 / len(c)), kicks)


def fit_launch(ball: TwoPhaseBall, kick: KickData, scale: float = 0.004) -> KickFit:
    """One kick's launch (time, speed, angle) with the ball model known (e.g. a pass before a redirect)."""
    t0, speed, angle = _guess(kick)

    def residuals(p):
        return (kick_positions(ball, kick.rest, p[0], p[1], p[2], kick.track.t) - kick.track.xy).ravel()

    lo, hi = [kick.t_window[0], 0.05, -np.inf], [kick.t_window[1], 12.0, np.inf]
    r = least_squares(residuals, np.clip([t0, speed, angle], np.array(lo) + 1e-9, np.array(hi) - 1e-9),
                      bounds=(lo, hi), loss="soft_l1", f_scale=scale, x_scale="jac", max_nfev=100)
    return KickFit(float(r.x[0]), float(r.x[1]), float(math.remainder(r.x[2], 2 * math.pi)))
