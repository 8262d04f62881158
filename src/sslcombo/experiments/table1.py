"""The paper's Table 1, reproduced: the three shipped experiments, side by side with the paper."""

from __future__ import annotations

from pathlib import Path

from ..scenario import load_scenario
from .batch import RunOptions, run_many, write_results

EXPERIMENTS = ("experiment-1", "experiment-2", "experiment-3")
#: default trials per experiment: a 95 % CI of about +-5 points at a 50 % rate (385 trials)
DEFAULT_TRIALS = 400
TITLE = "Table 1: success rate of the 1-2-3 shoot, paper (20 trials each) and ours"


def reproduce(out: str | Path = "results", opts: RunOptions = RunOptions(trials=DEFAULT_TRIALS), *,
              console=None, stop_after: int | None = None, command: str | None = None) -> dict:
    """Run the three experiments; write ``table1.json``, ``table1.md`` and the trajectory plots."""
    from .results import print_table

    scenarios = [load_scenario(n) for n in EXPERIMENTS]
    sets, workers, backend = run_many(scenarios, out, opts, stop_after=stop_after)
    doc = write_results(sets, out, "table1", workers=workers, backend=backend, title=TITLE, command=command)
    if console is not None:
        print_table(doc, console, title=TITLE)
    return doc
