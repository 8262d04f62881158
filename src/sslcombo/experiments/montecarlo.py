"""The Monte Carlo runner: N trials of a scenario, in parallel, journaled, resumable.

``run_trials`` runs the trials 0..N-1 that the journal in ``out_dir`` does not hold yet, on a
backend, and appends each to the journal as it finishes. The returned ``TrialSet`` holds the
records of trials 0..N-1 sorted by index, so the summary is the same whatever the number of
workers, the backend, the order in which trials finish, or how often the run was interrupted.
"""

from __future__ import annotations

from collections import Counter
from dataclasses import dataclass, field, replace
from pathlib import Path

from ..errors import ConfigError
from ..runner.outcome import FAILURE_CLASSES
from ..scenario import MAX_TRIALS, Scenario
from .backends import Backend, make_backend
from .journal import Journal
from .progress import TrialProgress
from .stats import rate
from .trials import EXTRA_CLASSES, TrialTask, run_trial, trial_plant, trial_seed

JOURNAL_NAME = "trials.jsonl"
RECORDINGS_DIR = "recordings"


@dataclass(frozen=True, slots=True)
class TrialSet:
    """The finished trials of one scenario."""

    scenario: Scenario
    trials: int  #: trials asked for
    records: tuple[dict, ...]  #: finished trials (index < trials), sorted by index, errors included
    out_dir: Path
    resumed: int = 0  #: trials that were already in the journal when this run started
    complete: bool = True  #: False when the run stopped before all trials finished
    workers: int = 1
    backend: str = "local"

    @property
    def journal(self) -> Path:
        return self.out_dir / JOURNAL_NAME

    def recorded(self) -> list[tuple[dict, Path]]:
        """(trial record, recording file) of the finished trials that were recorded, by trial index."""
        pairs = ((r, Path(_record_path(self.out_dir, r["trial"]))) for r in self.records)
        return [(r, p) for r, p in pairs if p.exists()]

    def recordings(self) -> list[Path]:
        """Recording files of the finished trials that were recorded, by trial index."""
        return [p for _, p in self.recorded()]

    def summary(self) -> dict:
        """Counts by class, the success rate and the rate of every class, each with a Wilson 95 % CI."""
        return summarise(self.records)


def summarise(records) -> dict:
    """``{"trials", "success", "rate", "ci95", "failures": {class: count}, "failure_rates", "errors"}``.

    Trials that raised (class "error") are not results: they are left out of ``trials`` and the
    rates and only counted in ``errors`` (a resumed run retries them).
    """
    records = list(records)
    counts = Counter(r["cls"] for r in records)
    unknown = set(counts) - {"success", *FAILURE_CLASSES, *EXTRA_CLASSES}
    if unknown:
        raise ConfigError(f"trial records with unknown classes {sorted(unknown)}")
    errors = counts.pop("error", 0)
    n = sum(counts.values())
    classes = [*FAILURE_CLASSES, *(c for c in EXTRA_CLASSES if c != "error" and counts.get(c))]
    if n == 0:
        return {"trials": 0, "success": 0, "rate": None, "ci95": None, "errors": errors,
                "failures": {c: 0 for c in classes}, "failure_rates": {}}
    ok = rate(counts.get("success", 0), n)
    return {
        "trials": n, "success": ok["count"], "rate": ok["rate"], "ci95": ok["ci95"], "errors": errors,
        "failures": {c: counts.get(c, 0) for c in classes},
        "failure_rates": {c: rate(counts.get(c, 0), n) for c in classes},
    }


class _Sequential:
    """The trials of an adapting run: one after the other, each on the state the one before left."""

    name = "sequential"
    workers = 1

    def __init__(self, path) -> None:
        from ..adapt import store

        self.path = Path(path)
        self.states = store.load(self.path)

    def resume(self, done: dict) -> None:
        """Go on from the states the journaled trials left (they are newer than the file's)."""
        from ..adapt.learner import Adaptation

        for i in sorted(done):
            r = done[i]
            if isinstance(r.get("adapt_state"), dict) and r.get("adapt_bed"):
                self.states[r["adapt_bed"]] = Adaptation.from_dict(r["adapt_state"])

    def imap_unordered(self, fn, tasks):
        from ..adapt import store
        from ..adapt.learner import Adaptation

        for task in sorted(tasks, key=lambda t: t.index):
            bed = store.bed_key(task.scenario.engine, task.scenario.plant, task.plant_seed)
            state = self.states.get(bed)
            rec = fn(replace(task, adapt=state.to_dict() if state is not None else True, bed=bed))
            if isinstance(rec.get("adapt_state"), dict):
                self.states[bed] = Adaptation.from_dict(rec["adapt_state"])
                store.save(self.states, self.path)
            yield rec

    def close(self) -> None:
        pass


