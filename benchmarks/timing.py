"""Timing helpers shared by the benchmark scripts (imported from the scripts' own folder)."""

import time


def cpu_best(fn, repeats: int) -> float:
    """Best CPU time [s] of this process over ``repeats`` calls of ``fn`` after one warm-up call
    (compiles kernels; CPU time is less disturbed by other processes than wall clock)."""
    fn()
    times = []
    for _ in range(repeats):
        t0 = time.process_time()
        fn()
        times.append(time.process_time() - t0)
    return min(times)
