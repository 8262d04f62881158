"""The 1-2-3 shoot on random arrangements: B's two controls on arrangements the repo does not ship.

``arrangements_study`` draws ``arrangements`` arrangements from one seeded generator
(``random_arrangement.random_arrangements``: redirect angle at B 20-110 deg, legs 0.8-2.5 m,
Division A and B fields, a goalkeeper standing still), runs K trials of each with B's
``perpendicular`` and its ``along-pass-line`` control on the plant the options name, and
writes ``study/arrangements.json`` (``format: sslcombo-results``: one entry per arrangement and
control, plus ``summary``: the success over all trials and per bin of the redirect angle, of
each leg, of C's one-touch turn and of the field, each with its 95 % Wilson interval, and the
``worst`` arrangements), ``.md`` and ``.png`` (success against the angle and the legs).

Every arrangement keeps experiment 3's scenario seed (``--seed`` replaces it), so trial i of
every arrangement runs on plant i % plants: with ``--calibration auto`` each plant is
calibrated once per field before the trials (``calibrate_plants``), then read from the cache.
The trials are journaled under ``runs/`` like every study's, so an interrupted study resumes.
"""

from __future__ import annotations

import math
from dataclasses import replace
from pathlib import Path

import numpy as np

from .. import atomic
from ..scenario import B_CONTROLS
from .arrangement import geometry
from .batch import RunOptions, prepare_scenarios, run_many
from .montecarlo import summarise
from .random_arrangement import (ANGLE_RANGE, C_TURN_RANGE, FIELDS, LEG_RANGE, SHOT_BEARING_DEG, SHOT_RANGE,
                                 random_arrangements)
from .results import document, entry, write_atomic, write_json
from .stats import rate
from .trials import trial_plant

STUDY_DIR = "study"
ARRANGEMENTS = 40  #: arrangements drawn by default
TRIALS = 10  #: trials per arrangement and control by default
ARRANGEMENT_SEED = 1313  #: the generator's seed by default (not a seed of any shipped scenario)
WORST = 8  #: arrangements listed as the worst
#: bin edges: [deg] redirect angle at B, [m] legs, [deg] C's one-touch turn
BINS = {"redirect_angle_deg": (20.0, 50.0, 80.0, 110.0), "pass_ab": (0.8, 1.37, 1.93, 2.5),
        "pass_bc": (0.8, 1.37, 1.93, 2.5), "c_turn_deg": (70.0, 100.0, 130.0, 160.0)}


def arrangement_geometry(s) -> dict:
    """The measured geometry of an arrangement (degrees and metres, rounded)."""
    g = geometry(s)
    return {"field": s.field_name, "redirect_angle_deg": round(math.degrees(g.redirect_angle), 2),
            "pass_ab": round(g.pass_ab, 3), "pass_bc": round(g.pass_bc, 3), "shot": round(g.shot, 3),
            "c_turn_deg": round(math.degrees(g.c_turn), 1)}


def calibrate_plants(scenarios, trials: int, echo=print) -> int:
    """Make (or read from the cache) the calibration of every plant the trials of ``scenarios``
    (as ``batch.prepare_scenarios`` gives them) run on, one after the other; returns how many."""
    from ..runner.episode import scenario_calibration

    beds: dict = {}
    for s in scenarios:
        if s.calibration != "auto":
            continue
        for i in range(trials):
            _, seed = trial_plant(s, i)
            beds.setdefault((s.engine, s.plant, seed, s.field_name, s.profile), (s, seed))
    for k, (s, seed) in enumerate(beds.values()):
        echo(f"calibration {k + 1}/{len(beds)}: {s.engine} {s.plant} plant seed {seed} on {s.field_name} "
             f"(made once, then cached)")
        scenario_calibration(s, seed)
    return len(beds)


def _binned(points: list[dict], key: str, edges) -> list[dict]:
    out = []
    for lo, hi in zip(edges[:-1], edges[1:]):
        last = hi == edges[-1]
        sel = [p for p in points if lo <= p["geometry"][key] < hi or (last and p["geometry"][key] == hi)]
        out.append(_pooled(sel) | {"bin": [lo, hi], "arrangements": len(sel)})
    return out


def _pooled(points: list[dict]) -> dict:
    k = sum(p["success"] for p in points)
    n = sum(p["trials"] for p in points)
    r = rate(k, n) if n else {"rate": None, "ci95": None}
    return {"success": k, "trials": n, "rate": r["rate"], "ci95": r["ci95"]}


