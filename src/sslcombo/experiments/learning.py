"""The learning curve of online adaptation: success per window of consecutive episodes, per plant.

``learning_curve`` runs a scenario (experiment 3 by default) on ``plants`` drawn plants that the
AI does not know (default 4 of ``varied``, so that both kinds of its ball, spin kept and spin
reset, are in), ``episodes`` consecutive episodes on each: once with online adaptation from the
nominal models (``--adapt``: trials in order, the state carried per plant, a fresh adaptation
file in the study folder), and once with the nominal models and the same trial seeds on the same
plants (the baseline, in the same run). Trial ``j * plants + k`` is episode ``j`` on plant ``k``.

For each of the two: the success rate per window of ``window`` episodes on each plant, and the
mean over the plants (the windows pooled: every plant has the same number of episodes in a
window), with 95 % Wilson intervals; each plant is named by what the simulator drew for it (read
from the trial records after the run, never by the AI). ``study/learning.json`` (``curves``: the
means; ``per_plant``; ``reached``: the first window whose mean is at least ``TARGET``), ``.md`` and
``.png``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from .. import atomic
from ..scenario import load_scenario
from .batch import RunOptions, run_many
from .results import document, entry, write_atomic, write_json
from .stats import rate

STUDY_DIR = "study"
TARGET = 0.8  #: issue 13: adaptation alone reaches 80 % per window
PLANTS = 4  #: plants by default


def windows(records, plants: int, window: int, plant: int | None = None) -> list[dict]:
    """Success per window: episode ``j`` on its plant is trial ``j * plants + k``; records of errors
    are left out; ``plant``: only the trials of plant ``k`` (None: all plants pooled)."""
    by_window: dict[int, list[bool]] = {}
    for r in records:
        if r.get("cls") == "error" or (plant is not None and r["trial"] % plants != plant):
            continue
        by_window.setdefault((r["trial"] // plants) // window, []).append(r["cls"] == "success")
    out = []
    for w in sorted(by_window):
        ok = by_window[w]
        r = rate(sum(ok), len(ok))
        out.append({"x": (w + 1) * window, "episodes": [w * window + 1, (w + 1) * window], "success": r["count"],
                    "trials": len(ok), "rate": r["rate"], "ci95": r["ci95"]})
    return out


def plant_label(records, plants: int, k: int) -> str:
    """``plant k (spin kept, tangential 0.88)``: what the simulator drew for plant ``k`` (from the records)."""
    for r in records:
        p = (r.get("metrics") or {}).get("plant") if r["trial"] % plants == k else None
        if isinstance(p, dict) and isinstance(p.get("redirect"), dict):
            red = p["redirect"]
            spin = "spin kept" if red.get("keep_spin") else "spin reset"
            return f"plant {k} ({spin}, normal {red.get('normal_damping', 0):.2f}, tangential {red.get('tangential_keep', 0):.2f})"
    return f"plant {k}"


def reached(curve: list[dict], target: float = TARGET) -> dict | None:
    """The first window whose rate is at least ``target`` (None: none)."""
    return next(({"episodes": p["episodes"], "rate": p["rate"]} for p in curve if p["rate"] >= target), None)


def plot(curves: dict, per_plant: dict, labels: list[str], path: Path, title: str, window: int) -> Path:
    """Each plant's curve (thin; solid adapting, dashed nominal) and the means with their 95 % intervals."""
    import numpy as np
    from matplotlib.figure import Figure

    fig = Figure(figsize=(8.0, 4.8), dpi=110)
    ax = fig.add_subplot()
    for k, label in enumerate(labels):
        for name, style in (("online adaptation", "-"), ("nominal models", "--")):
            pts = per_plant[name][k]
            ax.plot([p["x"] for p in pts], [100 * p["rate"] for p in pts], style, color=f"C{k}", lw=1, alpha=0.7,
                    label=label if name == "online adaptation" else None)
    for name, colour, style in (("online adaptation", "black", "-"), ("nominal models", "grey", "--")):
        pts = curves[name]
        x = np.array([p["x"] for p in pts], dtype=float)
        y = np.array([100 * p["rate"] for p in pts])
        err = [y - np.array([100 * p["ci95"][0] for p in pts]), np.array([100 * p["ci95"][1] for p in pts]) - y]
        ax.errorbar(x, y, yerr=err, fmt="o" + style, color=colour, lw=2.2, capsize=3, label=f"mean, {name} (95 % CI)")
    ax.axhline(100 * TARGET, color="red", ls=":", lw=1)
    ax.set_ylim(-3, 103)
    ax.set_xlabel(f"episodes on each plant (windows of {window}); thin: each plant, solid adapting, dashed nominal")
    ax.set_ylabel("success rate [%]")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=7, loc="upper center", bbox_to_anchor=(0.5, -0.14), ncol=2)
    ax.set_title(title, fontsize=9)
    return atomic.save_figure(fig, path, bbox_inches="tight")


