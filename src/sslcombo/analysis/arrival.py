"""Arrival-time models: how long a robot needs to reach each of many target points.

Three models, all vectorised with numpy over the targets (these are the reference
implementations; ``sslcombo.analysis._kernels`` holds the compiled versions the grid maps and
pass tests use, tested against these):

``paper``
    Nakanishi et al. (2006) Eqs. (1)-(2): constant acceleration ``a`` along the straight line to
    the target, starting with ``v``, the component of the velocity *towards the target*; the
    sideways component is ignored and there is no speed cap. ``L = v t + a t^2 / 2``, solved in
    the cancellation-free form ``t = 2L / (v + sqrt(v^2 + 2aL))`` for ``v >= 0`` and
    ``t = (sqrt(v^2 + 2aL) - v) / a`` for ``v < 0``.
``reachable-disc``
    Taki & Hasegawa (1999): a robot at ``p`` with velocity ``v`` and any acceleration of norm
    <= ``a`` can be at exactly the points of the disc centred at ``p + v t`` of radius
    ``a t^2 / 2`` at time ``t``. The arrival time is the first ``t >= 0`` with
    ``|x - p - v t| <= a t^2 / 2``, i.e. the first positive root of the quartic
    ``g(t) = a^2 t^4 / 4 - |v|^2 t^2 + 2 (d . v) t - |d|^2`` (``d = x - p``). When the robot
    moves towards ``x`` the feasible times can be two intervals ``[r1, r2] U [r3, inf)`` (it
    overshoots ``x`` and the disc needs time to grow back over it), so a bisection on
    ``[lower, upper]`` may land in the later one. We split ``g`` where it changes from concave
    to convex (``t_c = sqrt(2/3) |v| / a``): on ``[0, t_c]`` its maximum is at the middle root
    of the cubic ``g' = 0`` (closed form); if that maximum is >= 0 the first root is on the
    increasing concave part, otherwise it is the unique root of the convex part. Either way
    the root is bracketed where it is the only one, and a bracketed Newton iteration finds it.
``bang-bang``
    The time-optimal synchronised 2D bang-bang trajectory with a speed cap ``vmax``, speed-up
    limit ``acc`` and braking limit ``brake``, ending at rest on the target: exactly
    ``sslcombo.motion.bangbang.time_to_reach``, the maths of the trajectory generator that
    drives our robots.

Exactness and bounds (``a`` is ``acc`` for ``paper`` and ``reachable-disc``):

* ``paper <= reachable-disc``, always; equal when ``v`` is parallel to ``x - p`` (in particular
  when ``v = 0``, where both are ``sqrt(2L/a)``). Proof: ``|d - v t| >= L - v_r t`` (projection
  on the unit vector to the target), so a time at which the disc covers ``x`` has
  ``v_r t + a t^2/2 >= L``, i.e. ``t >= t_paper``.
* ``reachable-disc`` is exact for "first time the robot *can be* at ``x``" under a norm bound
  ``a`` on the acceleration and no speed cap; it passes through ``x`` and does not stop there.
* ``bang-bang`` is exact for our robots (it is their trajectory) and, because its acceleration
  vector never exceeds ``max(acc, brake)`` in norm and it also has to stop, it is bounded below
  by ``reachable-disc`` (and so ``paper``) computed with ``a = max(acc, brake)``.
  With ``a = acc < brake`` that is not a bound (braking faster than ``acc`` beats the disc).

SI units: m, m/s, m/s^2, s.
"""

from __future__ import annotations

from dataclasses import dataclass

import numpy as np

from ..errors import InputError

MODELS = ("paper", "reachable-disc", "bang-bang")


def check_model(model: str) -> str:
    """Return ``model`` if it is a known arrival-time model, else raise InputError listing them."""
    if model not in MODELS:
        raise InputError(f"unknown arrival-time model {model!r}; expected one of {list(MODELS)}")
    return model


