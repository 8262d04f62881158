"""The straight two-phase ball model: the ball slides, then rolls.

A kicked ball first slides with deceleration ``acc_slide``; when its speed has fallen to
``k_switch`` times the kick speed it starts rolling with the much smaller ``acc_roll``. These are
the parameters of ssl-vision's ``SSL_GeometryModels.straight_two_phase``. Every function is
vectorised with numpy broadcasting over speeds, times and distances.

``switch_speed`` is the speed [m/s] at which a ball rolls; it defaults to ``k_switch * speed``,
i.e. a ball that was just kicked. A ball whose speed is at or below ``switch_speed`` rolls.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .._config import load_named
from ..errors import ConfigError


@dataclass(frozen=True, slots=True)
class TwoPhaseBall:
    """Ball parameters. SI units."""

    name: str = "default"
    radius: float = 0.0215  #: [m]
    mass: float = 0.046  #: [kg]
    acc_slide: float = 3.6  #: [m/s^2] deceleration while sliding (> 0)
    acc_roll: float = 0.35  #: [m/s^2] deceleration while rolling (> 0)
    k_switch: float = 0.69  #: [1] rolling starts at this fraction of the kick speed, in (0, 1)

    def __post_init__(self) -> None:
        for key in ("radius", "mass", "acc_slide", "acc_roll"):
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and np.isfinite(v) and v > 0):
                raise ConfigError(f"ball {key} must be a finite number > 0, got {v!r}")
        if not 0.0 < self.k_switch < 1.0:
            raise ConfigError(f"ball k_switch must be in (0, 1), got {self.k_switch!r}")

    # -- internal helpers -------------------------------------------------------------------
    def _phases(self, speed, switch_speed):
        v = np.maximum(np.asarray(speed, dtype=float), 0.0)
        vs = self.k_switch * v if switch_speed is None else np.maximum(np.asarray(switch_speed, dtype=float), 0.0)
        v1 = np.minimum(v, vs)  # speed when rolling starts
        t_slide = (v - v1) / self.acc_slide
        d_slide = (v * v - v1 * v1) / (2.0 * self.acc_slide)
        return v, v1, t_slide, d_slide

    # -- public API -------------------------------------------------------------------------
    def travel(self, speed, t, switch_speed=None):
        """Distance [m] travelled and speed [m/s] after time ``t`` [s] from current ``speed``."""
        v, v1, ts, ds = self._phases(speed, switch_speed)
        t = np.maximum(np.asarray(t, dtype=float), 0.0)
        in_slide = t <= ts
        tr = np.clip(t - ts, 0.0, v1 / self.acc_roll)
        ts_eff = np.minimum(t, ts)
        d_slide_part = v * ts_eff - 0.5 * self.acc_slide * ts_eff * ts_eff
        d_roll_part = v1 * tr - 0.5 * self.acc_roll * tr * tr
        dist = np.where(in_slide, d_slide_part, ds + d_roll_part)
        spd = np.where(in_slide, v - self.acc_slide * t, np.maximum(v1 - self.acc_roll * (t - ts), 0.0))
        return dist, spd

    def stop_distance(self, speed, switch_speed=None):
        """Distance [m] the ball travels until it stops."""
        if _floats(speed, switch_speed):
            return np.float64(self.stop_distance_one(speed, switch_speed))
        v, v1, ts, ds = self._phases(speed, switch_speed)
        return ds + v1 * v1 / (2.0 * self.acc_roll)

    def stop_time(self, speed, switch_speed=None):
        """Time [s] until the ball stops."""
        v, v1, ts, ds = self._phases(speed, switch_speed)
        return ts + v1 / self.acc_roll

    def time_to_distance(self, speed, distance, switch_speed=None):
        """Time [s] the ball needs to travel ``distance`` [m]; ``inf`` where it stops short."""
        if _floats(speed, distance, switch_speed):
            return np.float64(self.time_to_distance_one(speed, distance, switch_speed))
        v, v1, ts, ds = self._phases(speed, switch_speed)
        d = np.maximum(np.asarray(distance, dtype=float), 0.0)
        # sliding part: v t - a t^2/2 = d  ->  t = 2d / (v + sqrt(v^2 - 2 a d))
        disc_s = np.maximum(v * v - 2.0 * self.acc_slide * np.minimum(d, ds), 0.0)
        with np.errstate(divide="ignore", invalid="ignore"):
            t_s = np.where(d <= 0, 0.0, 2.0 * np.minimum(d, ds) / (v + np.sqrt(disc_s)))
            dr = d - ds
            disc_r = v1 * v1 - 2.0 * self.acc_roll * np.maximum(dr, 0.0)
            t_r = np.where(disc_r >= 0, 2.0 * np.maximum(dr, 0.0) / (v1 + np.sqrt(np.maximum(disc_r, 0.0))), np.inf)
        t_r = np.where(np.isnan(t_r), np.inf, t_r)
        t_s = np.where(np.isnan(t_s), 0.0, t_s)
        return np.where(d <= ds, t_s, ts + t_r)

    def speed_after_distance(self, speed, distance, switch_speed=None):
        """Speed [m/s] the ball has after travelling ``distance`` [m] (0 where it stops short)."""
        if _floats(speed, distance, switch_speed):
            return np.float64(self.speed_after_distance_one(speed, distance, switch_speed))
        v, v1, ts, ds = self._phases(speed, switch_speed)
        d = np.maximum(np.asarray(distance, dtype=float), 0.0)
        s2_slide = v * v - 2.0 * self.acc_slide * d
        s2_roll = v1 * v1 - 2.0 * self.acc_roll * (d - ds)
        return np.sqrt(np.maximum(np.where(d <= ds, s2_slide, s2_roll), 0.0))

    def kick_speed_for(self, distance, arrival_speed):
        """Kick speed [m/s] so that a freshly kicked ball has ``arrival_speed`` after ``distance``."""
        if distance is not None and arrival_speed is not None and _floats(distance, arrival_speed):
            return np.float64(self.kick_speed_for_one(distance, arrival_speed))
        d = np.maximum(np.asarray(distance, dtype=float), 0.0)
        s = np.maximum(np.asarray(arrival_speed, dtype=float), 0.0)
        k = self.k_switch
        v_slide = np.sqrt(s * s + 2.0 * self.acc_slide * d)
        v_roll = np.sqrt((s * s + 2.0 * self.acc_roll * d) / (k * k + self.acc_roll * (1 - k * k) / self.acc_slide))
        return np.where(s >= k * v_slide, v_slide, v_roll)

    def predict(self, pos, vel, t, switch_speed=None):
        """Position [m] and velocity [m/s] after ``t`` [s] of a ball at ``pos`` moving with ``vel``.

        ``pos``/``vel`` have shape (..., 2); ``t`` broadcasts against their leading shape.
        """
        pos = np.asarray(pos, dtype=float)
        vel = np.asarray(vel, dtype=float)
        speed = np.hypot(vel[..., 0], vel[..., 1])
        with np.errstate(invalid="ignore", divide="ignore"):
            direction = np.where(speed[..., None] > 1e-12, vel / np.maximum(speed, 1e-12)[..., None], 0.0)
        dist, spd = self.travel(speed, t, switch_speed)
        dist = np.asarray(dist)
        spd = np.asarray(spd)
        return pos + direction * dist[..., None], direction * spd[..., None]


    def predict_one(self, x: float, y: float, vx: float, vy: float, t: float, switch_speed=None):
        """``predict`` for one ball and one time, in floats: (x, y, vx, vy) after ``t`` [s].

        The same operations in the same order on scalars (the world model's hot path): the result
        is bit for bit ``predict``'s, without numpy's per-call cost on 0-d arrays.
        """
        speed = float(np.hypot(vx, vy))
        if speed > 1e-12:
            m = max(speed, 1e-12)
            dx, dy = vx / m, vy / m
        else:
            dx = dy = 0.0
        v = max(speed, 0.0)
        vs = self.k_switch * v if switch_speed is None else max(float(switch_speed), 0.0)
        v1 = min(v, vs)
        ts = (v - v1) / self.acc_slide
        ds = (v * v - v1 * v1) / (2.0 * self.acc_slide)
        t = max(float(t), 0.0)
        if t <= ts:
            dist = v * t - 0.5 * self.acc_slide * t * t  # ts_eff = min(t, ts) = t
            spd = v - self.acc_slide * t
        else:
            tr = min(max(t - ts, 0.0), v1 / self.acc_roll)
            dist = ds + (v1 * tr - 0.5 * self.acc_roll * tr * tr)
            spd = max(v1 - self.acc_roll * (t - ts), 0.0)
        return x + dx * dist, y + dy * dist, dx * spd, dy * spd


    # -- one ball, in floats ------------------------------------------------------------------
    # ``_phases``, ``stop_distance``, ``time_to_distance`` and ``speed_after_distance`` for one
    # speed and one distance: the same operations in the same order on Python floats (``max``/
    # ``min`` for numpy's maximum/minimum, a division by zero as numpy's inf or nan), so bit for bit
    # the vectorised results (tests/world/test_ball_model_one.py) at a fraction of the cost; the
    # vectorised functions take them (as a numpy float) when every argument is one float.
    def _phases_one(self, speed: float, switch_speed) -> tuple[float, float, float, float]:
        v = max(float(speed), 0.0)
        vs = self.k_switch * v if switch_speed is None else max(float(switch_speed), 0.0)
        v1 = min(v, vs)
        return v, v1, (v - v1) / self.acc_slide, (v * v - v1 * v1) / (2.0 * self.acc_slide)

    def stop_distance_one(self, speed: float, switch_speed=None) -> float:
        """``stop_distance`` of one speed [m/s], as a float [m]."""
        _, v1, _, ds = self._phases_one(speed, switch_speed)
        return ds + v1 * v1 / (2.0 * self.acc_roll)

    def time_to_distance_one(self, speed: float, distance: float, switch_speed=None) -> float:
        """``time_to_distance`` of one speed and distance, as a float [s] (``inf`` where it stops short)."""
        v, v1, ts, ds = self._phases_one(speed, switch_speed)
        d = max(float(distance), 0.0)
        if d <= ds:
            if d <= 0:
                return 0.0
            m = min(d, ds)
            t_s = _divide(2.0 * m, v + math.sqrt(max(v * v - 2.0 * self.acc_slide * m, 0.0)))
            return 0.0 if math.isnan(t_s) else t_s
        dr = d - ds
        disc_r = v1 * v1 - 2.0 * self.acc_roll * max(dr, 0.0)
        if not disc_r >= 0:
            return ts + math.inf
        t_r = _divide(2.0 * max(dr, 0.0), v1 + math.sqrt(max(disc_r, 0.0)))
        return ts + (math.inf if math.isnan(t_r) else t_r)

    def kick_speed_for_one(self, distance: float, arrival_speed: float) -> float:
        """``kick_speed_for`` of one distance and arrival speed, as a float [m/s]."""
        d = max(float(distance), 0.0)
        s = max(float(arrival_speed), 0.0)
        k = self.k_switch
        v_slide = math.sqrt(s * s + 2.0 * self.acc_slide * d)
        if s >= k * v_slide:
            return v_slide
        return math.sqrt((s * s + 2.0 * self.acc_roll * d) / (k * k + self.acc_roll * (1 - k * k) / self.acc_slide))

    def speed_after_distance_one(self, speed: float, distance: float, switch_speed=None) -> float:
        """``speed_after_distance`` of one speed and distance, as a float [m/s]."""
        v, v1, ts, ds = self._phases_one(speed, switch_speed)
        d = max(float(distance), 0.0)
        s2 = v * v - 2.0 * self.acc_slide * d if d <= ds else v1 * v1 - 2.0 * self.acc_roll * (d - ds)
        return math.sqrt(max(s2, 0.0))


def _floats(*vals) -> bool:
    """Every value a float (or numpy float64) or None: the one-ball functions' case."""
    return all(v is None or type(v) is float or type(v) is np.float64 for v in vals)


def _divide(a: float, b: float) -> float:
    """``a / b`` as numpy divides floats: inf (signed) or nan for a zero ``b``."""
    if b != 0.0:
        return a / b
    if a == 0.0 or math.isnan(a):
        return math.nan
    return math.copysign(math.inf, a) * math.copysign(1.0, b)


def load_ball(name: str = "default") -> TwoPhaseBall:
    """Load packaged ball parameters (data/ball.toml)."""
    return load_named(TwoPhaseBall, "ball.toml", name, "ball model")
