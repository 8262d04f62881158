"""Online adaptation: every kick of ours seen in play updates the AI's kicker and redirect models.

**The model.** The physical redirect law (``kick_model``) with one kicker gain per robot::

    (v_out - v_r) . n = g_i k - d (v_in . n)    (along the kicker normal n; k: the kick speed sent)
    (v_out - v_r) . t = tk (v_in . t)           (across it; v_in relative to the robot's velocity v_r)

is linear in the parameters ``theta = (d, tk, g_1 .. g_m)`` (normal damping, tangential keep, each
robot's kicker gain), so each ``KickObservation`` is two linear measurements of ``theta``. They
are fused by a Kalman filter on ``theta`` (Bayesian linear regression with a small random-walk
process noise ``DRIFT`` per kick, i.e. recursive least squares that keeps forgetting a little, so
a model can follow a kicker that changes). A kick from rest (a pass) is a pure measurement of its
robot's gain. The share of the incoming spin that kicks keep (``spin_kept``, 0 nominal) is a
scalar filter fed by the per-kick spin fit of redirects.

**The ball.** Every kick of a ball at rest (a pass) keeps its track (``observer``); the newest
``PASSES`` of them are fitted together with the calibration's straight-kick fit
(``calibration.fit_ball.fit_ball``: the shared two-phase ball, robust least squares) once there
are ``MIN_PASSES``; a fit whose residual exceeds ``BALL_RMS`` is not used. The fitted ball is what
the AI predicts with from the next episode on (and what the kicks are fitted with).

**Bounds.** An observation whose innovation is improbable under the current belief (normalised
innovation squared above ``GATE``, the chi-square 99.9 % point of 2 degrees of freedom) is
rejected and counted; the means are kept within the physical ranges (``kick_model``,
``GAIN_RANGE``) and the variances above a floor, so the filter never freezes. One bad
observation therefore cannot move a model beyond what its own uncertainty allows.

**State.** ``Adaptation`` is plain data (``to_dict``/``from_dict``: JSON, round trip exact),
started from what the AI believed (``from_beliefs``: nominal models or a calibration) and turned
back into beliefs (``redirect``, ``actuation``) for the next episode.
"""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np

from ..calibration.fit_ball import KickData, fit_ball
from ..calibration.tracks import Series
from ..errors import ConfigError
from ..kick_model import PHYSICAL_RANGES, RedirectModel
from ..stp.actuation import Actuation, RobotActuation
from ..world.ball_model import TwoPhaseBall
from .observer import KickObservation

FORMAT = "sslcombo-adapt-state"
PRIOR_SIGMA = {"normal_damping": 0.25, "tangential_keep": 0.3, "kick_gain": 0.1}  #: prior 1-sigma [1]
DRIFT = 0.01  #: [1] random-walk 1-sigma of every parameter per observed kick
GATE = 13.8  #: chi-square(2) 99.9 %: an observation beyond this is an outlier
VAR_FLOOR = 0.01 ** 2  #: [1] no parameter's variance falls below this
GAIN_RANGE = (0.5, 1.6)  #: [1] allowed kicker gains
SPEED_SIGMA = 0.05  #: [m/s] measurement noise of a fitted velocity component ...
KICK_NOISE = 0.04  #: [1] ... plus this share of the kick (the kicker's own spread)
SPIN_PRIOR = 0.5  #: [1] prior 1-sigma of the kept spin share
SPIN_SIGMA = 0.3  #: [1] 1-sigma of one redirect's spin fit
SPIN_MIN_SPEED = 0.5  #: [m/s] a redirect of a ball slower than this says nothing of the spin
SPIN_FLOOR = 0.15  #: [1] a kept spin share below this is taken as none (the fits' noise)
LOG = 40  #: verdicts kept in the state (the newest)
PASSES = 8  #: tracks of kicks from rest kept for the ball's fit (the newest)
MIN_PASSES = 3  #: the ball is fitted from this many on
BALL_RMS = 0.004  #: [m] a ball fit with a larger rms position residual is not used


