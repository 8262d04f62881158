"""Dominant-region maps: which robot, and which team, reaches each cell of the field first.

``dominant_region_map`` evaluates an arrival-time model (``sslcombo.analysis.arrival``) for every
robot at every cell centre of a regular grid and keeps, per cell, the earliest robot of each
team -- exactly the generalisation of Nakanishi et al. (2006) sec. 4.2: take every teammate and
every opponent into account and keep the minimum time. Per cell it gives the winning robot and
team, the winner's arrival time and the margin to the other team's best.

Conventions (documented in docs/dominant-region.md):

* ``margin = t_theirs - t_ours`` [s], signed: > 0 where our team is first. Its absolute value is
  the winner's lead over the other team's best robot.
* A tie (equal times) goes to the opponents: ``ours`` is True only where we are strictly first.
* One empty team is allowed: with no opponents every cell is ours and ``margin`` is ``+inf``
  (``-inf`` with no teammates). Both teams empty is an error.
* Cells are the centres of an ``nx x ny`` grid covering the area exactly; ``nx = round(width /
  resolution)``, so the actual spacing (``cell``) is within half a cell of ``resolution``.

Two backends compute the same map: ``numba`` (compiled row kernels, ``_kernels.grid_map``) and
``numpy`` (the straightforward array version, kept as the reference and benchmark baseline).
``bang-bang`` times always come from ``sslcombo.motion.bangbang.time_to_reach`` (the maths of the
trajectory generator, compiled there), one robot at a time over all cells; only the team minima
are merged here.
"""

from __future__ import annotations

import functools
import os
from dataclasses import dataclass
from typing import Sequence

import numpy as np

from ..errors import InputError
from ..geometry.field import Field
from . import _kernels
from .arrival import RobotMotion, arrival_times, check_model

#: relative slack of the bang-bang branch-and-bound's skip test (float32 rounding and the bound's own)
BOUND_SLACK = 1e-6
#: cells per chunk of the bang-bang branch-and-bound
BANGBANG_CHUNK = 1 << 16
#: extra float64 arrays per cell the numpy backend keeps alive at its peak (for the memory check)
_NUMPY_TEMPS = 16


@dataclass(frozen=True, slots=True)
class DominantRegionMap:
    """The dominant region on a grid. Arrays are (ny, nx), row j at ``ys[j]``, column i at ``xs[i]``."""

    xs: np.ndarray  #: [m] (nx,) cell-centre x coordinates, increasing
    ys: np.ndarray  #: [m] (ny,) cell-centre y coordinates, increasing
    time: np.ndarray  #: [s] arrival time of the first robot (of either team)
    margin: np.ndarray  #: [s] t_theirs_best - t_ours_best (> 0: ours first; +-inf if a team is empty)
    winner: np.ndarray  #: int16 index of the first robot within its team's list
    ours: np.ndarray  #: bool, True where our team is strictly first
    model: str  #: arrival-time model used
    cell: tuple[float, float]  #: [m] actual cell size (dx, dy)
    n_ours: int  #: number of teammates
    n_theirs: int  #: number of opponents

    @property
    def shape(self) -> tuple[int, int]:
        """(ny, nx)"""
        return self.time.shape

    @property
    def extent(self) -> tuple[float, float, float, float]:
        """[m] (xmin, xmax, ymin, ymax) of the cell edges, for ``matplotlib.imshow``."""
        hx, hy = self.cell
        return (float(self.xs[0] - hx / 2), float(self.xs[-1] + hx / 2),
                float(self.ys[0] - hy / 2), float(self.ys[-1] + hy / 2))

    def our_share(self) -> float:
        """Fraction [1] of the cells our team reaches first."""
        return float(np.mean(self.ours))

    def cell_index(self, points) -> tuple[np.ndarray, np.ndarray]:
        """(row, column) of the cell holding each point (..., 2) [m]; points outside raise."""
        p = np.asarray(points, dtype=float)
        if p.ndim == 0 or p.shape[-1] != 2 or not np.all(np.isfinite(p)):
            raise InputError(f"points must be finite with shape (..., 2), got {points!r}")
        x0, x1, y0, y1 = self.extent
        hx, hy = self.cell
        inside = (p[..., 0] >= x0) & (p[..., 0] <= x1) & (p[..., 1] >= y0) & (p[..., 1] <= y1)
        if not np.all(inside):
            raise InputError(f"points {p[~inside].tolist()} are outside the map {self.extent}")
        col = np.clip(((p[..., 0] - x0) / hx).astype(int), 0, self.xs.size - 1)
        row = np.clip(((p[..., 1] - y0) / hy).astype(int), 0, self.ys.size - 1)
        return row, col

    def margin_at(self, points) -> np.ndarray:
        """[s] ``margin`` of the cell holding each point (nearest-cell lookup)."""
        row, col = self.cell_index(points)
        return self.margin[row, col]


