"""The success model's Monte Carlo data: random situations with B and C placed at random.

``training_scenarios(n, seed)``: n one-trial scenarios from ``situations_positioning`` (drawn in
order from ``default_rng(seed)``, so the first k of n are the same for every n); ``collect``
runs them (``single_trials``) into ``<out>/success/trials.jsonl``. Each line keeps the scenario's
config, from which ``stp.success_features`` later computes the features the AI would compute
before the play: the AI's view is the scenario's nominal start, nothing from the simulator.
"""

from __future__ import annotations

from pathlib import Path

import numpy as np

from ..scenario import Scenario
from .single_trials import run_single_trials
from .situations_positioning import SituationSpec, training_scenario

DATA_DIR = "success"
TRIALS_FILE = "trials.jsonl"


def training_scenarios(n: int, seed: int, spec: SituationSpec = SituationSpec()) -> list[Scenario]:
    """The first ``n`` training trials of ``seed``; trial i's episode seed is derived from (seed, i)."""
    rng = np.random.default_rng(seed)
    return [training_scenario(rng, i, int(np.random.SeedSequence(seed, spawn_key=(i,)).generate_state(1)[0]), spec)
            for i in range(n)]


def collect(out: str | Path, n: int, seed: int, *, workers: int = 1, backend: str = "local",
            progress: bool = False) -> tuple[list[dict], int]:
    """Run (or resume) the ``n`` training trials of ``seed``; (records, errors)."""
    path = Path(out) / DATA_DIR / f"trials-seed{seed}.jsonl"
    return run_single_trials(training_scenarios(n, seed), path, workers=workers, backend=backend, progress=progress)
