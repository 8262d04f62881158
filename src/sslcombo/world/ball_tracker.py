"""The ball's track: a Kalman filter with the two-phase model, gating, coasting, kick detection.

* **Prediction.** The mean moves by ``TwoPhaseBall.predict`` (sliding, then rolling), the
  covariance by the constant-velocity model with white-noise acceleration ``ball_sigma_acc``.
* **Gating.** A detection whose squared Mahalanobis distance exceeds ``ball_gate`` is not used;
  it waits as an *outlier candidate*.
* **Kicks, collisions, jumps.** Two candidates from different times that one ball could have
  produced (no faster than ``ball_max_speed``) reset the filter: position from the newer one,
  velocity from their difference (with the covariance that differencing gives). If the new
  line passes within ``kick_match_distance`` of where the old track was, it was a kick or a
  collision: ``kicked_at`` is the time of closest approach and ``switch_speed`` is
  ``k_switch`` times the kick speed, which a least-squares fit of the sliding phase to the
  detections since the kick estimates (``_fit_kick``). Otherwise the ball was moved (placed):
  the phase is unknown and the ball is assumed to roll.
* **Missed detections.** Without detections the track coasts on the model; after
  ``ball_coast_after`` it is "coasting", after ``ball_lost_after`` "lost", and the next
  detection re-acquires it without gating.
"""

from __future__ import annotations

import math

import numpy as np

from .ball_model import TwoPhaseBall
from .kalman import PointFilter
from .kick_fit import fit_kick
from .state import BallState
from .tracking_config import TrackingConfig

_ACQUIRE_VAR_VEL = 4.0  # [m^2/s^2] velocity variance of a freshly acquired ball (2 m/s 1-sigma)


TRACK_MAX = 45  #: detections since a kick handed out in ``BallState.since_kick`` (0.75 s at 60 Hz)


