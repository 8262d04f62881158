"""Time-optimal bang-bang trajectories: the 1D profile and the synchronised 2D trajectory.

**1D.** From position ``p0`` and any velocity ``v0`` to a target at rest, with a speed cap
``vmax``, a limit ``acc`` on speeding up and a limit ``brake`` on slowing down, the
time-optimal motion is a sequence of at most four constant-acceleration segments:

1. *stop* (only if the robot moves away from the target, or is too fast to stop before it):
   brake to rest, ``|v0| / brake``;
2. *speed change*: accelerate towards the target (``acc``) up to the peak speed, or, when
   faster than ``vmax``, brake down to ``vmax``;
3. *cruise* at ``vmax`` (only if the peak speed would exceed the cap);
4. *brake* to rest at the target.

**2D** (the scheme of TIGERs' ``BangBangTrajectory2D`` and RoboTeam): each axis gets its own 1D
profile with the limits split by an angle ``alpha`` -- ``vmax cos(alpha)``, ``acc cos(alpha)``,
``brake cos(alpha)`` on x and the ``sin(alpha)`` share on y -- so the speed and acceleration
norms never exceed the limits. ``alpha`` is the split with the shortest duration
``max(t_x, t_y)``: normally where both axes take the same time, but an axis' time is not
monotonic in its share (over its scaled cap it brakes more gently with a smaller share), so
``t_x = t_y`` can have three crossings, and the fastest split can even be where one axis brakes
exactly onto its target while the other is done earlier. The search that handles this, and the
many-target kernel behind ``time_to_reach``, are in ``sslcombo.motion._kernels``; the same
scalar code serves ``Trajectory2D.plan`` (one target, for tracking control), so
``time_to_reach(...) == Trajectory2D.plan(...).duration`` exactly.

SI units throughout: m, m/s, m/s^2, s.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..errors import InputError
from . import _kernels
from ._kernels import ALPHA_ITERATIONS, W_RANGE  # noqa: F401  (public constants of the search)


# -- input checks ----------------------------------------------------------------------------
def _limits(vmax, acc, brake):
    if all(type(v) in (float, int) and math.isfinite(v) and v > 0 for v in (vmax, acc, brake)):
        return float(vmax), float(acc), float(brake)  # the common case, without numpy's overhead
    out = []
    for name, v in (("vmax", vmax), ("acc", acc), ("brake", brake)):
        a = np.asarray(v, dtype=float)
        if not np.all(np.isfinite(a)) or not np.all(a > 0):
            raise InputError(f"bang-bang {name} must be finite and > 0, got {v!r}")
        out.append(a)
    return out


def _vec2(name, v):
    if type(v) is np.ndarray and v.shape == (2,) and v.dtype == np.float64:  # the common case, checked cheaply
        if math.isfinite(v[0]) and math.isfinite(v[1]):
            return v
        raise InputError(f"{name} must be finite, got {v!r}")
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be an array of shape (..., 2), got {v!r}") from exc
    if a.ndim == 0 or a.shape[-1] != 2:
        raise InputError(f"{name} must have shape (..., 2), got shape {a.shape}")
    if not np.all(np.isfinite(a)):
        raise InputError(f"{name} must be finite, got {v!r}")
    return a


def _scalar(name, v):
    if type(v) is float and math.isfinite(v):
        return v
    a = np.asarray(v, dtype=float)
    if a.ndim != 0 or not np.isfinite(a):
        raise InputError(f"{name} must be a finite number, got {v!r}")
    return float(a)


def _flat(*arrays):
    """Broadcast, flatten to contiguous float arrays; returns (shape, flats)."""
    b = np.broadcast_arrays(*[np.asarray(a, dtype=float) for a in arrays])
    shape = b[0].shape
    return shape, [np.array(x, dtype=float, order="C").reshape(-1) for x in b]


def time_1d(s, v0, vmax, acc, brake):
    """Minimum time [s] to cover signed distance ``s`` [m] from velocity ``v0`` [m/s], ending at rest.

    Vectorised: all arguments broadcast. ``vmax`` [m/s], ``acc`` and ``brake`` [m/s^2] > 0.
    """
    vmax, acc, brake = _limits(vmax, acc, brake)
    s = np.asarray(s, dtype=float)
    v0 = np.asarray(v0, dtype=float)
    if not (np.all(np.isfinite(s)) and np.all(np.isfinite(v0))):
        raise InputError(f"time_1d distance and velocity must be finite, got s={s!r}, v0={v0!r}")
    shape, flats = _flat(s, v0, vmax, acc, brake)
    out = np.empty(flats[0].size)
    _kernels.time_1d_flat(*flats, out)
    return out.reshape(shape) if shape else float(out[0])


def time_to_reach(p0, v0, targets, vmax, acc, brake) -> np.ndarray:
    """Arrival time [s] of the fastest synchronised 2D bang-bang trajectory at each target (at rest).

    ``p0`` [m] and ``v0`` [m/s] have shape (2,) (or (..., 2) to broadcast over robots),
    ``targets`` [m] shape (N, 2) (or any (..., 2)); the result has the broadcast leading shape,
    (N,) in the basic case. ``vmax`` [m/s], ``acc`` and ``brake`` [m/s^2] are > 0 scalars or
    arrays broadcasting against that shape. It equals ``Trajectory2D.plan(...).duration``
    exactly. Robots x targets (the robots' arrays ending in as many 1-axes as the targets have
    leading axes, e.g. ``p0`` (K, 1, 2) with ``targets`` (N, 2)) run the compiled kernel over
    the two axes without broadcasting anything; other shapes are broadcast and flattened.
    """
    vmax, acc, brake = _limits(vmax, acc, brake)
    p0 = _vec2("time_to_reach p0", p0)
    v0 = _vec2("time_to_reach v0", v0)
    targets = _vec2("time_to_reach targets", targets)
    if p0.ndim == 1 and v0.ndim == 1 and type(vmax) is float:  # one robot (the common call)
        T = np.ascontiguousarray(targets.reshape(-1, 2))
        out = np.empty(T.shape[0])
        _kernels.times_robot(float(p0[0]), float(p0[1]), float(v0[0]), float(v0[1]), vmax, acc, brake, T, out)
        return out.reshape(targets.shape[:-1])
    lead_r = np.broadcast_shapes(p0.shape[:-1], v0.shape[:-1], np.shape(vmax), np.shape(acc), np.shape(brake))
    lead_t = targets.shape[:-1]
    out_shape = np.broadcast_shapes(lead_r, lead_t)
    nt = len(lead_t)
    lr = (1,) * (nt - len(lead_r)) + lead_r
    robots, tail = lr[:len(lr) - nt], lr[len(lr) - nt:]
    if all(k == 1 for k in tail):  # robots x targets
        n_r = math.prod(robots)
        P = np.ascontiguousarray(np.broadcast_to(p0, lr + (2,)).reshape(n_r, 2))
        V = np.ascontiguousarray(np.broadcast_to(v0, lr + (2,)).reshape(n_r, 2))
        lim = [np.ascontiguousarray(np.broadcast_to(np.asarray(x, dtype=float), lr).reshape(n_r)) for x in (vmax, acc, brake)]
        T = np.ascontiguousarray(targets.reshape(-1, 2))
        out = np.empty((n_r, T.shape[0]))
        _kernels.times_outer(P, V, *lim, T, out)
        return out.reshape(out_shape)
    d = targets - p0
    shape, flats = _flat(d[..., 0], d[..., 1], v0[..., 0], v0[..., 1], vmax, acc, brake)
    out = np.empty(flats[0].size)
    _kernels.times_flat(*flats, out)
    return out.reshape(shape)


def time_to_reach_below(p0, v0, targets, limits, vmax: float, acc: float, brake: float, slack: float = 1e-6) -> np.ndarray:
    """``time_to_reach`` of one robot, skipping the targets it provably reaches later than ``limits``.

    ``p0``, ``v0`` (2,); ``targets`` (N, 2); ``limits`` [s] (N,) (``inf`` for none). out[i] is
    ``time_to_reach(...)[i]`` bit for bit, or ``inf`` where a lower bound of that time, taken
    from any split the search's lockstep part evaluates and shrunk by ``1 - slack`` (which must
    cover the bound's rounding, ~1e-8 relative at worst), is above limits[i]: a caller that only
    wants times not above its limits (a branch-and-bound) skips most of the search there.
    """
    vmax, acc, brake = (float(x) for x in _limits(vmax, acc, brake))
    p0 = _vec2("time_to_reach_below p0", p0)
    v0 = _vec2("time_to_reach_below v0", v0)
    T = np.ascontiguousarray(_vec2("time_to_reach_below targets", targets).reshape(-1, 2))
    if p0.shape != (2,) or v0.shape != (2,):
        raise InputError(f"time_to_reach_below takes one robot, (2,) p0 and v0, got {p0.shape}, {v0.shape}")
    lim = np.ascontiguousarray(limits, dtype=float).reshape(-1)
    if lim.size != T.shape[0] or np.isnan(lim).any():
        raise InputError(f"time_to_reach_below limits must be {T.shape[0]} numbers (not NaN), got shape {np.shape(limits)}")
    slack = _scalar("time_to_reach_below slack", slack)
    if not 0.0 <= slack < 1.0:
        raise InputError(f"time_to_reach_below slack must be in [0, 1), got {slack!r}")
    out = np.empty(T.shape[0])
    _kernels.times_robot_below(float(p0[0]), float(p0[1]), float(v0[0]), float(v0[1]), vmax, acc, brake, T, lim, slack,
                               out)
    return out


def _pvt(p0, v0, p1):
    p0 = _vec2("p0", p0)
    v0 = _vec2("v0", v0)
    p1 = _vec2("p1", p1)
    if p0.shape != (2,) or v0.shape != (2,) or p1.shape != (2,):
        raise InputError(f"expected (2,) vectors, got {p0.shape}, {v0.shape}, {p1.shape}")
    return float(p1[0] - p0[0]), float(p1[1] - p0[1]), float(v0[0]), float(v0[1]), p0


def state_after(p0, v0, p1, vmax: float, acc: float, brake: float, t: float):
    """Position [m] and velocity [m/s] ((2,) each) ``t`` [s] into the trajectory to ``p1``.

    The same as ``Trajectory2D.plan(...).state_at(t)``, without building the trajectory (the
    tracking controller calls this every cycle).
    """
    vmax_, acc_, brake_ = (float(x) for x in _limits(vmax, acc, brake))
    dx, dy, vx, vy, p0 = _pvt(p0, v0, p1)
    px, py, vx1, vy1 = _kernels.state_2d(dx, dy, vx, vy, vmax_, acc_, brake_, _scalar("t", t))
    return np.array([p0[0] + px, p0[1] + py]), np.array([vx1, vy1])


def sample_positions(p0, v0, p1, vmax: float, acc: float, brake: float, ts) -> np.ndarray:
    """Positions [m] (K, 2) of the trajectory to ``p1`` at the times ``ts`` [s] (K,)."""
    vmax_, acc_, brake_ = (float(x) for x in _limits(vmax, acc, brake))
    dx, dy, vx, vy, p0 = _pvt(p0, v0, p1)
    ts = np.array(ts, dtype=float, order="C").reshape(-1)
    out = np.empty((ts.size, 2))
    _kernels.path_2d(dx, dy, vx, vy, vmax_, acc_, brake_, ts, out)
    return out + p0


def vmax_for_duration(p0, v0, p1, vmax: float, acc: float, brake: float, duration: float) -> float:
    """The speed cap [m/s] (<= ``vmax``) with which the trajectory to ``p1`` takes ``duration`` [s].

    ``vmax`` itself when even that is too slow; at least ``vmax / 1000``. Used to arrive at a
    given time rather than as soon as possible.
    """
    vmax_, acc_, brake_ = (float(x) for x in _limits(vmax, acc, brake))
    dx, dy, vx, vy, _ = _pvt(p0, v0, p1)
    return float(_kernels.vmax_for_duration(dx, dy, vx, vy, vmax_, acc_, brake_, _scalar("duration", duration)))


# -- trajectories ------------------------------------------------------------------------------
@dataclass(frozen=True, slots=True)
class Trajectory1D:
    """A piecewise-constant-acceleration 1D motion (at most four segments), at rest at the end."""

    p0: float  #: [m] start position
    v0: float  #: [m/s] start velocity
    durations: tuple[float, ...]  #: [s] segment durations
    accelerations: tuple[float, ...]  #: [m/s^2] segment accelerations

    @classmethod
    def plan(cls, p0: float, v0: float, p1: float, vmax: float, acc: float, brake: float) -> "Trajectory1D":
        """The time-optimal profile from (p0 [m], v0 [m/s]) to p1 [m] at rest."""
        vmax_, acc_, brake_ = (float(x) for x in _limits(vmax, acc, brake))
        p0 = _scalar("Trajectory1D p0", p0)
        v0 = _scalar("Trajectory1D v0", v0)
        p1 = _scalar("Trajectory1D p1", p1)
        t0, t1, t2, t3, a0, a1, a3 = _kernels.profile_1d(p1 - p0, v0, vmax_, acc_, brake_)
        return cls(p0, v0, (t0, t1, t2, t3), (a0, a1, 0.0, a3))

    @property
    def duration(self) -> float:
        """[s]"""
        return float(sum(self.durations))

    def state_at(self, t):
        """Position [m] and velocity [m/s] at time ``t`` [s] (scalar or array; clamped to [0, end])."""
        t = np.asarray(t, dtype=float)
        pos = np.full(t.shape, self.p0)
        vel = np.full(t.shape, self.v0)
        start = 0.0
        for dur, a in zip(self.durations, self.accelerations):
            tau = np.clip(t - start, 0.0, dur)
            pos = pos + vel * tau + 0.5 * a * tau * tau
            vel = vel + a * tau
            start += dur
        return pos, vel

    def state_at_one(self, t: float) -> tuple[float, float]:
        """``state_at`` of one time ``t`` [s], as floats: the same operations on floats, bit for bit."""
        t = float(t)
        pos, vel, start = float(self.p0), float(self.v0), 0.0
        for dur, a in zip(self.durations, self.accelerations):
            tau = min(max(t - start, 0.0), dur)
            pos = pos + vel * tau + 0.5 * a * tau * tau
            vel = vel + a * tau
            start += dur
        return pos, vel

    def acceleration_at(self, t):
        """Acceleration [m/s^2] commanded at time ``t`` [s] (0 after the end)."""
        t = np.asarray(t, dtype=float)
        out = np.zeros(t.shape)
        start = 0.0
        for dur, a in zip(self.durations, self.accelerations):
            out = np.where((t >= start) & (t < start + dur), a, out)
            start += dur
        return out


@dataclass(frozen=True, slots=True)
class Trajectory2D:
    """Two 1D profiles (x and y) with the limits split by ``alpha``, the fastest such split.

    Normally both axes finish together; when the fastest split is one where an axis brakes
    exactly onto its target (see the module docstring) the other axis finishes earlier.
    """

    x: Trajectory1D
    y: Trajectory1D
    alpha: float  #: [rad] split angle: x gets cos(alpha) of the limits, y sin(alpha)
    target: np.ndarray  #: [m] (2,) end point

    @classmethod
    def plan(cls, p0, v0, p1, vmax: float, acc: float, brake: float) -> "Trajectory2D":
        """The fastest split trajectory from (p0 [m], v0 [m/s]) to p1 [m] at rest."""
        vmax_, acc_, brake_ = (float(x) for x in _limits(vmax, acc, brake))
        p0 = _vec2("Trajectory2D p0", p0)
        v0 = _vec2("Trajectory2D v0", v0)
        p1 = _vec2("Trajectory2D p1", p1)
        if p0.shape != (2,) or v0.shape != (2,) or p1.shape != (2,):
            raise InputError(f"Trajectory2D.plan takes (2,) vectors, got {p0.shape}, {v0.shape}, {p1.shape}")
        d = p1 - p0
        tau, px, py = _kernels.plan_2d(float(d[0]), float(d[1]), float(v0[0]), float(v0[1]), vmax_, acc_, brake_)
        tx = Trajectory1D(float(p0[0]), float(v0[0]), px[:4], (px[4], px[5], 0.0, px[6]))
        ty = Trajectory1D(float(p0[1]), float(v0[1]), py[:4], (py[4], py[5], 0.0, py[6]))
        alpha = math.atan(tau)
        return cls(tx, ty, alpha, p1.copy())

    @property
    def duration(self) -> float:
        """[s] time until both axes are at rest at the target."""
        return max(self.x.duration, self.y.duration)

    def state_at(self, t):
        """Position [m] and velocity [m/s], each (..., 2), at time(s) ``t`` [s]."""
        px, vx = self.x.state_at(t)
        py, vy = self.y.state_at(t)
        return np.stack([px, py], axis=-1), np.stack([vx, vy], axis=-1)

    def acceleration_at(self, t):
        """Acceleration [m/s^2] (..., 2) commanded at time(s) ``t`` [s]."""
        return np.stack([self.x.acceleration_at(t), self.y.acceleration_at(t)], axis=-1)

    def sample(self, n: int = 20) -> np.ndarray:
        """``n`` positions [m] (n, 2) evenly spaced in time, for drawing the path."""
        pos, _ = self.state_at(np.linspace(0.0, self.duration, max(int(n), 2)))
        return pos


# the scalar kernels the tracking controller calls every cycle (signatures kept from before the
# kernels moved to ``_kernels``): (s, v0, vmax, acc, brake, t), (dx, dy, vx, vy, vmax, acc,
# brake, t) and (dx, dy, vx, vy, vmax, acc, brake, duration)
_state_1d_s = _kernels.state_1d
_state_2d_s = _kernels.state_2d
_vmax_for_duration_s = _kernels.vmax_for_duration
