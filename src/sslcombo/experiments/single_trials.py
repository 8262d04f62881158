"""Many scenarios of one trial each (random situations), on one backend, journaled, resumable.

The Monte Carlo runner (``montecarlo``) journals many trials of one scenario; random-situation
studies run one trial of many scenarios instead. ``run_single_trials`` runs the scenarios whose
name is not yet in the JSON-lines file ``path`` (trial 0 of each, seed ``trial_seed(seed, 0)``,
through the real episode runner, ``trials.run_trial``) and appends one line per finished trial:
the scenario's name and config, the referee's class, the outcome and the selection's decisions.
A torn last line (a killed run) is dropped when the file is read again; trials that raised are
not journaled (a later run retries them). Every line records the code hash that ran it.
"""

from __future__ import annotations

import json
import os
from pathlib import Path

from .. import __version__
from ..errors import ConfigError
from ..scenario import Scenario
from .backends import make_backend
from .journal import code_hash
from .progress import TrialProgress
from .trials import TrialTask, run_trial, trial_plant, trial_seed


def read_lines(path: str | Path) -> dict[str, dict]:
    """The journaled records by scenario name (a torn last line is dropped)."""
    path = Path(path)
    out: dict[str, dict] = {}
    if not path.exists():
        return out
    with path.open(encoding="utf-8") as fh:
        for line in fh:
            try:
                rec = json.loads(line)
            except json.JSONDecodeError:
                continue  # the torn last line of a killed run
            if isinstance(rec, dict) and "name" in rec:
                out[rec["name"]] = rec
    return out


def _record(s: Scenario, rec: dict) -> dict:
    metrics = rec.get("metrics") or {}
    keep = {k: metrics.get(k) for k in ("decisions",) if k in metrics}
    return {"name": s.name, "config": s.to_dict(), "extra": s.extra, "cls": rec["cls"], "outcome": rec.get("outcome"),
            "failure": rec.get("failure"), "play": rec.get("play"), "duration": rec.get("duration"),
            "seed": rec.get("seed"), "wall": rec.get("wall"), "code": code_hash(), "sslcombo": __version__, **keep}


def run_single_trials(scenarios: list[Scenario], path: str | Path, *, workers: int = 1, backend: str = "local",
                      progress: bool = False) -> tuple[list[dict], int]:
    """Run trial 0 of every scenario not yet journaled in ``path``; return (records in the order
    of ``scenarios``, trials that raised). Names must be distinct."""
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise ConfigError("scenario names must be distinct in one run of single trials")
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    done = read_lines(path)
    todo = [s for s in scenarios if s.name not in done]
    tasks = [TrialTask(s, 0, trial_seed(s.seed, 0), None, *trial_plant(s, 0)) for s in todo]
    by_name = {t.scenario.name: t.scenario for t in tasks}
    errors = 0
    bar = TrialProgress(path.parent.name, len(tasks), workers=workers) if progress and tasks else None
    be = make_backend(backend, workers)
    try:
        with path.open("a", encoding="utf-8") as fh:
            for rec in be.imap_unordered(_run_named, tasks):
                s = by_name[rec["name"]]
                if rec["cls"] == "error":
                    errors += 1
                    print(f"{s.name}: {rec.get('error')}")
                else:
                    line = _record(s, rec)
                    fh.write(json.dumps(line, allow_nan=False) + "\n")
                    fh.flush()
                    os.fsync(fh.fileno())
                    done[s.name] = line
                if bar is not None:
                    bar.advance(rec["cls"] == "success")
    finally:
        if bar is not None:
            bar.close()
        be.close()
    return [done[n] for n in names if n in done], errors


def _run_named(task: TrialTask) -> dict:
    rec = run_trial(task)
    rec["name"] = task.scenario.name
    return rec
