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

from .. import __version__
from ..scenario import Scenario
from .journal import code_hash
from .results import document, write_json
from .single_trials import run_single_trials
from .situations_positioning import SituationSpec, training_scenario
from .success_fit import fit, nan_free, plot_reliability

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
    return run_single_trials(training_scenarios(n, seed), trials_path(out, seed), workers=workers, backend=backend,
                             progress=progress)


def trials_path(out: str | Path, seed: int) -> Path:
    return Path(out) / DATA_DIR / f"trials-seed{seed}.jsonl"


def journaled(out: str | Path, n: int, seed: int) -> list[dict]:
    """The trials of the first ``n`` of ``seed`` already in the journal (none is run), in order."""
    from .single_trials import read_lines

    done = read_lines(trials_path(out, seed))
    return [done[f"train-{i:05d}"] for i in range(n) if f"train-{i:05d}" in done]


def make_model(out: str | Path, n: int, seed: int, *, workers: int = 1, backend: str = "local",
               progress: bool = False, model_out: str | Path | None = None, fit_only: bool = False) -> dict:
    """Collect (or resume) the trials, fit the model, write it and its report.

    Writes ``<out>/success/success_model.json`` (and ``model_out`` too, e.g. the package's
    ``data/success_model.json``), ``<out>/success/report.json``, ``<out>/success/reliability.png``
    and ``<out>/success/features.csv`` (the fit's data: one row per trial, its features and outcome).
    ``fit_only``: fit on those of the ``n`` trials already journaled, run none.
    """
    if fit_only:
        records, errors = journaled(out, n, seed), 0
    else:
        records, errors = collect(out, n, seed, workers=workers, backend=backend, progress=progress)
    doc = document([], workers=workers, backend=backend)
    meta = {"command": doc["command"], "date": doc["date"], "sslcombo": __version__, "trials": len(records),
            "trials_requested": n, "errors": errors, "seed": seed, "data": str(trials_path(out, seed)),
            "code": sorted({r.get("code") for r in records if r.get("code")}), "model_code": code_hash()}
    model, reports = fit(records, meta=meta)
    d = Path(out) / DATA_DIR
    write_json(nan_free(model.to_dict()), d / "success_model.json")
    if model_out is not None:
        write_json(nan_free(model.to_dict()), model_out)
    write_features_csv(records, d / "features.csv")
    report = nan_free({"format": "sslcombo-success-report", "meta": meta, "plays": reports})
    write_json(report, d / "report.json")
    plot_reliability(reports, d / "reliability.png",
                     f"success model on held-out trials (seed {seed}, {len(records)} trials)")
    return report


def write_features_csv(records, path: Path) -> None:
    """The fit's data as CSV: trial name, play, defence, outcome class, success, then the play's features."""
    import csv
    import io

    from ..stp.success_model import PLAY_FEATURES
    from .results import write_atomic
    from .success_fit import trial_features

    cols = sorted({f for names in PLAY_FEATURES.values() for f in names})
    buf = io.StringIO()
    w = csv.writer(buf)
    w.writerow(["name", "play", "defence", "cls", "success", *cols])
    for r in records:
        play, f, y = trial_features(r)
        vals = dict(zip(PLAY_FEATURES[play], f))
        w.writerow([r["name"], play, r["extra"].get("defence", ""), r["cls"], y,
                    *(f"{vals[c]:.6g}" if c in vals else "" for c in cols)])
    write_atomic(path, buf.getvalue())