def grid_axes(bounds: tuple[float, float, float, float], resolution: float):
    """Cell centres ``xs``, ``ys`` and cell size covering ``bounds`` (xmin, xmax, ymin, ymax) [m]."""
    try:
        r = float(resolution)
    except (TypeError, ValueError) as exc:
        raise InputError(f"resolution must be a number of metres > 0, got {resolution!r}") from exc
    if not np.isfinite(r) or r <= 0:
        raise InputError(f"resolution must be a finite number of metres > 0, got {resolution!r}")
    x0, x1, y0, y1 = (float(b) for b in bounds)
    if not (np.isfinite([x0, x1, y0, y1]).all() and x1 > x0 and y1 > y0):
        raise InputError(f"bounds must be finite (xmin, xmax, ymin, ymax) with xmin < xmax, ymin < ymax, "
                         f"got {bounds!r}")
    nx = max(1, int(round((x1 - x0) / r)))
    ny = max(1, int(round((y1 - y0) / r)))
    hx = (x1 - x0) / nx
    hy = (y1 - y0) / ny
    xs = x0 + hx * (np.arange(nx) + 0.5)
    ys = y0 + hy * (np.arange(ny) + 0.5)
    return xs, ys, (hx, hy)


def field_bounds(field: Field, area: str = "field") -> tuple[float, float, float, float]:
    """[m] (xmin, xmax, ymin, ymax) of the playing area (``field``) or of the walls (``walls``)."""
    if area == "field":
        m = 0.0
    elif area == "walls":
        m = field.boundary
    else:
        raise InputError(f"area must be 'field' or 'walls', got {area!r}")
    return (-field.half_length - m, field.half_length + m, -field.half_width - m, field.half_width + m)


def _available_memory() -> int:
    try:
        return int(os.sysconf("SC_AVPHYS_PAGES") * os.sysconf("SC_PAGE_SIZE"))
    except (ValueError, OSError, AttributeError):
        return 2 << 30


def map_bytes(n_cells: int, dtype, backend: str, model: str = "paper") -> int:
    """Bytes the map of ``n_cells`` cells needs at its peak (result plus the backend's work arrays).

    The result holds time and margin in the float type, winner as int16 and ours as bool.
    """
    item = np.dtype(dtype).itemsize
    result = n_cells * (2 * item + 2 + 1)
    if backend == "numpy":
        result += n_cells * 8 * _NUMPY_TEMPS
    elif model == "bang-bang":  # cell points, one robot's times, two team minima
        result += n_cells * (16 + 8 + item + 2 * (item + 2))
    return result


def robot_arrays(robots: Sequence[RobotMotion], dtype, model: str):
    """Stack robots into the kernels' arrays: P, V (K, 2), acc, brake, vmax (K,)."""
    for i, r in enumerate(robots):
        if not isinstance(r, RobotMotion):
            raise InputError(f"robot {i} must be a RobotMotion, got {type(r).__name__}")
        if model == "bang-bang" and not np.isfinite(r.vmax):
            raise InputError(f"robot {i}: the bang-bang model needs a finite speed cap vmax, got inf")
    k = len(robots)
    P = np.array([r.pos for r in robots], dtype=dtype).reshape(k, 2)
    V = np.array([r.vel for r in robots], dtype=dtype).reshape(k, 2)
    A = np.array([r.acc for r in robots], dtype=dtype)
    B = np.array([r.brake for r in robots], dtype=dtype)
    VM = np.array([r.vmax if np.isfinite(r.vmax) else np.finfo(dtype).max for r in robots], dtype=dtype)
    if not (np.isfinite(P).all() and np.isfinite(V).all() and np.isfinite(A).all() and np.isfinite(B).all()):
        raise InputError(f"robot positions, velocities or limits overflow {np.dtype(dtype).name}")
    return P, V, A, B, VM