def _cell(p: dict) -> str:
    return f"{100 * p['rate']:.0f} % ({100 * p['ci95'][0]:.0f}–{100 * p['ci95'][1]:.0f}), {p['success']}/{p['trials']}"


def markdown(doc: dict, scenario: str) -> str:
    """The means per window, then each plant's rates per window."""
    curves, per_plant = doc["curves"], doc["per_plant"]
    lines = [f"# Learning curve: {scenario} on {doc['plants']} {doc['plant']} plant(s), {doc['episodes']} "
             f"consecutive episodes each", "", "Mean over the plants (windows pooled):", "",
             "| Episodes | nominal models | online adaptation |", "|---|---|---|"]
    for a, b in zip(curves["nominal models"], curves["online adaptation"]):
        lines.append(f"| {a['episodes'][0]}–{a['episodes'][1]} | {_cell(a)} | {_cell(b)} |")
    r = doc["reached"]
    lines += ["", f"First window at ≥ {100 * TARGET:.0f} % (mean, online adaptation): "
                  + (f"episodes {r['episodes'][0]}–{r['episodes'][1]} ({100 * r['rate']:.0f} %)" if r else "none"), "",
              "Each plant (online adaptation / nominal models, % per window):", "",
              "| Plant | " + " | ".join(f"{p['episodes'][0]}–{p['episodes'][1]}" for p in curves["nominal models"]) + " |",
              "|---|" + "---|" * len(curves["nominal models"])]
    for k, label in enumerate(doc["plant_labels"]):
        ad, no = per_plant["online adaptation"][k], per_plant["nominal models"][k]
        lines.append(f"| {label} | " + " | ".join(f"{100 * a['rate']:.0f} / {100 * b['rate']:.0f}"
                                                   for a, b in zip(ad, no)) + " |")
    lines += ["", "Rates with 95 % Wilson intervals.", "", f"Command: `{doc['command']}`, code {doc['code']}.", ""]
    return "\n".join(lines)


def learning_curve(out: str | Path, opts: RunOptions, *, scenario: str = "experiment-3", plant: str = "varied",
                   plants: int = PLANTS, episodes: int = 200, window: int = 25, backend=None) -> dict:
    """Adapting vs nominal over ``episodes`` consecutive episodes on each of ``plants`` plants."""
    out = Path(out)
    d = out / STUDY_DIR
    base = load_scenario(scenario)
    o = replace(opts, trials=episodes * plants, plant=plant, plants=plants)
    adapt_file = d / f"learning-{plant}-adapt.json"
    if opts.fresh:
        adapt_file.unlink(missing_ok=True)
    (nominal,), workers, bname = run_many([base], out, replace(o, adapt=None), backend=backend)
    (adapting,), _, _ = run_many([base], out, replace(o, adapt=str(adapt_file)), backend=backend)
    runs = {"nominal models": nominal.records, "online adaptation": adapting.records}
    curves = {name: windows(recs, plants, window) for name, recs in runs.items()}
    per_plant = {name: [windows(recs, plants, window, k) for k in range(plants)] for name, recs in runs.items()}
    labels = [plant_label(nominal.records, plants, k) for k in range(plants)]
    entries = [entry(nominal, root=out), entry(adapting, root=out)]
    doc = document(entries, workers=workers, backend=bname, study="learning", scenario=scenario, plant=plant,
                   plants=plants, episodes=episodes, window=window, target=TARGET, curves=curves,
                   per_plant=per_plant, plant_labels=labels, reached=reached(curves["online adaptation"]),
                   reached_per_plant=[reached(c) for c in per_plant["online adaptation"]])
    d.mkdir(parents=True, exist_ok=True)
    plot(curves, per_plant, labels, d / "learning.png", f"{scenario} on {plants} {plant} plants the AI does not know: "
         f"online adaptation from the nominal models\nvs the nominal models (same plants and seeds); dotted: "
         f"{100 * TARGET:.0f} %", window)
    write_json(doc, d / "learning.json")
    write_atomic(d / "learning.md", markdown(doc, scenario))
    return doc