class Adaptation:
    """The kicker and redirect parameters the AI has learnt, with their uncertainty."""

    def __init__(self, mean, cov, robots, spin=(0.0, SPIN_PRIOR ** 2), *, drive=None, accepted=0, rejected=0,
                 log=None, ball=None, passes=None) -> None:
        self.mean = np.array(mean, dtype=float)
        self.cov = np.array(cov, dtype=float)
        self.robots = [int(r) for r in robots]  #: robot ids of the gains, in order
        m = 2 + len(self.robots)
        if self.mean.shape != (m,) or self.cov.shape != (m, m):
            raise ConfigError(f"adaptation state: mean {self.mean.shape} and covariance {self.cov.shape} must be "
                              f"({m},) and ({m}, {m}) for {len(self.robots)} robots")
        if not (np.all(np.isfinite(self.mean)) and np.all(np.isfinite(self.cov))):
            raise ConfigError("adaptation state: mean and covariance must be finite")
        self.spin = (float(spin[0]), float(spin[1]))  #: (mean, variance) of the kept spin share
        self.drive = {int(k): float(v) for k, v in (drive or {}).items()}  #: robot id -> drive gain (kept as given)
        self.accepted = int(accepted)
        self.rejected = int(rejected)
        self.log = list(log or [])  #: the newest verdicts, dicts
        #: the fitted ball {"acc_slide", "acc_roll", "k_switch", "rms", "passes"} (None: the AI's own)
        self.ball = None if ball is None else dict(ball)
        #: the newest tracks of kicks from rest: {"robot_id", "commanded", "t", "heading", "rest", "track"}
        self.passes = [dict(p) for p in (passes or [])]

    # -- building ---------------------------------------------------------------------------------
    @classmethod
    def from_beliefs(cls, redirect: RedirectModel, actuation: Actuation | None, robots) -> "Adaptation":
        """Start from what the AI believes: its redirect law and its robots' kickers (None: nominal)."""
        robots = sorted(int(r) for r in robots)
        acts = actuation.robots if actuation is not None else {}
        gains = [acts[r].kick_gain if r in acts else 1.0 for r in robots]
        mean = [redirect.normal_damping, redirect.tangential_keep, *gains]
        sig = [PRIOR_SIGMA["normal_damping"], PRIOR_SIGMA["tangential_keep"], *[PRIOR_SIGMA["kick_gain"]] * len(robots)]
        drive = {r: acts[r].drive_gain for r in robots if r in acts}
        return cls(mean, np.diag(np.square(sig)), robots, (redirect.spin_kept, SPIN_PRIOR ** 2), drive=drive)

    def _column(self, robot_id: int) -> int:
        if robot_id not in self.robots:  # a robot not seen before: its gain starts at 1
            self.robots.append(int(robot_id))
            m = len(self.mean)
            self.mean = np.append(self.mean, 1.0)
            cov = np.zeros((m + 1, m + 1))
            cov[:m, :m] = self.cov
            cov[m, m] = PRIOR_SIGMA["kick_gain"] ** 2
            self.cov = cov
        return 2 + self.robots.index(robot_id)

    # -- learning ---------------------------------------------------------------------------------
    def observe(self, obs: KickObservation) -> dict:
        """Fuse one kick; returns its verdict ``{"robot_id", "accepted", "nis", "reason"}`` (also logged)."""
        n = np.asarray(obs.heading, dtype=float)
        tt = np.array([-n[1], n[0]])
        v_in = np.asarray(obs.v_in, dtype=float)
        rel = np.asarray(obs.v_out, dtype=float) - np.asarray(obs.v_robot, dtype=float)
        y = np.array([rel @ n, rel @ tt])
        if not (np.all(np.isfinite(y)) and np.all(np.isfinite(v_in)) and math.isfinite(obs.commanded)):
            return self._verdict(obs, False, math.nan, "not finite")
        j = self._column(obs.robot_id)
        H = np.zeros((2, len(self.mean)))
        H[0, 0] = -float(v_in @ n)
        H[0, j] = obs.commanded
        H[1, 1] = float(v_in @ tt)
        sig = math.hypot(SPEED_SIGMA, KICK_NOISE * obs.commanded)
        R = np.diag([sig ** 2, sig ** 2])
        P = self.cov + np.eye(len(self.mean)) * DRIFT ** 2
        nu = y - H @ self.mean
        S = H @ P @ H.T + R
        nis = float(nu @ np.linalg.solve(S, nu))
        if not nis <= GATE:
            return self._verdict(obs, False, nis, "outlier")
        K = P @ H.T @ np.linalg.inv(S)
        self.mean = self.mean + K @ nu
        I_KH = np.eye(len(self.mean)) - K @ H
        self.cov = I_KH @ P @ I_KH.T + K @ R @ K.T  # Joseph form: stays symmetric, positive
        self._bound()
        self._observe_spin(obs)
        if obs.track is not None:
            self._observe_pass(obs)
        return self._verdict(obs, True, nis, "")

    def _observe_pass(self, obs: KickObservation) -> None:
        rest, track = obs.track
        n = np.asarray(obs.heading, dtype=float)
        self.passes = (self.passes + [{"robot_id": obs.robot_id, "commanded": float(obs.commanded), "t": float(obs.t),
                                       "heading": math.atan2(n[1], n[0]), "rest": [float(v) for v in rest],
                                       "track": np.asarray(track, dtype=float).round(6).tolist()}])[-PASSES:]
        if len(self.passes) < MIN_PASSES:
            return
        kicks = []
        for p in self.passes:
            tr = np.asarray(p["track"], dtype=float).reshape(-1, 3)
            kicks.append(KickData(("blue", p["robot_id"]), p["commanded"], np.asarray(p["rest"]),
                                  (p["t"] - 0.03, p["t"] + 0.02), p["heading"], Series(tr[:, 0], tr[:, 1:], np.zeros(len(tr)))))
        try:
            fit = fit_ball(kicks)
        except ConfigError:
            return
        if fit.rms <= BALL_RMS:
            b = fit.ball
            self.ball = {"acc_slide": b.acc_slide, "acc_roll": b.acc_roll, "k_switch": b.k_switch, "rms": fit.rms,
                         "passes": len(kicks)}

    def _observe_spin(self, obs: KickObservation) -> None:
        if float(np.linalg.norm(obs.v_ball)) < SPIN_MIN_SPEED:
            return
        m, v = self.spin
        v += DRIFT ** 2
        nu = float(np.clip(obs.spin, 0.0, 1.0)) - m
        s = v + SPIN_SIGMA ** 2
        if nu * nu / s > GATE / 2:  # chi-square(1) at the same level, roughly
            return
        k = v / s
        self.spin = (float(np.clip(m + k * nu, 0.0, 1.0)), max((1 - k) * v, VAR_FLOOR))

    def _bound(self) -> None:
        lo = [PHYSICAL_RANGES["normal_damping"][0], PHYSICAL_RANGES["tangential_keep"][0]]
        hi = [PHYSICAL_RANGES["normal_damping"][1], PHYSICAL_RANGES["tangential_keep"][1]]
        lo += [GAIN_RANGE[0]] * len(self.robots)
        hi += [GAIN_RANGE[1]] * len(self.robots)
        self.mean = np.clip(self.mean, lo, hi)
        self.cov = 0.5 * (self.cov + self.cov.T)
        d = np.maximum(np.diag(self.cov), VAR_FLOOR)
        np.fill_diagonal(self.cov, d)

    def _verdict(self, obs: KickObservation, ok: bool, nis: float, reason: str) -> dict:
        if ok:
            self.accepted += 1
        else:
            self.rejected += 1
        v = {"robot_id": obs.robot_id, "t": round(float(obs.t), 4), "accepted": ok,
             "nis": None if not math.isfinite(nis) else round(nis, 3), "reason": reason}
        self.log = (self.log + [v])[-LOG:]
        return v

    # -- beliefs ----------------------------------------------------------------------------------
    def ball_model(self, base: TwoPhaseBall) -> TwoPhaseBall:
        """``base`` (the AI's ball) with the fitted friction, once there is a fit."""
        if self.ball is None:
            return base
        return replace(base, name="adapted", acc_slide=self.ball["acc_slide"], acc_roll=self.ball["acc_roll"],
                       k_switch=self.ball["k_switch"])

    def redirect(self) -> RedirectModel:
        """The redirect law the AI aims with (the kicker gains are in ``actuation``)."""
        spin = self.spin[0] if self.spin[0] >= SPIN_FLOOR else 0.0
        return RedirectModel(float(self.mean[0]), float(self.mean[1]), 1.0, spin_kept=float(spin))

    def gain(self, robot_id: int) -> float:
        return float(self.mean[2 + self.robots.index(robot_id)]) if robot_id in self.robots else 1.0

    def actuation(self, base: Actuation | None, *, max_kick_speed: float, max_speed: float) -> Actuation:
        """``base`` (or no calibration) with the learnt kicker gains of every robot seen."""
        robots = dict(base.robots) if base is not None else {}
        for r in self.robots:
            old = robots.get(r, RobotActuation(drive_gain=self.drive.get(r, 1.0)))
            robots[r] = replace(old, kick_gain=self.gain(r))
        return Actuation(robots, max_kick_speed=max_kick_speed, max_speed=max_speed)

    def adapted(self, beliefs, *, max_kick_speed: float, max_speed: float):
        """``beliefs`` (a ``calibration.beliefs.Beliefs``) with what was learnt: the redirect law, the
        ball once fitted, the kicker gains (what an episode's AI is built from)."""
        return replace(beliefs, redirect=self.redirect(), ball=self.ball_model(beliefs.ball),
                       actuation=self.actuation(beliefs.actuation, max_kick_speed=max_kick_speed, max_speed=max_speed))

    def summary(self) -> dict:
        """What was learnt, with 1-sigma uncertainties (for result files and the viewer)."""
        sd = np.sqrt(np.diag(self.cov))
        return {"normal_damping": [float(self.mean[0]), float(sd[0])],
                "tangential_keep": [float(self.mean[1]), float(sd[1])],
                "kick_gain": {str(r): [self.gain(r), float(sd[2 + i])] for i, r in enumerate(self.robots)},
                "spin_kept": [self.spin[0], math.sqrt(self.spin[1])],
                "ball": None if self.ball is None else dict(self.ball),
                "accepted": self.accepted, "rejected": self.rejected}

    # -- persistence ------------------------------------------------------------------------------
    def to_dict(self) -> dict:
        return {"format": FORMAT, "mean": self.mean.tolist(), "cov": self.cov.tolist(), "robots": list(self.robots),
                "spin": list(self.spin), "drive": {str(k): v for k, v in self.drive.items()},
                "accepted": self.accepted, "rejected": self.rejected, "log": list(self.log), "ball": self.ball,
                "passes": [dict(p) for p in self.passes]}

    @classmethod
    def from_dict(cls, d) -> "Adaptation":
        if not isinstance(d, dict) or d.get("format") != FORMAT:
            raise ConfigError(f"adaptation state must be a dict with format {FORMAT!r}, got "
                              f"{type(d).__name__}{' with format ' + repr(d.get('format')) if isinstance(d, dict) else ''}")
        try:
            return cls(d["mean"], d["cov"], d["robots"], d.get("spin", (0.0, SPIN_PRIOR ** 2)),
                       drive={int(k): v for k, v in d.get("drive", {}).items()}, accepted=d.get("accepted", 0),
                       rejected=d.get("rejected", 0), log=d.get("log"), ball=d.get("ball"), passes=d.get("passes"))
        except (KeyError, TypeError, ValueError) as exc:
            if isinstance(exc, ConfigError):
                raise
            raise ConfigError(f"adaptation state is malformed: {type(exc).__name__}: {exc}") from None

    def copy(self) -> "Adaptation":
        return Adaptation.from_dict(self.to_dict())