def kernel_constants(dtype) -> np.ndarray:
    """The kernels' constants array in ``dtype`` (cached, read-only)."""
    return _constants(np.dtype(dtype).name)


@functools.lru_cache(maxsize=4)
def _constants(dtype_name: str) -> np.ndarray:
    C = _kernels.consts(dtype_name)
    C.setflags(write=False)
    return C


def dominant_region_map(field: Field | None, ours: Sequence[RobotMotion], theirs: Sequence[RobotMotion],
                        resolution: float = 0.05, model: str = "paper", *, dtype=np.float64,
                        area: str = "field", bounds: tuple[float, float, float, float] | None = None,
                        backend: str = "numba", max_bytes: int | None = None) -> DominantRegionMap:
    """The dominant region of ``ours`` against ``theirs`` on a grid of ``resolution`` [m].

    ``field``: the grid covers its playing area (``area="field"``) or the area inside the walls
    (``area="walls"``); or give ``bounds`` = (xmin, xmax, ymin, ymax) [m] explicitly (then
    ``field`` may be None). ``model``: "paper", "reachable-disc" or "bang-bang". ``dtype``:
    float32 or float64 for the kernels and the result. ``backend``: "numba" or "numpy" (the
    reference). ``max_bytes``: refuse grids needing more memory (default: half the available
    memory); raises InputError naming the resolution and the memory it would need.
    """
    check_model(model)
    if backend not in ("numba", "numpy"):
        raise InputError(f"backend must be 'numba' or 'numpy', got {backend!r}")
    dt = np.dtype(dtype)
    if dt not in (np.dtype(np.float32), np.dtype(np.float64)):
        raise InputError(f"dtype must be float32 or float64, got {dt.name}")
    ours, theirs = list(ours), list(theirs)
    if not ours and not theirs:
        raise InputError("dominant_region_map needs at least one robot; both teams are empty")
    if len(ours) > 32767 or len(theirs) > 32767:
        raise InputError(f"at most 32767 robots per team, got {len(ours)} and {len(theirs)}")
    if bounds is None:
        if not isinstance(field, Field):
            raise InputError(f"field must be a Field (or give bounds), got {field!r}")
        bounds = field_bounds(field, area)
    xs, ys, cell = grid_axes(bounds, resolution)
    n_cells = xs.size * ys.size
    need = map_bytes(n_cells, dt, backend, model)
    limit = _available_memory() // 2 if max_bytes is None else int(max_bytes)
    if need > limit:
        raise InputError(
            f"resolution {resolution!r} m gives a {xs.size} x {ys.size} grid ({n_cells} cells) needing about "
            f"{need / 1e9:.2f} GB with the {backend} backend in {dt.name}; the limit is {limit / 1e9:.2f} GB "
            f"(max_bytes). Use a coarser resolution or a smaller area.")
    robots = ours + theirs
    is_ours = np.array([True] * len(ours) + [False] * len(theirs))
    local = np.array(list(range(len(ours))) + list(range(len(theirs))), dtype=np.int16)
    if backend == "numba" and model == "bang-bang":
        robot_arrays(robots, dt, model)  # validates (types, finite speed caps)
        time, margin, winner, win_ours = _bangbang_map(xs, ys, ours, theirs, dt)
    elif backend == "numba":
        P, V, A, B, VM = robot_arrays(robots, dt, model)
        time = np.empty((ys.size, xs.size), dtype=dt)
        margin = np.empty_like(time)
        winner = np.empty(time.shape, dtype=np.int16)
        win_ours = np.empty(time.shape, dtype=np.bool_)
        _kernels.grid_map(_kernels.MODEL_CODES[model], xs.astype(dt), ys.astype(dt), P, V, A, is_ours, local,
                          kernel_constants(dt), time, margin, winner, win_ours)
    else:
        time, margin, winner, win_ours = _numpy_map(xs, ys, ours, theirs, model, dt)
    return DominantRegionMap(xs=xs, ys=ys, time=time, margin=margin, winner=winner, ours=win_ours,
                             model=model, cell=cell, n_ours=len(ours), n_theirs=len(theirs))


