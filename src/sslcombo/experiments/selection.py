"""The selection study: ``play = "auto"`` against each forced play, on random situations, per defence.

Every (defence, play) cell runs the same ``situations`` random open-play situations
(``experiments.situations``), trial i on situation i with the episode seed ``trial_seed(seed,
i)``, so that the cells are paired situation by situation. Each cell is journaled on its own
(``<out>/runs/selection/<defence>_<play>/trials.jsonl``, spaces as ``_``) and resumes.

Per defence the summary (``summarise``) gives each play's goal rate, its shots (the shooter's
kick went away) and its goals per shot (the empirical xG of an attempt), all with Wilson 95 %
intervals; which play ``auto`` ran; how often that was a best forced play for that situation (a
forced play that scored there, or any play when none did); its regret against the per-situation
best (the oracle: some forced play scored) and against the best forced play of the defence,
as paired differences with normal 95 % intervals.
"""

from __future__ import annotations

import math
import re
from collections import Counter
from dataclasses import dataclass
from pathlib import Path

from ..errors import StateError
from ..stp.adaptive import ARMS
from .backends import make_backend
from .journal import Journal
from .progress import TrialProgress
from .stats import rate
from .situations import DEFENCES, situation
from .trials import TrialTask, run_trial, trial_plant, trial_seed

PLAYS = ("auto", *ARMS)  #: the selection procedure, then each forced play
RUNS = "runs/selection"


@dataclass(frozen=True, slots=True)
class CellTask:
    """One trial of one cell, for a worker."""

    defence: str
    play: str
    trial: TrialTask


def run_cell_trial(task: CellTask) -> tuple[str, str, dict]:
    """Run one trial of a cell (a worker's function): (defence, play, trial record)."""
    return task.defence, task.play, run_trial(task.trial)


def cell_dir(out: Path, defence: str, play: str) -> Path:
    return Path(out) / RUNS / re.sub(r"[^A-Za-z0-9_.+-]+", "_", f"{defence} {play}")


def run_cells(out, seed: int, situations: int, defences=tuple(DEFENCES), plays=PLAYS, *, workers: int = 1,
              fresh: bool = False, progress: bool = False) -> dict:
    """Run (or resume) every cell; ``{(defence, play): [record of situation 0, 1, ...]}``."""
    journals, tasks = {}, []
    try:
        for d in defences:
            for p in plays:
                template = situation(seed, 0, d, p, name=f"selection:{d}:{p}")
                j = Journal.open(cell_dir(out, d, p) / "trials.jsonl", template, fresh=fresh)
                journals[(d, p)] = j
                for i in range(situations):
                    if i not in j.done:
                        s = situation(seed, i, d, p)
                        tasks.append(CellTask(d, p, TrialTask(s, i, trial_seed(seed, i), None, *trial_plant(s, i))))
        be = make_backend("local", workers)
        bar = TrialProgress("selection study", len(tasks), workers=workers) if progress and tasks else None
        try:
            errors = []
            for d, p, rec in be.imap_unordered(run_cell_trial, tasks):
                if rec["cls"] == "error":
                    errors.append(rec)
                else:
                    journals[(d, p)].append(rec)
                if bar is not None:
                    bar.advance(rec["cls"] == "success")
        finally:
            if bar is not None:
                bar.close()
            be.close()
        if errors:
            raise StateError(f"{len(errors)} selection trial(s) raised (first: {errors[0].get('error')}); "
                             f"they are retried when the same command runs again")
        return {k: [j.done[i] for i in range(situations)] for k, j in journals.items()}
    finally:
        for j in journals.values():
            j.close()


def goal(rec: dict) -> int:
    return int(rec["cls"] == "success")


def shot(rec: dict) -> int:
    """Whether the play's shooter got its shot away (the referee reached the "shot" stage)."""
    return int((rec.get("metrics") or {}).get("stage") == "shot")


def first_branch(rec: dict) -> str | None:
    ds = (rec.get("metrics") or {}).get("decisions") or []
    return ds[0]["branch"] if ds else None


def paired(diffs: list[float]) -> dict:
    """Mean of paired differences with a normal 95 % interval."""
    n = len(diffs)
    m = sum(diffs) / n
    sd = math.sqrt(sum((x - m) ** 2 for x in diffs) / (n - 1)) if n > 1 else 0.0
    h = 1.96 * sd / math.sqrt(n)
    return {"mean": m, "ci95": [m - h, m + h], "n": n}


def summarise(cells: dict, defence: str) -> dict:
    """The study's figures for one defence (see the module docstring)."""
    recs = {p: cells[(defence, p)] for p in PLAYS if (defence, p) in cells}
    n = len(recs["auto"])
    out = {"defence": defence, "keeper": DEFENCES[defence][0], "field_defenders": list(DEFENCES[defence][1]),
           "situations": n, "plays": {}}
    for p, rs in recs.items():
        g, s = sum(goal(r) for r in rs), sum(shot(r) for r in rs)
        out["plays"][p] = {"goals": rate(g, n), "shots": rate(s, n),
                           "goals_per_shot": rate(sum(goal(r) for r in rs if shot(r)), s) if s else None,
                           "failures": dict(Counter(r["cls"] for r in rs if r["cls"] != "success"))}
    forced = [p for p in ARMS if p in recs]
    out["auto_ran"] = dict(Counter(r.get("play") for r in recs["auto"]))
    best_forced = max(forced, key=lambda p: (out["plays"][p]["goals"]["rate"], -forced.index(p)))
    agree, oracle, d_oracle, d_best = 0, 0, [], []
    for i, ra in enumerate(recs["auto"]):
        scored = {p for p in forced if goal(recs[p][i])}
        agree += int(not scored or ra.get("play") in scored)
        oracle += int(bool(scored))
        d_oracle.append(int(bool(scored)) - goal(ra))
        d_best.append(goal(recs[best_forced][i]) - goal(ra))
    out["best_forced"] = best_forced
    out["auto_picked_a_best_play"] = rate(agree, n)
    out["oracle"] = rate(oracle, n)
    out["regret_vs_oracle"] = paired(d_oracle)
    out["regret_vs_best_forced"] = paired(d_best)
    return out


def outcome_table(cells: dict, defence: str) -> tuple[list[dict], list[bool]]:
    """Per situation: {forced play: goal} and whether A had a shoot line at the first decision
    (the procedure shot first), the data an offline replay of a learner needs."""
    n = len(cells[(defence, "auto")])
    table = [{p: bool(goal(cells[(defence, p)][i])) for p in ARMS} for i in range(n)]
    lines = [first_branch(r) == "shoot" for r in cells[(defence, "auto")]]
    return table, lines