class BallTracker:
    """Filtered ball from position detections in our frame."""

    def __init__(self, model: TwoPhaseBall, cfg: TrackingConfig) -> None:
        self.model = model
        self.cfg = cfg
        self.f: PointFilter | None = None
        self.t_seen = -math.inf  #: [s] capture time of the last accepted detection
        self.t_reset = -math.inf
        self.kicked_at: float | None = None
        self.kick_speed: float | None = None  #: [m/s] estimated speed just after the last kick
        self.switch: float | None = None  #: [m/s] speed at which the ball (will have) started rolling
        self.max_speed_seen = 0.0  #: [m/s] since the last reset when the phase is unknown
        self.last_accepted: tuple[float, float, float, float, float] | None = None  # t, x, y, vx, vy
        self.pending: list[tuple[float, float, float]] = []  # outlier candidates (t, x, y)
        self.fit: list[tuple[float, float, float]] | None = None  # detections since the last kick
        self.track: list[tuple[float, float, float]] = []  #: accepted detections since the last kick (at most TRACK_MAX)

    # -- helpers --------------------------------------------------------------------------------
    @property
    def switch_speed(self) -> float | None:
        """[m/s] below which the ball rolls; after a kick k_switch * kick speed, else assume rolling."""
        if self.switch is not None:
            return self.switch
        if self.f is None:
            return None
        return max(self.max_speed_seen, math.hypot(self.f.vx, self.f.vy))

    def _predict_mean(self, x, y, vx, vy, dt):
        if dt <= 0.0 or (vx == 0.0 and vy == 0.0):
            return x, y, vx, vy
        return self.model.predict_one(x, y, vx, vy, dt, self.switch_speed)

    def _predict_to(self, t: float) -> None:
        f = self.f
        dt = t - f.t
        if dt <= 0.0:
            return
        f.x, f.y, f.vx, f.vy = self._predict_mean(f.x, f.y, f.vx, f.vy, dt)
        f.predict_cov(t, self.cfg.ball_sigma_acc)

    def _acquire(self, t: float, x: float, y: float) -> None:
        r = self.cfg.ball_sigma ** 2
        self.f = PointFilter(t, x, y, var_pos=r, var_vel=_ACQUIRE_VAR_VEL)
        self.t_seen = t
        self.t_reset = t
        self.kick_speed = None
        self.switch = None
        self.max_speed_seen = 0.0
        self.pending.clear()
        self.fit = None
        self.track = []
        self.last_accepted = (t, x, y, 0.0, 0.0)

    # -- public ---------------------------------------------------------------------------------
    def clear(self) -> None:
        self.__init__(self.model, self.cfg)

    def observe(self, t: float, candidates: list[tuple[float, float]], note) -> None:
        """Use the ball detections [m] of one frame captured at ``t`` [s]; ``note(msg)`` logs events."""
        cfg = self.cfg
        if self.f is not None and t < self.f.t - 1e-9:
            note(f"ball: stale detection at t={t:.4f} s (track at {self.f.t:.4f} s) rejected")
            return
        if not candidates:
            return
        if self.f is None or t - self.t_seen > cfg.ball_lost_after:
            x, y = candidates[0]
            note("ball: acquired" if self.f is None else "ball: re-acquired after being lost")
            self._acquire(t, x, y)
            return
        self._predict_to(t)
        f = self.f
        r = cfg.ball_sigma ** 2
        r_gate = r + cfg.ball_gate_floor ** 2
        best, best_d2 = None, math.inf
        for z in candidates:
            d2 = f.mahalanobis2(z[0], z[1], r_gate)
            if d2 < best_d2:
                best, best_d2 = z, d2
        if best_d2 <= cfg.ball_gate:
            f.update(best[0], best[1], r)
            self.t_seen = t
            if self.pending:
                note(f"ball: {len(self.pending)} outlier detection(s) rejected")
                self.pending.clear()
            if self.switch is None:
                self.max_speed_seen = max(self.max_speed_seen, math.hypot(f.vx, f.vy))
            elif self.fit is not None:
                self._fit_kick(t, best[0], best[1])
            if self.kicked_at is not None and len(self.track) < TRACK_MAX:
                self.track.append((t, best[0], best[1]))
            self.last_accepted = (t, f.x, f.y, f.vx, f.vy)
            return
        self._consider_reset(t, candidates, note)

    def _consider_reset(self, t, candidates, note) -> None:
        cfg = self.cfg
        kept = [p for p in self.pending if t - p[0] <= cfg.ball_pending_window]
        if len(kept) < len(self.pending):
            note(f"ball: {len(self.pending) - len(kept)} unconfirmed outlier detection(s) rejected")
        self.pending = kept
        pairs = []
        for (tp, xp, yp) in self.pending:
            dt = t - tp
            if dt < 1e-3:
                continue
            for (x, y) in candidates:
                if math.hypot(x - xp, y - yp) <= cfg.ball_max_speed * dt:
                    pairs.append((tp, xp, yp, t, x, y))
        if not pairs:
            for (x, y) in candidates:
                self.pending.append((t, x, y))
            if len(self.pending) > 16:
                self.pending = self.pending[-16:]
            return
        # pick the pair that best continues the old track (a kick), else the newest
        best = None
        for pair in pairs:
            t_k, miss = self._kick_time(pair)
            if best is None or miss < best[1]:
                best = (pair, miss, t_k)
        (t1, x1, y1, t2, x2, y2), miss, t_k = best
        dt = t2 - t1
        vx, vy = (x2 - x1) / dt, (y2 - y1) / dt
        r = cfg.ball_sigma ** 2
        self.f = PointFilter(t2, x2, y2, vx, vy, var_pos=r, var_vel=2.0 * r / (dt * dt), cov=r / dt)
        self.t_seen = t2
        self.t_reset = t2
        self.pending.clear()
        speed = math.hypot(vx, vy)
        if miss <= cfg.kick_match_distance:
            self.kicked_at = t_k
            self.kick_speed = speed + self.model.acc_slide * max(0.5 * (t1 + t2) - t_k, 0.0)
            self.switch = self.model.k_switch * self.kick_speed
            self.max_speed_seen = 0.0
            self.fit = [(t1, x1, y1), (t2, x2, y2)]
            self.track = list(self.fit)
            self._fit_kick(None, 0.0, 0.0)
            note(f"ball: kick or collision at t={t_k:.4f} s, filter reset ({speed:.2f} m/s)")
        else:
            self.kick_speed = None
            self.switch = None
            self.fit = None
            self.track = []
            self.max_speed_seen = speed
            note(f"ball: jumped {miss:.2f} m (moved or misdetected), filter reset")
        self.last_accepted = (t2, x2, y2, vx, vy)

    def _fit_kick(self, t, x, y) -> None:
        """Least-squares fit of the two-phase model to the detections since the kick.

        Along the kick line (direction from a straight-line fit of both axes), the distance is
        ``s0 + v tau - a tau^2 / 2`` while sliding (``tau = t - kicked_at``) and, after the
        switch at ``tau_s``, continues with the speed ``v - a tau_s`` and the model's
        ``acc_roll``. For each candidate ``tau_s`` (a grid up to the newest detection; the last
        candidate means "still sliding") this is linear in ``(s0, v, a)``, solved with the
        model's ``acc_slide`` as a prior on ``a`` (1-sigma ``kick_fit_acc_sigma``); the
        candidate with the least residual wins. A switch is taken as seen once
        ``kick_fit_after_switch`` detections follow it: ``switch_speed`` is then measured, not
        assumed to be ``k_switch`` times the kick speed, and the filter carries on alone. Until
        then the fit replaces the filter's mean. The fit itself is the compiled ``kick_fit.fit_kick``.
        """
        pts = self.fit
        if t is not None:
            pts.append((t, x, y))
        cfg = self.cfg
        if len(pts) > cfg.kick_fit_points:
            self._end_fit()
            return
        f = self.f
        a0, ar = self.model.acc_slide, self.model.acc_roll
        status, s0, v, acc, tau_s, last, n_after, rx, ry, dx, dy, c = fit_kick(
            np.asarray(pts, dtype=float), float(self.kicked_at), float(f.vx), float(f.vy), ar, a0,
            1.0 / cfg.kick_fit_acc_sigma ** 2, cfg.ball_sigma ** 2)
        if status == 1:  # no direction
            self._end_fit()
            return
        if status == 2:  # singular normal equations: keep the filter's mean
            return
        ref, d = np.array([rx, ry]), np.array([dx, dy])
        nrm = np.array([-d[1], d[0]])
        acc = max(acc, 0.0)
        if v <= 0.0:
            self._end_fit()
            return
        tn = f.t - self.kicked_at
        if not last and n_after >= cfg.kick_fit_after_switch:
            # the switch is in the data: measured switch speed, and the filter takes over
            v_s = v - acc * tau_s
            if v_s > 0.0:
                self.kick_speed = v
                self.switch = v_s
                dist = s0 + v * tau_s - 0.5 * acc * tau_s ** 2 + v_s * (tn - tau_s) - 0.5 * ar * (tn - tau_s) ** 2
                self._set_mean(ref + d * dist + nrm * c, d * max(v_s - ar * (tn - tau_s), 0.0))
            self._end_fit()
            return
        # still sliding as far as the data show: predicted switch at k_switch times the kick speed
        self.kick_speed = v
        self.switch = self.model.k_switch * v
        if v - acc * tn <= self.switch:
            # past the predicted switch but not seen yet: keep the sliding fit up to the prediction
            tn_s = (v - self.switch) / max(acc, 1e-9)
            dist = s0 + v * tn_s - 0.5 * acc * tn_s ** 2 + self.switch * (tn - tn_s) - 0.5 * ar * (tn - tn_s) ** 2
            self._set_mean(ref + d * dist + nrm * c, d * max(self.switch - ar * (tn - tn_s), 0.0))
        else:
            self._set_mean(ref + d * (s0 + v * tn - 0.5 * acc * tn * tn) + nrm * c, d * (v - acc * tn))

    def _set_mean(self, pos, vel) -> None:
        f = self.f
        f.x, f.y = float(pos[0]), float(pos[1])
        f.vx, f.vy = float(vel[0]), float(vel[1])

    def _end_fit(self) -> None:
        self.fit = None
        # the speed right after the fit is less certain than the filter's covariance says
        f = self.f
        v = math.hypot(f.vx, f.vy)
        f.cov.p11 = max(f.cov.p11, (self.cfg.switch_speed_sigma * v) ** 2)

    def _kick_time(self, pair) -> tuple[float, float]:
        """Time [s] and distance [m] of closest approach between the old track and the new line."""
        t1, x1, y1, t2, x2, y2 = pair
        ta, xa, ya, vxa, vya = self.last_accepted
        vx, vy = (x2 - x1) / (t2 - t1), (y2 - y1) / (t2 - t1)
        ts = np.linspace(min(ta, t1), t1, 12)
        # old track: constant velocity from the last accepted state (short span: enough)
        ox, oy = xa + vxa * (ts - ta), ya + vya * (ts - ta)
        nx, ny = x1 + vx * (ts - t1), y1 + vy * (ts - t1)
        d = np.hypot(nx - ox, ny - oy)
        i = int(np.argmin(d))
        return float(ts[i]), float(d[i])

    def state(self, now: float) -> BallState:
        """The ball predicted to ``now`` [s]."""
        cfg = self.cfg
        f = self.f
        if f is None:
            return BallState(pos=np.zeros(2), vel=np.zeros(2), visible=False, t_seen=-math.inf, status="lost")
        age = now - self.t_seen
        if age > cfg.ball_lost_after:
            status = "lost"
        elif age > cfg.ball_coast_after:
            status = "coasting"
        elif now - self.t_reset < cfg.ball_reset_hold:
            status = "reset"
        else:
            status = "tracking"
        x, y, vx, vy = self._predict_mean(f.x, f.y, f.vx, f.vy, now - f.t)
        return BallState(
            pos=np.array([x, y]), vel=np.array([vx, vy]), visible=status in ("tracking", "reset"),
            t_seen=self.t_seen, switch_speed=self.switch_speed, kicked_at=self.kicked_at, status=status,
            since_kick=tuple(self.track),
        )
