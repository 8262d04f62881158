"""Whether MuJoCo's state is still sound: its warnings, a finite state, the ball on the floor.

MuJoCo resets an unstable or non-finite state and only counts a warning; ``Health.check`` turns
a new warning, a non-finite state or a ball that left the floor into a ``SimulationError``.
"""

from __future__ import annotations

import math

import mujoco

from ..errors import SslComboError

WARNINGS = (("bad acceleration", mujoco.mjtWarning.mjWARN_BADQACC),
            ("bad position", mujoco.mjtWarning.mjWARN_BADQPOS),
            ("bad velocity", mujoco.mjtWarning.mjWARN_BADQVEL),
            ("contact buffer full", mujoco.mjtWarning.mjWARN_CONTACTFULL),
            ("constraint buffer full", mujoco.mjtWarning.mjWARN_CNSTRFULL))

_BADQACC, _BADQPOS, _BADQVEL = (int(mujoco.mjtWarning.mjWARN_BADQACC), int(mujoco.mjtWarning.mjWARN_BADQPOS),
                                int(mujoco.mjtWarning.mjWARN_BADQVEL))


class SimulationError(SslComboError, RuntimeError):
    """MuJoCo became unstable or the state stopped being finite."""


class Health:
    """Watches one ``mujoco.MjData``."""

    def __init__(self, data: mujoco.MjData) -> None:
        self.data = data
        self._qpos = data.qpos  # a view: reading it through ``data`` makes a new array every time
        self._counts = self._numbers()
        # a view of the warning counters: reading them as attributes of the bindings' warning
        # structs costs a microsecond each, this once per control step
        self._wn = data.warning.number
        self._sum = self._bad_sum()

    def _bad_sum(self) -> int:
        w = self._wn
        return int(w[_BADQACC] + w[_BADQPOS] + w[_BADQVEL])

    def _numbers(self) -> tuple[int, ...]:
        w = self.data.warning
        return tuple(int(w[k].number) for _, k in WARNINGS)

    def check(self, t: float) -> None:
        """Raise SimulationError if MuJoCo warned since the last check or the ball left the floor (at ``t`` [s])."""
        z = self._qpos[2]
        w = self._wn
        total = w[_BADQACC] + w[_BADQPOS] + w[_BADQVEL]
        if total == self._sum and 0.0 <= z <= 1.0:
            return
        total = int(total)
        w = self._numbers()
        what = [name for (name, _), a, b in zip(WARNINGS, w, self._counts) if a != b]
        self._counts = w
        self._sum = total
        if what:
            raise SimulationError(f"MuJoCo reported {', '.join(what)} at t={t:.3f} s; the simulation "
                                  f"is unstable (check physics_dt and contact settings)")
        d = self.data
        if not math.isfinite(float(d.qpos.sum() + d.qvel.sum())):
            raise SimulationError(f"the state stopped being finite at t={t:.3f} s")
        raise SimulationError(f"the ball left the floor (height {z:.3f} m) at t={t:.3f} s")
