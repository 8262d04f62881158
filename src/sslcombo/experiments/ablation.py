"""The ablation: from the paper's system (``ai = "paper-2006"``), our improvements switched on one
at a time, in each experiment and on random arrangements; how many points each one gains.

Rows (``ROWS``): ``paper-2006``; ``paper-2006`` plus one improvement of ``ai_presets.IMPROVEMENTS``;
``paper-2006`` with a calibration of each plant (``calibration = "auto"``); and ``ours`` (every
improvement, without calibration: Table 1's). Columns: the three experiments and ``random``, the
trials pooled over ``RANDOM_ARRANGEMENTS`` arrangements drawn from one seeded generator
(``random_arrangements``). In the experiments the play is forced and the robots stay on their
spots, so the pass test and the dominant region's arrival model decide nothing there: those two
rows run on the random arrangements only (the experiments' cells say so, they are not copied).

Everything runs on the plant of Table 1 (``table1.TABLE1_PLANT``) unless the options name one.
Writes ``study/ablation.json`` (``format: sslcombo-study``, ``rows`` with each cell's entry and
its gain over ``paper-2006`` in points) and ``study/ablation.md``.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from .. import __version__
from ..ai_presets import IMPROVEMENTS
from ..errors import ConfigError
from ..scenario import OpponentSpec, Placement, Scenario, load_scenario
from .arrangement import check_lines_clear, geometry, place_a, with_defence
from .batch import RunOptions, on_test_bed, run_many
from .montecarlo import summarise
from .results import document, entry, write_atomic, write_json
from .table1 import EXPERIMENTS, TABLE1_PLANT

STUDY_DIR = "study"
RANDOM_ARRANGEMENTS = 10  #: arrangements of the "random" column
RANDOM_SEED = 2006  #: the generator that draws them
ANGLE_RANGE = (20.0, 110.0)  #: [deg] redirect angle at B, drawn uniformly
DISTANCE_RANGE = (0.9, 2.1)  #: [m] pass A-B, drawn uniformly
BLOCK_AT = 0.45  #: [m] the shot blocker stands this far in front of A (its 0.18 m body covers the goal)
#: the improvements that only the selection uses (forced plays in the experiments do not)
SELECTION_ONLY = ("ball-aware-pass-test", "bang-bang-arrival")
COLUMNS = (*EXPERIMENTS, "random")

#: (row label, ai, calibration)
ROWS = (("paper-2006", "paper-2006", ""),
        *((f"+ {imp}", f"paper-2006+{imp}", "") for imp in IMPROVEMENTS),
        ("+ calibration", "paper-2006", "auto"),
        ("ours", "ours", ""))


def _block_shot(s: Scenario) -> Scenario:
    """``s`` with a robot that stands still ``BLOCK_AT`` in front of A on its line to the goal's
    centre, so that A has no shot and the selection has to pass (sec. 2.1's situation)."""
    a = np.array([s.attackers["A"].x, s.attackers["A"].y])
    u = s.field.their_goal - a
    p = a + BLOCK_AT * u / float(np.linalg.norm(u))
    opps = (*s.opponents, OpponentSpec("stationary", Placement(round(float(p[0]), 4), round(float(p[1]), 4), None)))
    out = s.with_(opponents=opps)
    check_lines_clear(out)
    return out


def random_arrangements(n: int = RANDOM_ARRANGEMENTS, seed: int = RANDOM_SEED) -> list[Scenario]:
    """``n`` arrangements: experiment 2's B, C and goalkeeper, A at a random redirect angle and
    pass distance, a defender beside the direct pass line A-C (``arrangement.with_defence``) and
    one blocking A's shot (``_block_shot``), the play chosen by the selection (``play = "auto"``),
    B in the perpendicular control. Draws that cannot be built (robots overlapping, a robot on a
    line) are drawn again. Every arrangement keeps experiment 2's seed, so it runs on the same
    plants (and their cached calibrations)."""
    base = load_scenario("experiment-2").with_(play="auto", b_control="perpendicular")
    rng = np.random.default_rng(seed)
    out: list[Scenario] = []
    for _ in range(50 * n):
        if len(out) == n:
            break
        angle, dist = float(rng.uniform(*ANGLE_RANGE)), float(rng.uniform(*DISTANCE_RANGE))
        try:
            s = place_a(base, round(angle, 1), round(dist, 2), name=f"random-{len(out)}")
            s = _block_shot(with_defence(s, goalie="stationary-goalie", interceptor=True, name=s.name))
        except ConfigError:
            continue
        out.append(s)
    if len(out) < n:
        raise ConfigError(f"could draw only {len(out)} of {n} random arrangements")
    return out


def _variant(s: Scenario, ai: str, calibration: str) -> Scenario:
    s = on_test_bed(s, calibration=calibration or None)
    return on_test_bed(s, ai=ai)


def ablation(out: str | Path, opts: RunOptions, *, backend=None, rows=ROWS,
             arrangements: int = RANDOM_ARRANGEMENTS) -> dict:
    """Run the ablation (``rows``, the first of which is the base the gains are counted from;
    ``arrangements`` random ones); writes study/ablation.json and .md; the document."""
    out = Path(out)
    trials = opts.trials or 100
    per_arr = max(1, math.ceil(trials / arrangements))
    base = replace(opts, ai=None, calibration=None, plant=opts.plant or TABLE1_PLANT, trials=None)
    exps = [on_test_bed(load_scenario(n), base.plant, base.plants, base.engine, None, None, base.vision)
            for n in EXPERIMENTS]
    arrs = [on_test_bed(s, base.plant, base.plants, base.engine, None, None, base.vision)
            for s in random_arrangements(arrangements)]
    cells: dict = {}  # (row, column) -> list of scenarios
    for label, ai, cal in rows:
        selection_only = any(ai.endswith(f"+{imp}") for imp in SELECTION_ONLY)
        for s in exps:
            if not selection_only:
                cells[(label, s.name.split("@")[0])] = [_variant(s, ai, cal).with_(trials=trials)]
        cells[(label, "random")] = [_variant(s, ai, cal).with_(trials=per_arr) for s in arrs]
    scenarios = [s for group in cells.values() for s in group]
    sets, workers, bname = run_many(scenarios, out, base, backend=backend)
    by_name = {ts.scenario.name: ts for ts in sets}
    out_rows = []
    base_rates: dict = {}
    for label, ai, cal in rows:
        row = {"row": label, "ai": ai, "calibration": cal, "cells": {}}
        for col in COLUMNS:
            group = cells.get((label, col))
            if group is None:
                row["cells"][col] = {"skipped": "the play is forced and the robots stay on their spots: "
                                                "no pass test or dominant region decides anything"}
                continue
            tss = [by_name[s.name] for s in group]
            summ = summarise([r for ts in tss for r in ts.records])
            cell = {"measured": {k: summ[k] for k in ("success", "trials", "rate", "ci95")},
                    "failures": summ["failures"], "errors": summ["errors"],
                    "scenarios": [ts.scenario.name for ts in tss]}
            if col != "random":
                e = entry(tss[0], root=out)
                cell["pass_criteria"] = e["pass_criteria"]
            else:
                cell["arrangements"] = [{"name": ts.scenario.name,
                                         "redirect_angle_deg": round(math.degrees(geometry(ts.scenario).redirect_angle), 1),
                                         "pass_ab": round(geometry(ts.scenario).pass_ab, 2),
                                         "success": ts.summary()["success"], "trials": ts.summary()["trials"]}
                                        for ts in tss]
            if label == rows[0][0]:
                base_rates[col] = summ["rate"]
            b = base_rates.get(col)
            cell["gain_points"] = None if b is None or summ["rate"] is None else 100.0 * (summ["rate"] - b)
            row["cells"][col] = cell
        out_rows.append(row)
    doc = {"format": "sslcombo-study", "version": 1, "sslcombo": __version__, "study": "ablation",
           "command": document([], workers=workers, backend=bname)["command"], "workers": workers,
           "backend": bname, "plant": base.plant, "vision": base.vision, "trials_per_experiment": trials,
           "trials_per_arrangement": per_arr, "arrangements": arrangements, "base": rows[0][0],
           "columns": list(COLUMNS), "rows": out_rows}
    d = out / STUDY_DIR
    write_json(doc, d / "ablation.json")
    write_atomic(d / "ablation.md", ablation_markdown(doc))
    return doc


def _fmt(cell: dict) -> str:
    if "skipped" in cell:
        return "n/a"
    m = cell["measured"]
    if m["rate"] is None:
        return f"no result ({cell.get('errors', 0)} errors)"
    g = cell.get("gain_points")
    gain = "" if g is None else f", {g:+.0f}"
    return f"{100 * m['rate']:.0f} % ({100 * m['ci95'][0]:.0f}–{100 * m['ci95'][1]:.0f}){gain}"


def ablation_markdown(doc: dict) -> str:
    """The ablation table: each cell's rate, its Wilson interval and its gain over paper-2006 [points]."""
    cols = doc["columns"]
    lines = [f"# Ablation: from the paper's 2006 system to ours (plant {doc['plant']})", "",
             "| from paper-2006 | " + " | ".join(cols) + " |", "|---|" + "---|" * len(cols)]
    for r in doc["rows"]:
        lines.append(f"| {r['row']} | " + " | ".join(_fmt(r["cells"][c]) for c in cols) + " |")
    lines += ["", f"Rates with 95 % Wilson intervals and the gain over paper-2006 in points; "
                  f"{doc['trials_per_experiment']} trials per experiment, random: "
                  f"{doc['trials_per_arrangement']} trials on each of {doc['arrangements']} arrangements. "
                  "n/a: the experiments force the play, so the selection's tests decide nothing there.",
              "", f"Command: `{doc['command']}`, sslcombo {doc['sslcombo']}.", ""]
    return "\n".join(lines)