def per_plant(sets, plants: int) -> dict:
    """Per control: the success on each drawn plant (trial i on plant i % plants), named by what the
    simulator drew for it (``learning.plant_label``, from the records after the run)."""
    from .learning import plant_label

    out: dict = {}
    for ts in sets:
        d = out.setdefault(ts.scenario.b_control, {})
        for r in ts.records:
            if r.get("cls") == "error" or r.get("plant_index") is None:
                continue
            k = r["plant_index"]
            cell = d.setdefault(k, {"plant": plant_label(ts.records, plants, k), "success": 0, "trials": 0})
            cell["success"] += r["cls"] == "success"
            cell["trials"] += 1
    return {mode: [{**c, **{k: v for k, v in rate(c["success"], c["trials"]).items() if k != "count"}}
                   for _, c in sorted(d.items())] for mode, d in out.items()}


def summary(points: list[dict]) -> dict:
    """Per control: the success over all trials, per bin (``BINS``) and per field; the worst arrangements."""
    out = {}
    for mode in dict.fromkeys(p["b_control"] for p in points):  # in the order of the study's controls
        pts = [p for p in points if p["b_control"] == mode and p["trials"]]
        rates = [p["success"] / p["trials"] for p in pts]
        out[mode] = {
            "all": _pooled(pts) | {"arrangements": len(pts),
                                  "mean_of_arrangements": float(np.mean(rates)) if rates else None},
            "bins": {key: _binned(pts, key, edges) for key, edges in BINS.items()},
            "fields": {f: _pooled([p for p in pts if p["geometry"]["field"] == f]) for f in FIELDS},
            "worst": [{k: p[k] for k in ("arrangement", "success", "trials", "rate", "failures", "geometry")}
                      for p in sorted(pts, key=lambda p: (p["rate"], p["arrangement"]))[:WORST]],
        }
    return out


def _cell(d: dict) -> str:
    if d["rate"] is None:
        return "–"
    return f"{100 * d['rate']:.0f} % ({100 * d['ci95'][0]:.0f}–{100 * d['ci95'][1]:.0f}), {d['success']}/{d['trials']}"


def markdown(doc: dict) -> str:
    """The study's tables: overall and per bin for each control, and the worst arrangements."""
    summ = doc["summary"]
    modes = list(summ)
    labels = {"redirect_angle_deg": ("redirect angle at B", "°"), "pass_ab": ("leg A-B", " m"),
              "pass_bc": ("leg B-C", " m"), "c_turn_deg": ("C's one-touch turn", "°")}
    lines = [f"# The 1-2-3 shoot on {doc['arrangements']} random arrangements (plant {doc['plant']}, "
             f"calibration {doc['calibration'] or 'none'})", "",
             f"{doc['trials_per_arrangement']} trials per arrangement and control; generator seed "
             f"{doc['arrangement_seed']}; fields {', '.join(FIELDS)}. Rates with 95 % Wilson intervals over the "
             f"pooled trials.", "", "| | " + " | ".join(f"B {m}" for m in modes) + " |", "|---|" + "---|" * len(modes),
             "| all | " + " | ".join(_cell(summ[m]["all"]) for m in modes) + " |"]
    for f in FIELDS:
        lines.append(f"| field {f} | " + " | ".join(_cell(summ[m]["fields"][f]) for m in modes) + " |")
    plants = {m: summ[m].get("plants") or [] for m in modes}
    for i, c in enumerate(plants[modes[0]]):
        lines.append(f"| {c['plant']} | " + " | ".join(_cell(plants[m][i]) if i < len(plants[m]) else "–"
                                                       for m in modes) + " |")
    for key, (label, unit) in labels.items():
        for i, b in enumerate(summ[modes[0]]["bins"][key]):
            lo, hi = b["bin"]
            lines.append(f"| {label} {lo:g}–{hi:g}{unit} ({b['arrangements']} arr.) | "
                         + " | ".join(_cell(summ[m]["bins"][key][i]) for m in modes) + " |")
    for m in modes:
        lines += ["", f"Worst arrangements with B {m}:", "",
                  "| arrangement | success | angle at B | A-B | B-C | shot | C's turn | failures |",
                  "|---|---|---|---|---|---|---|---|"]
        for w in summ[m]["worst"]:
            g = w["geometry"]
            fails = ", ".join(f"{k} {v}" for k, v in w["failures"].items() if v) or "–"
            lines.append(f"| {w['arrangement']} ({g['field']}) | {w['success']}/{w['trials']} | "
                         f"{g['redirect_angle_deg']:.0f}° | {g['pass_ab']:.2f} m | {g['pass_bc']:.2f} m | "
                         f"{g['shot']:.2f} m | {g['c_turn_deg']:.0f}° | {fails} |")
    lines += ["", f"Command: `{doc['command']}`, sslcombo {doc['sslcombo']}, code {doc['code']}.", ""]
    return "\n".join(lines)


