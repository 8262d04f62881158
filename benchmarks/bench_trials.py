"""Trials per minute of the Monte Carlo runner on the experiment-1 scenario.

Runs the same trials (fresh journals, no recordings) with 1 worker and with all workers, and,
as a baseline measured in the same run, steps the bare simulator (no AI, no world model) for
the same simulated time as the trials took. Prints trials/min, the parallel speed-up and the
share of a trial's time that is not the simulator.

Then, as ``sslcombo reproduce`` runs them, the three shipped experiments one after the other on
one pool of all workers (the pool and its warm workers reused: start-up paid once).

The kernels are compiled (or found in the cache) before anything is timed.

Usage: .venv/bin/python benchmarks/bench_trials.py [--trials N] [--scenario NAME]
Target (issue 17): >= 1000 trials/min on all cores of the 2-core reference machine (issue 6: 500).
"""

from __future__ import annotations

import argparse
import os
import resource
import tempfile
import time

from sslcombo.experiments.backends import default_workers
from sslcombo.experiments.montecarlo import run_trials
from sslcombo.experiments.trials import trial_seed
from sslcombo.kernels import ensure_compiled
from sslcombo.scenario import load_scenario


def _cpu() -> float:
    """CPU seconds of this process and its finished children."""
    me, kids = resource.getrusage(resource.RUSAGE_SELF), resource.getrusage(resource.RUSAGE_CHILDREN)
    return me.ru_utime + me.ru_stime + kids.ru_utime + kids.ru_stime


def timed_run(s, trials, workers):
    """(trial set, wall seconds, CPU seconds) of a fresh run; the pool is shut down (children reaped)."""
    with tempfile.TemporaryDirectory() as d:
        c0, t0 = _cpu(), time.perf_counter()
        ts = run_trials(s, d, trials=trials, workers=workers, fresh=True)
        wall, cpu = time.perf_counter() - t0, _cpu() - c0
    return ts, wall, cpu


def reused_pool(trials, workers):
    """(trials run, wall seconds) of the three shipped experiments on one backend, as ``reproduce`` does."""
    from sslcombo.experiments.backends import make_backend

    be = make_backend("local", workers)
    n = 0
    try:
        with tempfile.TemporaryDirectory() as d:
            t0 = time.perf_counter()
            for name in ("experiment-1", "experiment-2", "experiment-3"):
                n += len(run_trials(load_scenario(name), f"{d}/{name}", trials=trials, backend=be, fresh=True).records)
            wall = time.perf_counter() - t0
    finally:
        be.close()
    return n, wall


def bare_simulator(s, steps: int) -> float:
    """Seconds to step the simulator of ``s`` ``steps`` control periods with no commands."""
    from sslcombo.runner.episode import build

    sim = build(s, trial_seed(s.seed, 0)).sim
    t0 = time.perf_counter()
    for _ in range(steps):
        sim.step([])
    return time.perf_counter() - t0


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--trials", type=int, default=60)
    ap.add_argument("--scenario", default="experiment-1")
    a = ap.parse_args()
    ensure_compiled()  # a fresh checkout compiles every kernel once (~60 s CPU): not in the timed runs
    s = load_scenario(a.scenario)
    w = default_workers()
    load0 = os.getloadavg()[0]
    one, wall1, cpu1 = timed_run(s, max(10, a.trials // 2), 1)
    many, wall_n, cpu_n = timed_run(s, a.trials, w)
    n_reused, wall_reused = reused_pool(a.trials, w)
    load1 = os.getloadavg()[0]
    rate1 = len(one.records) / wall1 * 60
    rate_n = len(many.records) / wall_n * 60
    sim_time = sum(r.get("duration") or 0.0 for r in one.records)
    from sslcombo.runner.episode import CONTROL_DT

    steps = int(round(sim_time / CONTROL_DT))
    bare = bare_simulator(s, steps)
    trial_cpu = sum(r["wall"] for r in one.records)
    print(f"scenario {s.name}: {len(one.records)} + {len(many.records)} trials, "
          f"{sim_time / len(one.records):.2f} s simulated per trial on average")
    print(f"1 worker:           {rate1:7.0f} trials/min ({wall1:.1f} s wall, incl. start-up)")
    print(f"{w} workers:          {rate_n:7.0f} trials/min ({wall_n:.1f} s wall, incl. process start-up)")
    print(f"{w} workers, 3 experiments on one pool: {n_reused / wall_reused * 60:7.0f} trials/min "
          f"({n_reused} trials, {wall_reused:.1f} s wall, start-up paid once, as in reproduce)")
    print(f"parallel speed-up:  {rate_n / rate1:7.2f} x on {w} workers")
    print(f"bare simulator for the same simulated time: {bare:.2f} s vs {trial_cpu:.2f} s in trials "
          f"-> the simulator is {100 * bare / trial_cpu:.0f} % of a trial's time")
    per_trial_cpu = cpu_n / len(many.records)
    print(f"CPU per trial on {w} workers: {per_trial_cpu:.3f} s (incl. worker start-up) -> "
          f"{w * 60 / per_trial_cpu:.0f} trials/min if the {w} cores were idle")
    print(f"load average (1 min) before/after: {load0:.2f} / {load1:.2f} on {os.cpu_count()} cores "
          f"(other processes share the machine: wall-clock figures drop with load)")
    print(f"target (issue 17) >= 1000 trials/min on {w} workers: {'met' if rate_n >= 1000 else 'NOT met'} "
          f"(one scenario, fresh pool; {'met' if n_reused / wall_reused * 60 >= 1000 else 'NOT met'} with the pool reused; "
          f"measured wall clock)")


if __name__ == "__main__":
    main()