def finite_vec2(name: str, value) -> np.ndarray:
    """``value`` as a read-only, finite (2,) float array, or InputError naming ``name``."""
    try:
        a = np.array(value, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a 2-vector [m], got {value!r}") from exc
    if a.shape != (2,):
        raise InputError(f"{name} must have shape (2,), got shape {a.shape} ({value!r})")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite, got {value!r}")
    a.setflags(write=False)
    return a


def positive_limit(name: str, value, allow_inf: bool = False) -> float:
    """``value`` as a float > 0 (and finite unless ``allow_inf``), or InputError naming ``name``."""
    try:
        f = float(value)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a number > 0, got {value!r}") from exc
    if np.isnan(f) or f <= 0 or (np.isinf(f) and not allow_inf):
        raise InputError(f"{name} must be {'> 0' if allow_inf else 'finite and > 0'}, got {value!r}")
    return f


@dataclass(frozen=True, slots=True)
class RobotMotion:
    """A robot as the arrival-time models see it. SI units.

    ``paper`` and ``reachable-disc`` use ``acc`` only; ``bang-bang`` uses all three limits.
    """

    pos: np.ndarray  #: [m] (2,) position
    vel: np.ndarray  #: [m/s] (2,) world-frame velocity
    acc: float  #: [m/s^2] speeding-up limit (> 0)
    brake: float | None = None  #: [m/s^2] braking limit (> 0); None: same as ``acc``
    vmax: float = float("inf")  #: [m/s] speed cap (> 0; inf: none, which ``bang-bang`` refuses)

    def __post_init__(self) -> None:
        object.__setattr__(self, "pos", finite_vec2("robot position", self.pos))
        object.__setattr__(self, "vel", finite_vec2("robot velocity", self.vel))
        object.__setattr__(self, "acc", positive_limit("robot acceleration", self.acc))
        brake = self.acc if self.brake is None else positive_limit("robot braking", self.brake)
        object.__setattr__(self, "brake", brake)
        object.__setattr__(self, "vmax", positive_limit("robot speed cap vmax", self.vmax, allow_inf=True))

    @classmethod
    def from_profile(cls, pos, vel, profile, speed_limit: float | None = None) -> "RobotMotion":
        """A robot with the limits of a ``RobotProfile`` (speed cap lowered to ``speed_limit``)."""
        p = profile.limited(speed_limit)
        return cls(pos, vel, p.acceleration, p.braking, p.max_speed)

    @classmethod
    def from_state(cls, robot, profile, speed_limit: float | None = None) -> "RobotMotion":
        """From a ``sslcombo.world.state.RobotState`` (pos, vel) and a ``RobotProfile``."""
        return cls.from_profile(robot.pos, robot.vel, profile, speed_limit)


def _targets(targets) -> np.ndarray:
    try:
        t = np.asarray(targets, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"targets must be an array of shape (N, 2) [m], got {targets!r}") from exc
    if t.ndim == 0 or t.shape[-1] != 2:
        raise InputError(f"targets must have shape (..., 2), got shape {t.shape}")
    if not np.all(np.isfinite(t)):
        raise InputError("targets must be finite; got NaN or infinite coordinates")
    return t


# -- paper --------------------------------------------------------------------------------------
def paper_time(d, v, a):
    """``paper`` model over offsets ``d = x - p`` (..., 2) [m], velocity ``v`` (2,), accel ``a``."""
    d = np.asarray(d, dtype=float)
    v = np.asarray(v, dtype=float)
    L2 = d[..., 0] ** 2 + d[..., 1] ** 2
    L = np.sqrt(L2)
    vd = d[..., 0] * v[..., 0] + d[..., 1] * v[..., 1]  # = v_r * L
    q = np.sqrt(vd * vd + 2.0 * a * L2 * L)  # = L * sqrt(v_r^2 + 2 a L)
    with np.errstate(divide="ignore", invalid="ignore"):
        t = np.where(vd >= 0, 2.0 * L2 / (vd + q), (q - vd) / (a * L))
        if np.any((q == 0) & (L2 > 0)):  # L^3 underflowed (L below ~1e-103 m): the same in units of L
            vr = vd / L
            qr = np.sqrt(vr * vr + 2.0 * a * L)
            t = np.where(q == 0, np.where(vr >= 0, 2.0 * L / (vr + qr), (qr - vr) / a), t)
    return np.where(L2 > 0, t, 0.0)


# -- reachable disc ----------------------------------------------------------------------------
_NEWTON_STEPS = 60


def _quartic(t, a2q, vv, dv, L2):
    """g(t) and g'(t) with a2q = a^2 / 4."""
    t2 = t * t
    g = a2q * t2 * t2 - vv * t2 + 2.0 * dv * t - L2
    gp = 4.0 * a2q * t2 * t - 2.0 * vv * t + 2.0 * dv
    return g, gp


def disc_bracket(d, v, a):
    """Bracket ``[lo, hi]`` [s] holding the first root of the reachable-disc quartic and no other.

    Returns ``(lo, hi, concave)`` arrays: ``g(lo) <= 0 <= g(hi)``, ``g`` is monotone on the
    bracket, and ``concave`` says it lies on the concave (increasing) part of ``g``, where Newton
    converges monotonically from ``lo``; elsewhere it does so from ``hi``.
    """
    d = np.asarray(d, dtype=float)
    v = np.asarray(v, dtype=float)
    L2 = d[..., 0] ** 2 + d[..., 1] ** 2
    L = np.sqrt(L2)
    vv = v[..., 0] ** 2 + v[..., 1] ** 2
    dv = d[..., 0] * v[..., 0] + d[..., 1] * v[..., 1]
    tp = paper_time(d, v, a)
    speed = np.sqrt(vv)
    t_hi = (speed + np.sqrt(vv + 2.0 * a * L)) / a  # |d - v t| <= L + |v| t <= a t^2 / 2
    t_c = np.sqrt(2.0 * vv / 3.0) / a  # g'' = 3 a^2 t^2 - 2 |v|^2 changes sign here
    with np.errstate(divide="ignore", invalid="ignore"):
        cphi = -(3.0 * np.sqrt(3.0) * a * dv) / (2.0 * np.sqrt(2.0) * vv * speed)
        phi = np.arccos(np.clip(cphi, -1.0, 1.0))
        t_m = np.where(cphi > -1.0, 2.0 * t_c * np.cos(phi / 3.0 - 2.0 * np.pi / 3.0), t_c)
    t_m = np.where(np.isfinite(t_m), np.clip(t_m, 0.0, t_c), 0.0)
    g_m, _ = _quartic(t_m, 0.25 * a * a, vv, dv, L2)
    concave = (dv > 0) & (g_m >= 0)
    lo = np.where(concave, tp, np.maximum(t_c, tp))
    hi = np.where(concave, np.maximum(t_m, tp), t_hi)
    return lo, hi, concave


def reachable_disc_time(d, v, a):
    """``reachable-disc`` model over offsets ``d`` (..., 2) [m], velocity ``v`` (2,), accel ``a``."""
    d = np.asarray(d, dtype=float)
    v = np.asarray(v, dtype=float)
    L2 = d[..., 0] ** 2 + d[..., 1] ** 2
    vv = v[..., 0] ** 2 + v[..., 1] ** 2
    dv = d[..., 0] * v[..., 0] + d[..., 1] * v[..., 1]
    lo, hi, concave = disc_bracket(d, v, a)
    a2q = 0.25 * a * a
    # bracketed Newton, started at the end of the bracket from which it converges monotonically
    t = np.where(concave, lo, hi)
    for _ in range(_NEWTON_STEPS):
        g, gp = _quartic(t, a2q, vv, dv, L2)
        lo = np.where(g <= 0, t, lo)
        hi = np.where(g >= 0, t, hi)
        with np.errstate(divide="ignore", invalid="ignore"):
            tn = t - g / gp
        bad = ~((tn >= lo) & (tn <= hi))
        tn = np.where(bad, 0.5 * (lo + hi), tn)
        if np.all(np.abs(tn - t) <= 1e-15 + 1e-13 * np.abs(tn)):
            t = tn
            break
        t = tn
    return np.where(L2 > 0, t, 0.0)


# -- public functions ------------------------------------------------------------------------
def arrival_time_paper(pos, vel, acc, targets) -> np.ndarray:
    """``paper`` arrival time [s] from ``pos`` [m] with ``vel`` [m/s] and accel ``acc`` [m/s^2]."""
    pos, vel = finite_vec2("pos", pos), finite_vec2("vel", vel)
    return paper_time(_targets(targets) - pos, vel, positive_limit("acc", acc))


def arrival_time_reachable_disc(pos, vel, acc, targets) -> np.ndarray:
    """``reachable-disc`` arrival time [s]: first t with |x - pos - vel t| <= acc t^2 / 2."""
    pos, vel = finite_vec2("pos", pos), finite_vec2("vel", vel)
    return reachable_disc_time(_targets(targets) - pos, vel, positive_limit("acc", acc))


def arrival_time_bangbang(pos, vel, targets, vmax, acc, brake) -> np.ndarray:
    """``bang-bang`` arrival time [s] (at rest on the target): ``motion.bangbang.time_to_reach``."""
    from ..motion.bangbang import time_to_reach

    return time_to_reach(finite_vec2("pos", pos), finite_vec2("vel", vel), _targets(targets), positive_limit("vmax", vmax),
                         positive_limit("acc", acc), positive_limit("brake", brake))


def arrival_times(robot: RobotMotion, targets, model: str = "paper") -> np.ndarray:
    """Arrival time [s] of ``robot`` at each target (..., 2) [m] under ``model``."""
    check_model(model)
    if model == "paper":
        return arrival_time_paper(robot.pos, robot.vel, robot.acc, targets)
    if model == "reachable-disc":
        return arrival_time_reachable_disc(robot.pos, robot.vel, robot.acc, targets)
    if not np.isfinite(robot.vmax):
        raise InputError("the bang-bang model needs a finite speed cap vmax, got inf")
    return arrival_time_bangbang(robot.pos, robot.vel, targets, robot.vmax, robot.acc, robot.brake)