def plot(points: list[dict], summ: dict, path: Path, title: str) -> Path:
    """Success against the redirect angle, leg A-B and leg B-C: each arrangement a dot, each bin
    its pooled rate with the Wilson interval, one colour per control."""
    from matplotlib.figure import Figure

    fig = Figure(figsize=(13.0, 4.2), dpi=100)
    axes = fig.subplots(1, 3, sharey=True)
    for ax, (key, label) in zip(axes, (("redirect_angle_deg", "redirect angle at B [deg]"),
                                       ("pass_ab", "leg A-B [m]"), ("pass_bc", "leg B-C [m]"))):
        for i, mode in enumerate(summ):
            colour = f"C{i}"
            pts = [p for p in points if p["b_control"] == mode and p["trials"]]
            ax.scatter([p["geometry"][key] for p in pts], [100 * p["rate"] for p in pts], s=14, alpha=0.45,
                       color=colour, marker="o" if i == 0 else "s")
            bins = [b for b in summ[mode]["bins"][key] if b["rate"] is not None]
            edges = BINS[key]
            shift = (i - (len(summ) - 1) / 2) * 0.02 * (edges[-1] - edges[0])  # side by side
            x = np.array([(b["bin"][0] + b["bin"][1]) / 2 + shift for b in bins])
            y = np.array([100 * b["rate"] for b in bins])
            err = [y - np.array([100 * b["ci95"][0] for b in bins]), np.array([100 * b["ci95"][1] for b in bins]) - y]
            ax.errorbar(x, y, yerr=err, color=colour, marker="D", capsize=4, lw=2, label=f"B {mode} (bins, 95 % CI)")
        ax.axhline(85, color="grey", ls=":", lw=1)
        ax.set_xlabel(label)
        ax.set_ylim(-3, 103)
        ax.grid(alpha=0.3)
    axes[0].set_ylabel("success rate [%] (dots: arrangements)")
    axes[0].legend(fontsize=8, loc="lower left")
    fig.suptitle(title, fontsize=10)
    return atomic.save_figure(fig, path, bbox_inches="tight")


def arrangements_study(out: str | Path, opts: RunOptions, *, arrangements: int = ARRANGEMENTS,
                       arrangement_seed: int = ARRANGEMENT_SEED, controls=B_CONTROLS, backend=None,
                       echo=print) -> dict:
    """Draw the arrangements, run them with each of ``controls``, write study/arrangements.*; the document."""
    out = Path(out)
    trials = opts.trials or TRIALS
    o = replace(opts, trials=trials)
    arrs = random_arrangements(np.random.default_rng(arrangement_seed), arrangements)
    cells = {(a.name, m): a.with_(b_control=m, name=f"{a.name}-{m}") for a in arrs for m in controls}
    calibrate_plants(prepare_scenarios(list(cells.values()), o), trials, echo)
    sets, workers, bname = run_many(list(cells.values()), out, o, backend=backend)
    entries, points = [], []
    for ((arr, mode), s), ts in zip(cells.items(), sets):
        e = entry(ts, root=out)
        m = summarise(ts.records)
        geo = arrangement_geometry(s)
        entries.append({**e, "arrangement": arr, "b_control": mode, "geometry": geo})
        points.append({"arrangement": arr, "b_control": mode, "geometry": geo, "success": m["success"],
                       "trials": m["trials"], "rate": m["rate"], "failures": m["failures"]})
    summ = summary(points)
    first = sets[0].scenario
    for mode, cells in per_plant(sets, first.plants).items():
        summ[mode]["plants"] = cells
    doc = document(entries, workers=workers, backend=bname, study="arrangements", arrangements=arrangements,
                   arrangement_seed=arrangement_seed, trials_per_arrangement=trials, plant=first.plant,
                   plants=first.plants, engine=first.engine, calibration=first.calibration, scenario_seed=first.seed,
                   generator={"fields": list(FIELDS), "redirect_angle_deg": list(ANGLE_RANGE),
                              "legs_m": list(LEG_RANGE), "shot_m": list(SHOT_RANGE),
                              "shot_bearing_deg": SHOT_BEARING_DEG, "c_turn_deg": list(C_TURN_RANGE),
                              "keeper": "stationary-goalie"},
                   summary=summ)
    d = out / STUDY_DIR
    write_json(doc, d / "arrangements.json")
    write_atomic(d / "arrangements.md", markdown(doc))
    cal = f", calibrated ({first.calibration})" if first.calibration else ", nominal models"
    plot(points, summ, d / "arrangements.png",
         f"1-2-3 shoot on {arrangements} random arrangements ({', '.join(FIELDS)}), {trials} trials each, "
         f"plant {first.plant}{cal}; dotted: 85 %")
    return doc
