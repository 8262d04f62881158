"""Benchmark of the dominant region and the pass tests, on one core.

Division A field (12 x 9 m), 22 robots (11 a side, random positions and velocities, the
``modern`` profile), every arrival-time model, maps at 5 cm and 1 cm in float32 and float64:
ms per map (best of several runs), ns per robot-cell, and the ratio to the straightforward
reference implementation (``backend="numpy"``: numpy over all cells, one robot at a time; for
``bang-bang`` both backends take the times from ``motion.bangbang.time_to_reach``; the numba
backend's branch-and-bound skips the robots that cannot win a cell) measured in the same run;
``bang-bang`` in float32 still computes in float64. A line per dtype then compares the bang-bang
branch-and-bound with every robot at every cell (CPU time; and checks the maps are bit-identical). Then the
ball-aware pass test (``pass_is_safe``, one call per pass, and ``passes_are_safe``, batched)
and the geometric test, per candidate pass.

Usage: ``.venv/bin/python benchmarks/bench_dominant_region.py [--full] [--seed N] [--models M ...]``; ``--full``
also times the slow references at 1 cm (reachable-disc, bang-bang: minutes).
"""

from __future__ import annotations

import os

for _var in ("NUMBA_NUM_THREADS", "OMP_NUM_THREADS", "OPENBLAS_NUM_THREADS", "MKL_NUM_THREADS"):
    os.environ[_var] = "1"

import argparse  # noqa: E402
import platform  # noqa: E402
import time  # noqa: E402

import numpy as np  # noqa: E402
from timing import cpu_best  # noqa: E402

from sslcombo.analysis.arrival import RobotMotion  # noqa: E402
from sslcombo.analysis.dominant_region import bangbang_map_full, dominant_region_map  # noqa: E402
from sslcombo.analysis.passing import pass_is_safe, pass_lines_in_region, passes_are_safe  # noqa: E402
from sslcombo.geometry.field import load_field  # noqa: E402
from sslcombo.profiles import load_robot_profile  # noqa: E402
from sslcombo.world.ball_model import load_ball  # noqa: E402

MODELS = ("paper", "reachable-disc", "bang-bang")


def _teams(rng, field, profile):
    def one():
        pos = rng.uniform([-field.half_length, -field.half_width], [field.half_length, field.half_width])
        return RobotMotion.from_profile(pos, rng.normal(0.0, 1.0, 2), profile)
    return [one() for _ in range(11)], [one() for _ in range(11)]


def _best(fn, repeats, warm=True):
    if warm:
        fn()  # compile / warm up
    times = []
    for _ in range(repeats):
        t0 = time.perf_counter()
        fn()
        times.append(time.perf_counter() - t0)
    return min(times)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--full", action="store_true", help="also time the slow references at 1 cm")
    ap.add_argument("--seed", type=int, default=2006)
    ap.add_argument("--models", nargs="+", choices=MODELS, default=list(MODELS), help="arrival-time models to time")
    args = ap.parse_args()
    rng = np.random.default_rng(args.seed)
    field = load_field("div-a")
    profile = load_robot_profile("modern")
    ours, theirs = _teams(rng, field, profile)
    n_rob = len(ours) + len(theirs)
    print(f"dominant region benchmark: {platform.processor() or platform.machine()}, one thread; "
          f"Division A {field.length:g} x {field.width:g} m, {n_rob} robots, seed {args.seed}")
    print(f"{'model':<15}{'res':>6}{'dtype':>9}{'cells':>10}{'ms/map':>10}{'ns/robot-cell':>15}"
          f"{'reference ms':>14}{'speed-up':>10}")
    for model in args.models:
        for res in (0.05, 0.01):
            ref_ms = {}
            for dt in (np.float32, np.float64):
                xs_n = round(field.length / res)
                cells = xs_n * round(field.width / res)
                slow = model != "paper" and res < 0.05  # seconds per map: one run, compiled at 5 cm
                reps = 1 if slow else (7 if model == "paper" else 2)
                t = _best(lambda: dominant_region_map(field, ours, theirs, res, model, dtype=dt), reps, warm=not slow)
                if not (slow and not args.full):
                    t_ref = _best(lambda: dominant_region_map(field, ours, theirs, res, model, dtype=dt,
                                                              backend="numpy"), 1 if model != "paper" else 2,
                                  warm=model == "paper")
                    ref_ms[dt] = 1e3 * t_ref
                ref = f"{ref_ms[dt]:14.1f}{ref_ms[dt] / (1e3 * t):9.1f}x" if dt in ref_ms else f"{'(--full)':>14}{'':>10}"
                print(f"{model:<15}{res * 100:>4.0f}cm{np.dtype(dt).name:>9}{cells:>10}{1e3 * t:>10.2f}"
                      f"{1e9 * t / (cells * n_rob):>15.2f}{ref}", flush=True)
    print("reference target for 'paper' (compiled AVX2 kernel): ~0.7 ns per robot-cell, ~0.7 ms/map at 5 cm, "
          "~16 ms at 1 cm")
    # bang-bang: the branch-and-bound against every robot at every cell (the same compiled times)
    for dt in (np.float32, np.float64) if "bang-bang" in args.models else ():
        m = dominant_region_map(field, ours, theirs, 0.05, "bang-bang", dtype=dt)
        full = bangbang_map_full(m.xs, m.ys, ours, theirs, dt)
        same = all(np.array_equal(a, b) for a, b in zip((m.time, m.margin, m.winner, m.ours), full))
        t_bb = cpu_best(lambda: dominant_region_map(field, ours, theirs, 0.05, "bang-bang", dtype=dt), 5)
        t_full = cpu_best(lambda: bangbang_map_full(m.xs, m.ys, ours, theirs, dt), 3)
        print(f"bang-bang 5 cm {np.dtype(dt).name}: branch-and-bound {1e3 * t_bb:.1f} ms CPU vs every robot at every "
              f"cell {1e3 * t_full:.1f} ms -> {t_full / t_bb:.1f}x, maps bit-identical: {same} "
              f"(issue 17: 163 ms -> 20 ms needs >= 8.2x)")

    # pass tests, per candidate
    ball = load_ball()
    m = 400
    starts = rng.uniform([-5.5, -4.0], [5.5, 4.0], (m, 2))
    ang = rng.uniform(0, 2 * np.pi, m)
    length = rng.uniform(1.0, 5.0, m)
    targets = starts + length[:, None] * np.stack([np.cos(ang), np.sin(ang)], axis=1)
    speeds = rng.uniform(2.0, 6.5, m)
    print(f"\npass tests against 11 opponents, {m} random passes of 1-5 m (mean {length.mean():.1f} m), "
          f"kick 2-6.5 m/s; microseconds per candidate pass")
    print(f"{'model':<15}{'pass_is_safe':>14}{'passes_are_safe':>17}{'geometric (batch)':>19}{'safe':>7}")
    for model in args.models:
        n_single = 60

        def singles():
            for i in range(n_single):
                pass_is_safe(ball, starts[i], targets[i], speeds[i], theirs, model=model)

        t1 = _best(singles, 3) / n_single
        tb = _best(lambda: passes_are_safe(ball, starts, targets, speeds, theirs, model=model), 3) / m
        tg = _best(lambda: pass_lines_in_region(starts, targets, ours, theirs, model=model), 2) / m
        safe = passes_are_safe(ball, starts, targets, speeds, theirs, model=model).safe.mean()
        print(f"{model:<15}{1e6 * t1:>14.1f}{1e6 * tb:>17.1f}{1e6 * tg:>19.1f}{100 * safe:>6.0f}%", flush=True)


if __name__ == "__main__":
    main()
