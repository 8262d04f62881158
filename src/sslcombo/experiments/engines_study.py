"""The cross-engine study: experiments 1-3 on every test bed the AI does not know (issue 12).

Test beds: our MuJoCo simulator on each plant profile (``exact``: the plant equals the AI's
nominal models; ``varied``: a plant drawn per plant seed from published ranges; ``grsim-like``
and ``rsim-like``: those engines' kicker and ball), and rSim itself (``engine = "rsim"``). The
AI is the same everywhere and is built from nominal models only. Each cell reports the success
rate with its Wilson interval, the failures by class, the median absolute redirect error at B
(B's ball against its aim line to C) and, on drawn plants, the spread of the rate between plants.

Writes ``OUT/study/engines.json`` and ``engines.md``.
"""

from __future__ import annotations

import statistics
from collections import defaultdict
from dataclasses import replace
from pathlib import Path

from ..scenario import load_scenario
from .batch import RunOptions, on_test_bed, run_many
from .results import document, entry, write_atomic, write_json
from .table1 import EXPERIMENTS

STUDY_DIR = "study"
#: (label, plant profile, engine) of each test bed, in the table's column order
TEST_BEDS = (("mujoco exact", "exact", "mujoco"), ("mujoco varied", "varied", "mujoco"),
             ("mujoco grsim-like", "grsim-like", "mujoco"), ("mujoco rsim-like", "rsim-like", "mujoco"),
             ("rsim", "exact", "rsim"))


def redirect_error(records) -> dict | None:
    """Median and quartiles [deg] of |B's redirect error| over the trials where B kicked."""
    errs = sorted(abs(r["metrics"]["redirect_error_deg"]) for r in records
                  if isinstance(r.get("metrics"), dict) and isinstance(r["metrics"].get("redirect_error_deg"), (int, float)))
    if not errs:
        return None
    q = statistics.quantiles(errs, n=4) if len(errs) > 1 else [errs[0]] * 3
    return {"median": statistics.median(errs), "q1": q[0], "q3": q[2], "n": len(errs)}


def plant_spread(records) -> dict | None:
    """Per-plant success rates (plants with >= 5 trials): min, median, max and how many plants."""
    by = defaultdict(list)
    for r in records:
        if r.get("plant_index") is not None and r.get("cls") != "error":
            by[r["plant_index"]].append(r.get("cls") == "success")
    rates = sorted(sum(v) / len(v) for v in by.values() if len(v) >= 5)
    if not rates:
        return None
    return {"plants": len(rates), "min": rates[0], "median": statistics.median(rates), "max": rates[-1]}


def _pct(x) -> str:
    return "–" if x is None else f"{100 * x:.0f}"


def _cell(e: dict) -> str:
    m = e["measured"]
    if m["rate"] is None:
        return "no result"
    lo, hi = m["ci95"]
    s = f"{_pct(m['rate'])} % ({_pct(lo)}–{_pct(hi)}), {m['success']}/{m['trials']}"
    r = e.get("redirect_error_abs_deg")
    if r:
        s += f"; B err {r['median']:.1f}°"
    p = e.get("plant_spread")
    if p:
        s += f"; plants {_pct(p['min'])}–{_pct(p['max'])} %"
    return s


def engines(out: str | Path, opts: RunOptions, *, backend=None, rsim_trials: int | None = None,
            beds: tuple = TEST_BEDS) -> dict:
    """Run the study; ``rsim_trials`` (default: ``opts.trials``) trials per experiment on rSim."""
    out = Path(out)
    cells = {}
    for n in EXPERIMENTS:
        base = load_scenario(n)
        for label, plant, engine in beds:
            cells[(n, label)] = on_test_bed(base, plant=plant, plants=opts.plants, engine=engine,
                                            calibration=opts.calibration)
    sets = {}
    workers, bname = 1, "local"
    opts = replace(opts, plant=None, plants=None, engine=None, calibration=None)  # each cell names its own test bed
    for engine in sorted({c.engine for c in cells.values()}):
        group = [s for s in cells.values() if s.engine == engine]
        o = opts if engine == "mujoco" or rsim_trials is None else replace(opts, trials=rsim_trials)
        got, workers, bname = run_many(group, out, o, backend=backend)
        sets.update({ts.scenario.name: ts for ts in got})
    entries = []
    for (n, label), s in cells.items():
        ts = sets[s.name]
        e = entry(ts, root=out)
        e.update(experiment=n, test_bed=label, plant=s.plant, engine=s.engine,
                 redirect_error_abs_deg=redirect_error(ts.records), plant_spread=plant_spread(ts.records))
        entries.append(e)
    doc = document(entries, workers=workers, backend=bname, study="engines")
    labels = [b[0] for b in beds]
    by = {(e["experiment"], e["test_bed"]): e for e in entries}
    lines = ["# The same AI on test beds it does not know", "",
             "| Experiment | " + " | ".join(labels) + " |", "|---|" + "---|" * len(labels)]
    for n in EXPERIMENTS:
        lines.append(f"| {n} | " + " | ".join(_cell(by[(n, b)]) for b in labels) + " |")
    lines += ["", "Success rate, 95 % Wilson interval, goals/trials; B err: median |redirect error| at B "
              "(B's ball against its aim line to C); plants: the lowest and highest rate of the drawn plants.",
              "", "Failures by class:", ""]
    for e in entries:
        lines.append(f"- {e['name']}: " + (", ".join(f"{k} {v}" for k, v in e["failures"].items() if v) or "none"))
    lines += ["", f"Command: `{doc['command']}`  ", f"sslcombo {doc['sslcombo']}, {doc['date']}.", ""]
    d = out / STUDY_DIR
    write_json(doc, d / "engines.json")
    write_atomic(d / "engines.md", "\n".join(lines))
    return doc

