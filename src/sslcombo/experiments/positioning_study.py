"""``sslcombo study positioning``: the paper's triangle against the real-time search.

Random starting situations (``situations_positioning``, drawn from ``default_rng(seed)``; A with
the ball, B and C anywhere, a keeper and one or two field opponents), each played with the
1-2-3 shoot (``play = "123"``) four ways: ``positioning`` "triangle" (today's rules) or "search",
against the ``stationary`` defence (the paper's still keeper, still field robots) or the
``active`` one (an active keeper and an interceptor). The two positionings of a situation share
the episode seed. One trial per situation and cell (``single_trials``).

Per cell: the success rate (a goal from C's shot) with a Wilson 95 % interval; the expected goals
per attempt (xG): the success model's P(success) of the spots and kick speeds the team chose, as
the AI predicted them at the decision (the search's own rating; for the triangle the model
evaluated on the triangle's spots with the scenario's kick speeds); and the predicted against the
measured success in bins. The paired difference search - triangle per defence has a normal 95 %
interval over the situations.
"""

from __future__ import annotations

import math
from pathlib import Path

import numpy as np

from .. import __version__
from ..atomic import save_figure
from ..stp.success_features import features_123
from ..stp.success_model import load_success_model
from .results import document, write_atomic, write_json
from .single_trials import run_single_trials
from .situations_positioning import DEFENCES, SituationSpec, draw_situation, situation_scenario
from .stats import rate
from .success_fit import nan_free, reliability, scene_of

POSITIONINGS = ("triangle", "search")
STUDY_DIR = "study"


def study_scenarios(n: int, seed: int, spec: SituationSpec = SituationSpec()) -> list:
    """The study's scenarios: n situations x defences x positionings (the first k of n are the same for every n)."""
    rng = np.random.default_rng(seed)
    out = []
    for i in range(n):
        sit = draw_situation(rng, spec)
        ep_seed = int(np.random.SeedSequence(seed, spawn_key=(i,)).generate_state(1)[0])
        for defence in DEFENCES:
            for pos in POSITIONINGS:
                out.append(situation_scenario(sit, defence, name=f"pos-{i:04d}-{defence}-{pos}", seed=ep_seed,
                                              positioning=pos, play="123", spec=spec,
                                              extra={"situation_index": i, "defence": defence, "positioning": pos}))
    return out


def predicted(rec: dict, model) -> float | None:
    """The model's P(success) of the attempt the team chose (None: no 1-2-3 shoot was started)."""
    dec = [d for d in rec.get("decisions") or () if d.get("branch") == "123"]
    if not dec:
        return None
    d = dec[0]
    if "search" in d:
        return float(d["search"]["p_success"])
    cfg = dict(rec["config"])
    att = cfg["attackers"]
    scene, a = scene_of({**cfg, "attackers": {"A": att["A"], "B": d["b_spot"], "C": d["c_spot"]}})
    sp = cfg["speeds"]
    return float(model.predict("123", features_123(scene, a, d["b_spot"], d["c_spot"], sp["pass"], sp["redirect"]))[0])


def summarise(records, model) -> dict:
    """Cells (defence x positioning), paired differences, predicted vs measured."""
    cells, by = {}, {}
    for r in records:
        ex = r["extra"]
        by.setdefault((ex["defence"], ex["positioning"]), {})[ex["situation_index"]] = r
    for (defence, pos), rs in sorted(by.items()):
        ys = np.array([int(r["cls"] == "success") for r in rs.values()])
        ps = [predicted(r, model) for r in rs.values()]
        started = [p for p in ps if p is not None]
        fails = {}
        for r in rs.values():
            if r["cls"] != "success":
                fails[r["cls"]] = fails.get(r["cls"], 0) + 1
        pp = np.array([0.0 if p is None else p for p in ps])  # no attempt started: xG 0
        cells[f"{defence}/{pos}"] = {
            "defence": defence, "positioning": pos, **rate(int(ys.sum()), int(ys.size)), "trials": int(ys.size),
            "xg_per_attempt": float(pp.mean()), "attempts_started": len(started), "failures": fails,
            "calibration": reliability(pp, ys),
        }
    diffs = {}
    for defence in DEFENCES:
        t, s = by.get((defence, "triangle"), {}), by.get((defence, "search"), {})
        common = sorted(set(t) & set(s))
        if not common:
            continue
        d = np.array([int(s[i]["cls"] == "success") - int(t[i]["cls"] == "success") for i in common], dtype=float)
        half = 1.96 * d.std(ddof=1) / math.sqrt(d.size) if d.size > 1 else math.nan
        diffs[defence] = {"situations": int(d.size), "search_minus_triangle": float(d.mean()),
                          "ci95": [float(d.mean() - half), float(d.mean() + half)]}
    return {"cells": cells, "paired": diffs}


