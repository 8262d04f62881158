"""The robots' drives in the embedded simulator: per-robot limits, lag and errors, applied on arrival.

When a packet arrives the robots' velocities follow their commands through ``sim.limits.
drive_response`` (compiled): the profile's speed and acceleration limits, a first-order lag of
``drive_time_constant`` over the control period, the walls, and a drive error: each robot's
persistent ``drive_gain`` error plus a relative noise of ``drive_noise``, redrawn from the
simulator's generator every ``SimConfig.drive_noise_interval``.
"""

from __future__ import annotations

import numpy as np

from .config import RobotSpec, SimConfig
from .limits import N_PARAMS, P_ACC, P_ALPHA, P_BRAKE, P_BX, P_BY, P_LAG, P_VMAX, P_WMAX, drive_response


class Drive:
    """The drives of all robots of one simulator."""

    def __init__(self, config: SimConfig, specs: tuple[RobotSpec, ...]) -> None:
        prof = [s.profile for s in specs]
        arr = lambda key: np.array([getattr(p, key) for p in prof], dtype=float)  # noqa: E731
        n = len(specs)
        f = config.field
        radius = arr("radius")
        self.n = n
        self.control_dt = config.control_dt
        self.par = np.empty((n, N_PARAMS))  #: the per-robot parameters of ``drive_response``
        for col, val in ((P_VMAX, arr("max_speed")), (P_ACC, arr("acceleration")), (P_BRAKE, arr("braking")),
                         (P_WMAX, arr("max_angular_speed")), (P_ALPHA, arr("angular_acceleration")),
                         (P_BX, f.half_length + f.boundary - radius), (P_BY, f.half_width + f.boundary - radius)):
            self.par[:, col] = val
        tau = arr("drive_time_constant")
        with np.errstate(divide="ignore"):
            self.par[:, P_LAG] = np.where(tau > 0, -np.expm1(-config.control_dt / np.where(tau > 0, tau, 1.0)), 1.0)
        self.sigma = arr("drive_noise")
        self.noisy = bool((self.sigma > 0).any())
        self.noise_steps = max(1, int(round(config.drive_noise_interval / config.physics_dt)))
        self.next_noise = 0  #: physics step of the next drive-error draw
        # the persistent gain error of each robot's drive (forward, left, angular) plus the redrawn noise
        self.gain_err = np.zeros((n, 5))
        for col in (0, 3, 4):
            self.gain_err[:, col] = arr("drive_gain") - 1.0
        self.err = self.gain_err.copy()  #: (n, 5) the drive errors in force (see ``drive_response``)

    def respond(self, rq: np.ndarray, rv: np.ndarray, motion: np.ndarray, step: int, rng: np.random.Generator) -> None:
        """The robots' velocities ``rv`` after the commands ``motion`` arrived at physics step ``step``."""
        if not self.n:
            return
        if self.noisy and step >= self.next_noise:
            self.err = self.gain_err + self.sigma[:, None] * rng.standard_normal((self.n, 5))
            while self.next_noise <= step:
                self.next_noise += self.noise_steps
        drive_response(rq, rv, motion, self.err, self.par, self.control_dt)
