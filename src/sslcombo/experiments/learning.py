"""The learning curve of online adaptation: success per window of consecutive episodes.

``learning_curve`` runs a scenario (experiment 3 by default) on drawn plants that the AI does
not know, ``plants`` of them, ``episodes`` consecutive episodes on each: once with online
adaptation from the nominal models (``--adapt``: trials in order, the state carried per plant,
a fresh adaptation file in the study folder), and once with the nominal models and the same
trial seeds on the same plants (the baseline, in the same run). The success rate per window of
``window`` episodes (episode number counted on each plant, windows pooled over the plants, 95 %
Wilson intervals) goes to ``study/learning.json``, ``.md`` and ``.png``.
"""

from __future__ import annotations

from dataclasses import replace
from pathlib import Path

from ..scenario import load_scenario
from .batch import RunOptions, run_many
from .figures import plot_sweep
from .results import document, entry, write_atomic, write_json
from .stats import rate

STUDY_DIR = "study"


def windows(records, plants: int, window: int) -> list[dict]:
    """Success per window: episode ``j`` on its plant is trial ``j * plants + k``; records of errors are left out."""
    by_window: dict[int, list[bool]] = {}
    for r in records:
        if r.get("cls") == "error":
            continue
        by_window.setdefault((r["trial"] // plants) // window, []).append(r["cls"] == "success")
    out = []
    for w in sorted(by_window):
        ok = by_window[w]
        r = rate(sum(ok), len(ok))
        out.append({"x": (w + 1) * window, "episodes": [w * window + 1, (w + 1) * window], "success": r["count"],
                    "trials": len(ok), "rate": r["rate"], "ci95": r["ci95"]})
    return out


def learning_curve(out: str | Path, opts: RunOptions, *, scenario: str = "experiment-3", plant: str = "varied",
                   plants: int = 1, episodes: int = 200, window: int = 25, backend=None) -> dict:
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
    curves = {"nominal models": windows(nominal.records, plants, window),
              "online adaptation": windows(adapting.records, plants, window)}
    entries = [entry(nominal, root=out), entry(adapting, root=out)]
    doc = document(entries, workers=workers, backend=bname, study="learning", plant=plant, plants=plants,
                   episodes=episodes, window=window, curves=curves)
    d.mkdir(parents=True, exist_ok=True)
    plot_sweep(curves, f"episodes on each plant (window of {window}, {plants} plant(s) pooled)", d / "learning.png",
               title=f"{scenario} on {plant} plants the AI does not know: online adaptation from the nominal\n"
                     f"models vs the nominal models (same plants and seeds)")
    lines = [f"# Learning curve: {scenario} on {plants} {plant} plant(s), {episodes} consecutive episodes each", "",
             "| Episodes | nominal models | online adaptation |", "|---|---|---|"]
    for a, b in zip(*curves.values()):
        cell = [f"{100 * p['rate']:.0f} % ({100 * p['ci95'][0]:.0f}–{100 * p['ci95'][1]:.0f}), {p['success']}/{p['trials']}"
                for p in (a, b)]
        lines.append(f"| {a['episodes'][0]}–{a['episodes'][1]} | {cell[0]} | {cell[1]} |")
    lines += ["", "Rates with 95 % Wilson intervals.", "", f"Command: `{doc['command']}`", ""]
    write_json(doc, d / "learning.json")
    write_atomic(d / "learning.md", "\n".join(lines))
    return doc
