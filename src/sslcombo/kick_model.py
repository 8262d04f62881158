"""The redirect (kick on a moving ball) model shared by the simulator and the AI.

When the kicker fires on a moving ball, the outgoing velocity is (league's usual model, as in
grSim and TIGERs): the kick along the robot's heading ``n``, plus the incoming velocity's normal
component reversed and damped, plus most of its tangential component::

    v_in_n = (v_in . n) n            (negative along n for a ball coming at the kicker)
    v_out  = kick_speed * n - normal_damping * v_in_n + tangential_keep * (v_in - v_in_n)

``v_in`` is the ball's velocity relative to the robot. The simulator applies this model; the AI
inverts it (``heading_for``) to aim a redirect. Both read the same ``RedirectModel``.

A *settled* model (``settled=True``, made by ``sslcombo calibrate``) describes the ball after it
has settled into rolling, as the launch velocity of an equivalent fresh kick
(``kick_gain * kick_speed * n - normal_damping * v_in_n + tangential_keep * v_in_t``, which then
slides and rolls by the ball model): a kick that keeps the ball's rolling spin bends it back
towards its incoming direction, which moves both factors outside [0, 1] (docs/calibration.md).
The default model is the physical one with ``kick_gain`` 1, exactly as before.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from .errors import ConfigError

#: allowed factors of a physical model (the simulator's law) and of a settled (calibrated) one
PHYSICAL_RANGES = {"normal_damping": (0.0, 1.0), "tangential_keep": (0.0, 1.0), "kick_gain": (0.05, 2.0)}
SETTLED_RANGES = {"normal_damping": (-1.5, 1.5), "tangential_keep": (0.0, 2.5), "kick_gain": (0.05, 2.0)}


@dataclass(frozen=True, slots=True)
class RedirectModel:
    """Factors of the redirect model. Dimensionless."""

    normal_damping: float = 0.2  #: [1] fraction of the incoming normal component, reversed
    tangential_keep: float = 0.9  #: [1] fraction of the incoming tangential component kept
    kick_gain: float = 1.0  #: [1] outgoing kick part / kick speed (a calibrated model's fit; 1: physical)
    #: the factors describe the settled ball (a calibration's fit) and may lie in SETTLED_RANGES
    settled: bool = False
    #: [1] share of the incoming ball's rolling spin the kick keeps (grSim, rSim: 1; a kick that
    #: resets the spin: 0). With spin the kicked ball slides with its contact point slipping
    #: against the old spin and bends towards its incoming direction until it rolls; the AI's
    #: aim (``stp.skills.spin_aim``) predicts that path. 0 keeps the plain model, bit for bit.
    spin_kept: float = 0.0

    def __post_init__(self) -> None:
        v = self.spin_kept
        if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and 0.0 <= v <= 1.0):
            raise ConfigError(f"redirect model spin_kept must be in [0, 1], got {v!r}")
        if not isinstance(self.settled, bool):
            raise ConfigError(f"redirect model settled must be a bool, got {self.settled!r}")
        ranges = SETTLED_RANGES if self.settled else PHYSICAL_RANGES
        for key, (lo, hi) in ranges.items():
            v = getattr(self, key)
            if not (isinstance(v, (int, float)) and not isinstance(v, bool) and math.isfinite(v) and lo <= v <= hi):
                what = "settled redirect model" if self.settled else "redirect model"
                raise ConfigError(f"{what} {key} must be in [{lo:g}, {hi:g}], got {v!r}")

    def outgoing(self, kick_speed: float, heading, v_in) -> np.ndarray:
        """Outgoing ball velocity [m/s] (2,) for a kick of ``kick_speed`` [m/s] along unit ``heading``."""
        n = np.asarray(heading, dtype=float)
        n = n / np.linalg.norm(n)
        v = np.asarray(v_in, dtype=float)
        vn = float(v @ n) * n
        return (self.kick_gain * kick_speed) * n - self.normal_damping * vn + self.tangential_keep * (v - vn)

    def heading_for(self, kick_speed: float, v_in, target_dir) -> float | None:
        """The heading angle [rad] that sends the ball along ``target_dir``, or None if none can.

        Solves ``angle(outgoing(kick_speed, n(phi), v_in)) == angle(target_dir)`` for phi by
        bracketing the root near the target direction (the heading lies between the target
        direction and the direction that cancels the tangential carry-over).
        """
        d = np.asarray(target_dir, dtype=float)
        if not np.all(np.isfinite(d)) or np.linalg.norm(d) == 0:
            raise ConfigError(f"redirect target direction must be a finite non-zero vector, got {target_dir!r}")
        d = d / np.linalg.norm(d)
        v = np.asarray(v_in, dtype=float)
        base = math.atan2(d[1], d[0])

        def err(phi: float) -> float:
            out = self.outgoing(kick_speed, (math.cos(phi), math.sin(phi)), v)
            if out @ d <= 0:
                return math.nan
            return math.atan2(d[0] * out[1] - d[1] * out[0], out @ d)

        # Sample headings within +-80 deg of the target direction, then bisect a sign change.
        grid = base + np.radians(np.linspace(-80.0, 80.0, 161))
        errs = np.array([err(p) for p in grid])
        best = None
        for i in range(len(grid) - 1):
            e0, e1 = errs[i], errs[i + 1]
            if math.isnan(e0) or math.isnan(e1) or e0 * e1 > 0:
                continue
            lo, hi, elo = grid[i], grid[i + 1], e0
            for _ in range(50):
                mid = 0.5 * (lo + hi)
                em = err(mid)
                if math.isnan(em):
                    break
                if (em < 0) == (elo < 0):
                    lo, elo = mid, em
                else:
                    hi = mid
            phi = 0.5 * (lo + hi)
            if best is None or abs(phi - base) < abs(best - base):
                best = phi
        if best is None:
            return None
        return math.atan2(math.sin(best), math.cos(best))