def _bangbang_map(xs, ys, ours, theirs, dt):
    """bang-bang: each team's minimum by branch-and-bound over its robots, times from ``motion.bangbang``.

    Per team, every robot gets a cheap lower bound of its time at every cell
    (``_kernels.bangbang_lower``); each cell first takes the exact time of the robot with the
    smallest bound, then every other robot whose bound could still beat (or tie) the best so far
    (``time_to_reach_below``, which also stops a target's search once its own bound is above).
    Times are exact (``time_to_reach`` gives each target the same bits whichever others it is
    computed with), a skipped robot is strictly slower, and ties go to the earlier robot of the
    list, so the map is bit for bit the one of evaluating every robot at every cell. The cells
    are done in chunks of ``BANGBANG_CHUNK`` (the bounds of a chunk stay in cache).
    """
    gx, gy = np.meshgrid(xs, ys)
    X, Y = gx.ravel(), gy.ravel()
    n = X.size
    best = []
    for team in (ours, theirs):
        b = np.full(n, np.inf, dtype=dt)
        idx = np.full(n, -1, dtype=np.int16)
        if team:
            arrays = robot_arrays(team, np.float64, "bang-bang")
            for c0 in range(0, n, BANGBANG_CHUNK):
                c1 = min(n, c0 + BANGBANG_CHUNK)
                _bangbang_team(team, arrays, X[c0:c1], Y[c0:c1], b[c0:c1], idx[c0:c1], dt)
        best.append((b, idx))
    return _finish(best, (ys.size, xs.size), dt)


def _bangbang_team(team, arrays, X, Y, b, idx, dt):
    """One team's minimum ``b`` and its robot ``idx`` over the points (X, Y), in place (see ``_bangbang_map``)."""
    from ..motion.bangbang import time_to_reach, time_to_reach_below

    P, V, A, B, VM = arrays
    n, k = X.size, len(team)
    lb = np.empty((k, n))
    guess = np.empty(n, dtype=np.int64)
    _kernels.bangbang_guess(X, Y, P, V, A, B, VM, lb, guess)
    cells = np.empty(n, dtype=np.int64)
    T = np.empty((n, 2))
    lims = np.empty(n)
    ends = np.empty(k, dtype=np.int64)
    _kernels.group_cells(guess, k, X, Y, cells, ends, T)
    for i, r in enumerate(team):  # each cell's most promising robot
        lo, hi = (ends[i - 1] if i else 0), ends[i]
        if hi > lo:
            t = time_to_reach(r.pos, r.vel, T[lo:hi], r.vmax, r.acc, r.brake).astype(dt)
            _kernels.merge_cells(t, cells[lo:hi], b, idx, np.int16(i))
    for i, r in enumerate(team):  # the others, where they could still win
        m = _kernels.open_cells(X, Y, lb[i], b, guess, i, BOUND_SLACK, cells, T, lims)
        if m:
            t = time_to_reach_below(r.pos, r.vel, T[:m], lims[:m], r.vmax, r.acc, r.brake, BOUND_SLACK).astype(dt)
            _kernels.merge_cells(t, cells[:m], b, idx, np.int16(i))


def _finish(best, shape, dt):
    """(time, margin, winner, ours) arrays of ``shape`` from the two teams' (minimum, index) pairs."""
    time = np.empty(shape, dtype=dt)
    margin = np.empty_like(time)
    winner = np.empty(shape, dtype=np.int16)
    win_ours = np.empty(shape, dtype=np.bool_)
    (bo, io), (bt, it) = best
    _kernels.finish_map(bo, io, bt, it, time.reshape(-1), margin.reshape(-1), winner.reshape(-1), win_ours.reshape(-1))
    return time, margin, winner, win_ours


