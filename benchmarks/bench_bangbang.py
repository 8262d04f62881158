"""Benchmark of ``motion.bangbang.time_to_reach`` over many targets, on one core.

The workload of the dominant region's ``bang-bang`` map: a Division A field (12 x 9 m) at 5 cm
(240 x 180 = 43 200 cells), 22 robots of the ``modern`` profile at random positions with
random velocities (N(0, 1) m/s per axis, seed 2006), all robots x all cells. Also a second set
with velocities N(0, 3) m/s (robots often over their speed cap, the hard case for the split).

Per set, microseconds per robot-target evaluation (CPU time of this process, best of several
runs) for:

* ``time_to_reach``: the many-target kernel (lockstep Newton steps over blocks of targets,
  vectorised), what the analysis and the skills call;
* ``scalar``: the same maths one target at a time (``_kernels.times_scalar_flat``, the code
  path of ``Trajectory2D.plan``);
* ``before``: the old scalar path, the search as it was before the split fix (a verbatim copy
  in ``benchmarks/_bangbang_before.py``), one target at a time;

and the ratios measured in the same run (the machine is shared: trust the ratios). It also
checks that the kernel equals the scalar path bit for bit and reports how the old search's
durations compare with the new (the new one is never slower).

``--scan`` also counts, over random cases, how often the old search and the new one are slower
than a brute-force scan of the split angle (``scan_best`` of ``tests/motion/test_bangbang_split.py``:
20 001 angles uniform in alpha plus 20 001 uniform in log(tan(alpha))): 2000 cases with the
``modern`` limits and ``|v| < vmax``, 3000 with random limits and velocities often over the cap.

Usage: ``.venv/bin/python benchmarks/bench_bangbang.py [--seed N] [--repeats N] [--scan]``.
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import platform  # noqa: E402
import sys  # noqa: E402
from pathlib import Path  # noqa: E402

import numpy as np  # noqa: E402

sys.path.insert(0, str(Path(__file__).resolve().parent))
import _bangbang_before  # noqa: E402
from timing import cpu_best  # noqa: E402

import math  # noqa: E402

from sslcombo.geometry.field import load_field  # noqa: E402
from sslcombo.motion import _kernels  # noqa: E402
from sslcombo.motion.bangbang import time_to_reach  # noqa: E402
from sslcombo.profiles import load_robot_profile  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seed", type=int, default=2006)
    ap.add_argument("--repeats", type=int, default=5)
    ap.add_argument("--scan", action="store_true", help="also compare both searches with a dense scan")
    args = ap.parse_args()
    field = load_field("div-a")
    prof = load_robot_profile("modern")
    vmax, acc, brake = prof.max_speed, prof.acceleration, prof.braking
    res = 0.05
    xs = np.arange(-field.half_length + res / 2, field.half_length, res)
    ys = np.arange(-field.half_width + res / 2, field.half_width, res)
    gx, gy = np.meshgrid(xs, ys)
    cells = np.stack([gx.ravel(), gy.ravel()], axis=-1)
    n_c = cells.shape[0]
    print(f"bang-bang time_to_reach benchmark: {platform.machine()}, one thread, load average "
          f"{os.getloadavg()[0]:.1f}; Division A {2 * field.half_length:g} x {2 * field.half_width:g} m at "
          f"{res * 100:g} cm ({n_c} cells), 22 robots ({prof.name}: {vmax:g} m/s, {acc:g}/{brake:g} m/s^2), "
          f"seed {args.seed}; CPU time, best of {args.repeats}")
    print(f"{'velocities':<12} {'time_to_reach':>14} {'scalar':>9} {'before':>9} {'before/new':>11} "
          f"{'scalar/new':>11}  {'identical':>9}  {'old slower (max, share)':>24}  {'old faster (max)':>16}")
    rng = np.random.default_rng(args.seed)
    for sigma in (1.0, 3.0):
        P = rng.uniform([-field.half_length, -field.half_width], [field.half_length, field.half_width], (22, 2))
        V = rng.normal(0.0, sigma, (22, 2))
        n = 22 * n_c
        out = np.empty((22, n_c))

        def new():
            out[:] = time_to_reach(P[:, None, :], V[:, None, :], cells, vmax, acc, brake)

        ones = np.ones(n_c)
        d = [np.ascontiguousarray(cells - P[k]) for k in range(22)]
        flat = [(d[k][:, 0].copy(), d[k][:, 1].copy(), ones * V[k, 0], ones * V[k, 1], ones * vmax, ones * acc,
                 ones * brake) for k in range(22)]
        ref = np.empty((22, n_c))
        old = np.empty((22, n_c))

        def scalar():
            for k in range(22):
                _kernels.times_scalar_flat(*flat[k], ref[k])

        def before():
            for k in range(22):
                _bangbang_before._synced_time_flat(*flat[k], old[k])

        t_new = cpu_best(new, args.repeats)
        t_sca = cpu_best(scalar, args.repeats)
        t_old = cpu_best(before, max(2, args.repeats // 2))
        same = bool(np.array_equal(out, ref))
        gain = old - out
        print(f"N(0, {sigma:g}) m/s {1e6 * t_new / n:>11.3f} us {1e6 * t_sca / n:>6.3f} us {1e6 * t_old / n:>6.3f} us "
              f"{t_old / t_new:>10.1f}x {t_sca / t_new:>10.1f}x  {str(same):>9}  "
              f"{gain.max():>10.3f} s, {100 * np.mean(gain > 1e-6):5.2f} %  {max(-gain.min(), 0.0):>14.1e} s")

    if args.scan:
        _scan(np.random.default_rng(args.seed))


def _scan(rng) -> None:
    sys.path.insert(0, str(Path(__file__).resolve().parent.parent / "tests" / "motion"))
    from test_bangbang_split import scan_best

    print("slower than a dense scan of the split angle (by more than 1e-9 relative):")
    for n, modern in ((2000, True), (3000, False)):
        worse_old = worse_new = 0
        w_old = w_new = 0.0
        for _ in range(n):
            if modern:
                vmax, acc, brake = 3.0, 3.0, 5.0
                ang = rng.uniform(0, 2 * math.pi)
                v = rng.uniform(0, vmax) * np.array([math.cos(ang), math.sin(ang)])
            else:
                vmax, acc, brake = rng.uniform(0.3, 6.0, 3)
                v = rng.uniform(-6, 6, 2)
            p, t = rng.uniform(-4.5, 4.5, (2, 2))
            best = scan_best(p, v, t, vmax, acc, brake)
            t_new = float(time_to_reach(p, v, t[None], vmax, acc, brake)[0])
            t_old = _bangbang_before._synced_time_s(t[0] - p[0], t[1] - p[1], v[0], v[1], vmax, acc, brake)
            if t_old > best * (1 + 1e-9):
                worse_old, w_old = worse_old + 1, max(w_old, t_old - best)
            if t_new > best * (1 + 1e-9):
                worse_new, w_new = worse_new + 1, max(w_new, t_new - best)
        label = "modern limits, |v| < vmax" if modern else "random limits, |v| often > vmax"
        print(f"  {label:<32} {n} cases: before {worse_old} (up to {w_old:.3f} s), now {worse_new} (up to {w_new:.1e} s)")


if __name__ == "__main__":
    main()