def _record_path(out_dir: Path, index: int) -> str:
    return str(out_dir / RECORDINGS_DIR / f"trial-{index:05d}.json.gz")


def run_trials(scenario: Scenario, out_dir: str | Path, *, trials: int | None = None,
               backend: str | Backend = "local", workers: int | None = None, scheduler: str | None = None,
               record: int = 0, fresh: bool = False, progress: bool = False, label: str | None = None,
               stop_after: int | None = None, adapt: str | Path | None = None) -> TrialSet:
    """Run ``trials`` (default: the scenario's) trials of ``scenario``; journal them in ``out_dir``.

    ``record``: trials 0..record-1 are run with a recording, saved in ``out_dir/recordings``.
    ``fresh``: discard an existing journal. ``progress``: show the progress (a bar on a terminal, else plain lines).
    ``stop_after``: stop (as if interrupted) once that many new trials have finished; for tests.
    ``adapt``: an adaptation file (``adapt.store``): the AI learns online, and the trials run one
    after the other in this process, in index order, each on the state the one before left on its
    test bed (the backend and workers are not used); the file is rewritten after every trial, and a
    resumed run goes on from the state its journal's last trial left.
    A ``backend`` object is used as given (and not closed); a name makes one and closes it.
    """
    n = scenario.trials if trials is None else trials
    if isinstance(n, bool) or not isinstance(n, int) or not 1 <= n <= MAX_TRIALS:
        raise ConfigError(f"trials must be an integer in [1, {MAX_TRIALS}] (sslcombo.scenario.MAX_TRIALS), "
                          f"got {n!r}")
    if isinstance(record, bool) or not isinstance(record, int) or record < 0:
        raise ConfigError(f"record must be an integer >= 0, got {record!r}")
    out_dir = Path(out_dir)
    journal = Journal.open(out_dir / JOURNAL_NAME, scenario, fresh=fresh)
    if journal.created:  # recordings left by an earlier journal belong to other trials: drop them
        for old_rec in (out_dir / RECORDINGS_DIR).glob("trial-*.json.gz"):
            old_rec.unlink()
    resumed = sum(1 for i in journal.done if i < n)
    # trials to run: those not in the journal, and the first `record` ones whose recording is
    # missing (journaled by a run without recordings): re-run only to record them (deterministic)
    todo = [i for i in range(n) if i not in journal.done  # (an adapting run cannot replay a trial's state)
            or (adapt is None and i < record and not Path(_record_path(out_dir, i)).exists())]
    tasks = [TrialTask(scenario, i, trial_seed(scenario.seed, i), _record_path(out_dir, i) if i < record else None,
                       *trial_plant(scenario, i)) for i in todo]
    mismatched: list[int] = []
    errors: dict[int, dict] = {}
    own = not hasattr(backend, "imap_unordered") and adapt is None
    be = (make_backend(backend, workers, scheduler) if own else backend) if adapt is None else _Sequential(adapt)
    if adapt is not None:
        be.resume(journal.done)
    complete = True
    bar = None
    try:
        goals = sum(1 for i, r in journal.done.items() if i < n and r.get("cls") == "success")
        new = sum(1 for i in todo if i not in journal.done)
        if progress and new:
            bar = TrialProgress(label or scenario.name, n, done=resumed, goals=goals, todo=new, workers=be.workers)
        finished = 0
        results = be.imap_unordered(run_trial, tasks)
        try:
            for rec in results:
                old = journal.done.get(rec["trial"])
                if old is not None:  # a re-run for its recording only: not a new trial
                    if rec["cls"] != "error" and (rec["cls"] != old["cls"] or rec.get("outcome") != old.get("outcome")):
                        mismatched.append(rec["trial"])
                    continue
                if rec["cls"] == "error":
                    errors[rec["trial"]] = rec  # not journaled: a resumed run retries it
                else:
                    journal.append(rec)
                finished += 1
                if bar is not None:
                    bar.advance(rec["cls"] == "success")
                if stop_after is not None and finished >= stop_after and finished < len(tasks):
                    complete = False
                    break
        finally:
            close = getattr(results, "close", None)
            if close is not None:
                close()
    finally:
        if bar is not None:
            bar.close()
        journal.close()
        if own:
            be.close()
    if mismatched:
        raise ConfigError(f"{scenario.name}: re-running trials {mismatched[:5]} to record them gave other results "
                          f"than their journal; the episodes are not deterministic (or the code changed)")
    done = {i: r for i, r in journal.done.items() if i < n}
    done.update(errors)
    records = tuple(done[i] for i in sorted(done))
    return TrialSet(scenario, n, records, out_dir, resumed=resumed, complete=complete and len(records) == n and not errors,
                    workers=be.workers, backend=be.name)