def bangbang_map_full(xs, ys, ours, theirs, dt=np.float64):
    """The ``bang-bang`` team minima without the branch-and-bound: every robot at every cell.

    The reference the branch-and-bound is tested bit-identical against (and the benchmark's
    baseline); returns (time, margin, winner, ours) like the map's arrays.
    """
    from ..motion.bangbang import time_to_reach

    gx, gy = np.meshgrid(xs, ys)
    pts = np.stack([gx.ravel(), gy.ravel()], axis=-1)
    n = pts.shape[0]
    best = []
    for team in (ours, theirs):
        b = np.full(n, np.inf, dtype=dt)
        idx = np.full(n, -1, dtype=np.int16)
        for i, r in enumerate(team):
            t = time_to_reach(r.pos, r.vel, pts, r.vmax, r.acc, r.brake).astype(dt)
            _kernels.merge_team(t, b, idx, np.int16(i))
        best.append((b, idx))
    return _finish(best, (ys.size, xs.size), dt)


def _numpy_map(xs, ys, ours, theirs, model, dt):
    """The straightforward numpy version: one robot at a time over all cells, running minima."""
    gx, gy = np.meshgrid(xs.astype(dt), ys.astype(dt))
    pts = np.stack([gx, gy], axis=-1)
    shape = gx.shape
    best = {}
    for name, team in (("ours", ours), ("theirs", theirs)):
        b = np.full(shape, np.inf, dtype=dt)
        idx = np.full(shape, -1, dtype=np.int16)
        for i, r in enumerate(team):
            t = arrival_times(r, pts, model).astype(dt)
            better = t < b
            b = np.where(better, t, b)
            idx = np.where(better, np.int16(i), idx)
        best[name] = (b, idx)
    (bo, io), (bt, it) = best["ours"], best["theirs"]
    win = bo < bt
    return np.where(win, bo, bt), bt - bo, np.where(win, io, it), win


def arrival_grid(robot: RobotMotion, xs, ys, model: str = "paper", dtype=np.float64) -> np.ndarray:
    """[s] (ny, nx) arrival time of one robot at the grid's cell centres (compiled kernel)."""
    check_model(model)
    dt = np.dtype(dtype)
    xs = np.asarray(xs, dtype=dt)
    ys = np.asarray(ys, dtype=dt)
    gx, gy = np.meshgrid(xs, ys)
    return point_times([robot], gx.ravel(), gy.ravel(), model, dtype=dt)[0].reshape(gx.shape)


def point_times(robots: Sequence[RobotMotion], X, Y, model: str = "paper", *, reach: float = 0.0,
                dtype=np.float64) -> np.ndarray:
    """[s] (K, N) arrival time of each robot at each point (X[i], Y[i]) [m] (compiled kernel).

    ``reach`` [m] >= 0: a robot has arrived when its centre is within ``reach`` of the point.
    """
    check_model(model)
    dt = np.dtype(dtype)
    X = np.ascontiguousarray(X, dtype=dt).ravel()
    Y = np.ascontiguousarray(Y, dtype=dt).ravel()
    if X.shape != Y.shape or not (np.isfinite(X).all() and np.isfinite(Y).all()):
        raise InputError(f"X and Y must be finite and of the same length, got {X.shape} and {Y.shape}")
    if not (np.isfinite(reach) and reach >= 0):
        raise InputError(f"reach must be a finite number of metres >= 0, got {reach!r}")
    robots = list(robots)
    out = np.empty((len(robots), X.size), dtype=dt)
    if not (robots and X.size):
        return out
    if model == "bang-bang":
        from ..motion.bangbang import time_to_reach

        robot_arrays(robots, dt, model)  # validates
        X64, Y64 = X.astype(np.float64), Y.astype(np.float64)
        Xs, Ys = np.empty_like(X64), np.empty_like(X64)
        near = np.empty(X.size, dtype=np.bool_)
        for k, r in enumerate(robots):
            _kernels.shift_targets(X64, Y64, float(r.pos[0]), float(r.pos[1]), float(reach), Xs, Ys, near)
            t = time_to_reach(r.pos, r.vel, np.stack([Xs, Ys], axis=-1), r.vmax, r.acc, r.brake)
            out[k] = np.where(near, 0.0, t)
        return out
    P, V, A, B, VM = robot_arrays(robots, dt, model)
    _kernels.point_times(_kernels.MODEL_CODES[model], X, Y, P, V, A, dt.type(reach), kernel_constants(dt), out)
    return out