def plot_study(summary: dict, path: Path, title: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.5))
    colours = {"triangle": "#66bb6a", "search": "#29b6f6"}
    for i, defence in enumerate(DEFENCES):
        for j, pos in enumerate(POSITIONINGS):
            c = summary["cells"].get(f"{defence}/{pos}")
            if c is None:
                continue
            x = i + (j - 0.5) * 0.35
            lo, hi = c["ci95"]
            ax.bar(x, c["rate"], 0.33, color=colours[pos], label=pos if i == 0 else None)
            ax.errorbar(x, c["rate"], yerr=[[c["rate"] - lo], [hi - c["rate"]]], color="black", capsize=4)
            ax.plot(x, c["xg_per_attempt"], "D", color="#d81b60", ms=7, label="model xG per attempt" if i == j == 0 else None)
            ax.text(x, 0.02, f"{c['count']}/{c['trials']}", ha="center", fontsize=8)
    ax.set_xticks(range(len(DEFENCES)), ["stationary keeper\n(+ still field robots)", "active keeper\n+ interceptor"])
    ax.set_ylabel("success rate (95 % Wilson CI)")
    ax.set_ylim(0, 1)
    ax.legend(fontsize=8)
    ax.set_title(title, fontsize=9)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)


def _pct(x):
    return f"{100 * x:.0f}"


def markdown(doc: dict) -> str:
    lines = ["# Positioning: the paper's triangle against the real-time search", "",
             f"{doc['situations']} random situations (seed {doc['seed']}), one 1-2-3 shoot per situation and cell.", "",
             "| defence | positioning | success (95 % CI) | xG per attempt (model) | 1-2-3 started | failures |",
             "|---|---|---|---|---|---|"]
    for c in doc["cells"].values():
        lines.append(f"| {c['defence']} | {c['positioning']} | {c['count']}/{c['trials']} = {_pct(c['rate'])} % "
                     f"({_pct(c['ci95'][0])}–{_pct(c['ci95'][1])}) | {c['xg_per_attempt']:.2f} | "
                     f"{c['attempts_started']} | " + ", ".join(f"{k} {v}" for k, v in sorted(c["failures"].items())) + " |")
    lines += ["", "Paired difference (search - triangle, same situation and episode seed):", ""]
    for defence, d in doc["paired"].items():
        lines.append(f"- {defence}: {100 * d['search_minus_triangle']:+.0f} points "
                     f"(95 % CI {100 * d['ci95'][0]:+.0f} to {100 * d['ci95'][1]:+.0f}), {d['situations']} situations")
    lines += ["", "Predicted (model) against measured success, by bins of the predicted P:", ""]
    for c in doc["cells"].values():
        bins = "; ".join(f"P {b['lo']:.1f}-{b['hi']:.1f}: predicted {b['predicted']:.2f}, measured "
                         f"{b['success']}/{b['n']}" for b in c["calibration"])
        lines.append(f"- {c['defence']}/{c['positioning']}: {bins}")
    lines += ["", f"Command: `{doc['command']}`; sslcombo {doc['sslcombo']}; code {', '.join(doc['code'])}", ""]
    return "\n".join(lines)


def positioning_study(out: str | Path, situations: int, seed: int, *, workers: int = 1, backend: str = "local",
                      progress: bool = False, spec: SituationSpec = SituationSpec()) -> dict:
    """Run (or resume) the study; writes ``<out>/study/positioning.{json,md,png}``."""
    out = Path(out)
    scen = study_scenarios(situations, seed, spec)
    d = out / STUDY_DIR
    records, errors = run_single_trials(scen, d / "positioning" / f"trials-seed{seed}.jsonl", workers=workers,
                                        backend=backend, progress=progress)
    model = load_success_model()
    summary = summarise(records, model)
    meta = document([], workers=workers, backend=backend)
    doc = nan_free({"format": "sslcombo-study", "version": 1, "study": "positioning", "sslcombo": __version__,
                    "command": meta["command"], "date": meta["date"], "seed": seed, "situations": situations,
                    "trials": len(records), "errors": errors, "model": model.meta.get("data"),
                    "model_command": model.meta.get("command"),
                    "code": sorted({r.get("code") for r in records if r.get("code")}), **summary})
    write_json(doc, d / "positioning.json")
    write_atomic(d / "positioning.md", markdown(doc))
    plot_study(summary, d / "positioning.png",
               f"1-2-3 shoot from {situations} random situations (seed {seed}): triangle vs search")
    return doc
