"""Measure C's finish table: the one-touch shot against receive-then-shoot, per bin of C's turn.

``finish_table_study`` draws ``arrangements`` random 1-2-3 arrangements
(``random_arrangement.random_arrangements``) from a generator seed that is *not* the
arrangements study's (``FIT_SEED``; the study's own seed is refused, so the table is never
measured on the arrangements it is judged on), runs K trials of each with C's finish forced to
each of ``finish_choice.FINISHES`` (B perpendicular), and counts successes per bin of C's turn
as the play itself computes it (``judgement["c_finish"]["c_turn_deg"]`` in the trial's decision:
from B's spot, C's spot and C's aim). It writes ``study/finish_table.json`` (a
``stp.finish_choice.FinishTable``: what the play loads; ``made`` says how it was measured) and
``study/finish_table.md``. Copy the JSON to ``src/sslcombo/data/finish_table.json`` to ship it.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

import numpy as np

from ..errors import ConfigError
from ..stp.finish_choice import FINISHES, FinishTable
from .arrangements_study import ARRANGEMENT_SEED, calibrate_plants
from .batch import RunOptions, prepare_scenarios, run_many
from .random_arrangement import random_arrangements
from .journal import code_hash
from .results import write_atomic, write_json
from .stats import rate

FIT_SEED = 2718  #: the generator seed of the table's arrangements by default (not the study's 1313)
ARRANGEMENTS = 40
TRIALS = 2
EDGES = (70.0, 80.0, 90.0, 100.0, 115.0, 130.0, 160.0)  #: [deg] bins of C's turn


def trial_turn(record: dict) -> float | None:
    """[deg] C's turn as the play computed it, from the trial's first 1-2-3 decision (None: not there)."""
    for d in (record.get("metrics") or {}).get("decisions") or ():
        f = d.get("c_finish")
        if d.get("branch") == "123" and isinstance(f, dict) and f.get("c_turn_deg") is not None:
            return float(f["c_turn_deg"])
    return None


def count(records_by_finish: dict, edges=EDGES) -> tuple[dict, dict, int]:
    """(successes, trials) per finish and bin from the trial records, and how many had no turn."""
    k = {f: [0] * (len(edges) - 1) for f in FINISHES}
    n = {f: [0] * (len(edges) - 1) for f in FINISHES}
    table = FinishTable(tuple(edges), k, n, {})
    missing = 0
    for fin, recs in records_by_finish.items():
        for r in recs:
            if r.get("cls") in (None, "error"):
                continue
            turn = trial_turn(r)
            if turn is None:
                missing += 1
                continue
            i = table.bin_of(turn)
            n[fin][i] += 1
            k[fin][i] += r["cls"] == "success"
    return k, n, missing


def markdown(table: FinishTable) -> str:
    m = table.made
    lines = [f"# C's finish table ({m.get('arrangements')} arrangements, generator seed {m.get('arrangement_seed')}, "
             f"{m.get('trials_per_arrangement')} trials each per finish, plant {m.get('plant')})", "",
             "| C's turn | one-touch | receive, then shoot | chosen |", "|---|---|---|---|"]
    from ..stp.finish_choice import choose

    for i, (lo, hi) in enumerate(zip(table.edges[:-1], table.edges[1:])):
        cells = []
        for f in FINISHES:
            k, n = table.success[f][i], table.trials[f][i]
            r = rate(k, n) if n else None
            cells.append(f"{k}/{n} = {100 * r['rate']:.0f} % ({100 * r['ci95'][0]:.0f}–{100 * r['ci95'][1]:.0f})"
                         if r else "–")
        lines.append(f"| {lo:g}–{hi:g}° | {cells[0]} | {cells[1]} | {choose(table, (lo + hi) / 2)[0]} |")
    lines += ["", f"Command: `{m.get('command')}`, code {m.get('code')}.", ""]
    return "\n".join(lines)


def finish_table_study(out: str | Path, opts: RunOptions, *, arrangements: int = ARRANGEMENTS,
                       arrangement_seed: int = FIT_SEED, command: str = "", backend=None, echo=print) -> FinishTable:
    """Run the trials, count them per bin of C's turn, write study/finish_table.{json,md}; the table."""
    if arrangement_seed == ARRANGEMENT_SEED:
        raise ConfigError(f"the finish table must not be measured on the arrangements study's own arrangements "
                          f"(seed {ARRANGEMENT_SEED}); give another --arrangement-seed")
    out = Path(out)
    trials = opts.trials or TRIALS
    o = replace(opts, trials=trials)
    arrs = random_arrangements(np.random.default_rng(arrangement_seed), arrangements)
    cells = {}
    for a in arrs:
        for fin in FINISHES:
            team = {**(a.extra.get("team") or {}), "c_finish": fin}
            cells[(a.name, fin)] = a.with_(b_control="perpendicular", name=f"{a.name}-{fin}",
                                           extra={**a.extra, "team": team})
    calibrate_plants(prepare_scenarios(list(cells.values()), o), trials, echo)
    sets, _, _ = run_many(list(cells.values()), out, o, backend=backend)
    by_finish: dict = {f: [] for f in FINISHES}
    for (_, fin), ts in zip(cells, sets):
        by_finish[fin] += ts.records
    k, n, missing = count(by_finish)
    first = sets[0].scenario
    table = FinishTable(EDGES, k, n, {
        "command": command, "code": code_hash(), "arrangements": arrangements, "arrangement_seed": arrangement_seed,
        "trials_per_arrangement": trials, "plant": first.plant, "plants": first.plants,
        "calibration": first.calibration or None, "engine": first.engine, "b_control": "perpendicular",
        "scenario_seed": first.seed, "trials_without_turn": missing})
    d = out / "study"
    write_json(table.to_dict(), d / "finish_table.json")
    write_atomic(d / "finish_table.md", markdown(table))
    return table
