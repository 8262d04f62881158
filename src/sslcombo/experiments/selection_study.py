"""``sslcombo study selection`` and ``sslcombo study adaptive``: their result files and figures.

``selection_study`` runs the cells (``experiments.selection``), summarises each defence, replays
the adaptive selector (both rules) on the measured outcomes, and writes
``<out>/study/selection.json`` (``experiments.results.document``), ``selection.md`` and
``selection-replay.png``. ``adaptive_study`` runs one learning run on the simulator
(``adaptive_runs.learning_run``), checks it against the study's journals where their situations
meet, writes ``<out>/study/adaptive-<tag>.json`` and redraws ``adaptive.png`` from every run
in the folder.
"""

from __future__ import annotations

import json
import re
from pathlib import Path

import numpy as np

from ..atomic import save_figure
from ..stp.adaptive import ARMS, RULES, LearnerConfig, PlayLearner
from .adaptive_runs import WINDOW, fixed, late_rate, learning_run, new_learner, replay, switching, windows
from .journal import code_hash
from .results import document, write_atomic, write_json
from .selection import PLAYS, cell_dir, goal, outcome_table, run_cells, summarise
from .situations import DEFENCES

STUDY_DIR = "study"
LATE = 200  #: the adaptive selector's goal rate is taken over the episodes from this one on
SWITCH = ("stationary keeper", "active keeper")  #: the default switching opponent (the same class: only outcomes tell them apart)
PERIOD = 50  #: [episodes] the switching opponent changes its defence this often


def _pct(x) -> str:
    return "–" if x is None else f"{100 * x:.0f}"


def _rate_cell(r: dict | None) -> str:
    if r is None:
        return "–"
    return f"{_pct(r['rate'])} ({_pct(r['ci95'][0])}–{_pct(r['ci95'][1])})"


def _diff_cell(d: dict) -> str:
    return f"{100 * d['mean']:+.0f} ({100 * d['ci95'][0]:+.0f} to {100 * d['ci95'][1]:+.0f})"


def replays(tables: dict, seed: int, rule: str, schedule: list[str], n: int) -> dict:
    """``n`` replays of a fresh learner with ``rule`` over ``schedule``: the mean curve and the late goal rates."""
    lates, curves = [], []
    for r in range(n):
        rng = np.random.default_rng(np.random.SeedSequence(seed, spawn_key=(r, RULES.index(rule), 29)))
        recs = replay(tables, schedule, PlayLearner(LearnerConfig(rule=rule)), rng)
        lates.append(late_rate(recs, LATE))
        curves.append([w["rate"] for w in windows(recs)])
    lates = np.asarray(lates, dtype=float)
    return {"rule": rule, "replays": n, "late_start": LATE, "late_mean": float(lates.mean()),
            "late_p05_p95": [float(np.percentile(lates, 5)), float(np.percentile(lates, 95))],
            "curve_mean": [float(x) for x in np.mean(curves, axis=0)], "window": WINDOW}


def selection_study(out, *, seed: int = 16, situations: int = 40, workers: int = 1, fresh: bool = False,
                    progress: bool = True, n_replays: int = 20, episodes: int = 300, switch=SWITCH,
                    command: str | None = None) -> dict:
    out = Path(out)
    cells = run_cells(out, seed, situations, workers=workers, fresh=fresh, progress=progress)
    entries, tables = [], {}
    for d in DEFENCES:
        tables[d] = outcome_table(cells, d)
    for d in DEFENCES:
        e = summarise(cells, d)
        e["adaptive_replay"] = {rule: replays(tables, seed, rule, fixed(d, episodes), n_replays) for rule in RULES}
        e["journals"] = {p: str(cell_dir(Path("."), d, p) / "trials.jsonl") for p in PLAYS}
        entries.append(e)
    sched = switching(switch, episodes, PERIOD)
    switch_doc = {"defences": list(switch), "period": PERIOD,
                  **{rule: replays(tables, seed, rule, sched, n_replays) for rule in RULES}}
    doc = document(entries, workers=workers, backend="local", command=command, study="selection", seed=seed,
                   code=code_hash(),
                   situations=situations, episodes=episodes, switching_replay=switch_doc)
    d = out / STUDY_DIR
    write_json(doc, d / "selection.json")
    write_atomic(d / "selection.md", markdown(doc))
    plot_replays(doc, d / "selection-replay.png")
    return doc


def markdown(doc: dict) -> str:
    n = doc["situations"]
    lines = [f"# Which play: `auto` vs each forced play vs the adaptive selector, {n} random situations per defence",
             "", "Goal rate in % (95 % Wilson interval); every column plays the same situations with the same seeds. "
             f"Adaptive: goal rate after episode {LATE} of {doc['episodes']}, mean of "
             f"{doc['experiments'][0]['adaptive_replay']['thompson']['replays']} replays on the measured outcomes "
             "(5–95 % of the replays).", "",
             "| Defence | auto | shoot | direct-pass | 123 | oracle | adaptive TS | adaptive STP |",
             "|---|---|---|---|---|---|---|---|"]
    for e in doc["experiments"]:
        ad = e["adaptive_replay"]
        cells = [_rate_cell(e["plays"][p]["goals"]) for p in PLAYS]
        lines.append(f"| {e['defence']} | " + " | ".join(cells) + f" | {_rate_cell(e['oracle'])} | " + " | ".join(
            f"{_pct(ad[r]['late_mean'])} ({_pct(ad[r]['late_p05_p95'][0])}–{_pct(ad[r]['late_p05_p95'][1])})"
            for r in RULES) + " |")
    lines += ["", "What `auto` ran, whether that was a best forced play for the situation, its regret in points "
              "(paired, normal 95 % interval), and goals per shot (the empirical xG of an attempt):", "",
              "| Defence | auto ran | picked a best play | regret vs oracle | regret vs best forced | "
              "goals/shot auto | shoot | direct-pass | 123 |", "|---|---|---|---|---|---|---|---|---|"]
    for e in doc["experiments"]:
        ran = ", ".join(f"{k} {v}" for k, v in sorted(e["auto_ran"].items(), key=lambda kv: -kv[1]))
        gps = [_rate_cell(e["plays"][p]["goals_per_shot"]) for p in PLAYS]
        lines.append(f"| {e['defence']} | {ran} | {_rate_cell(e['auto_picked_a_best_play'])} | "
                     f"{_diff_cell(e['regret_vs_oracle'])} | {_diff_cell(e['regret_vs_best_forced'])} "
                     f"({e['best_forced']}) | " + " | ".join(gps) + " |")
    sw = doc["switching_replay"]
    lines += ["", f"Switching opponent ({' / '.join(sw['defences'])}, every {sw['period']} episodes), replayed: "
              + "; ".join(f"{r} {_pct(sw[r]['late_mean'])} % after episode {LATE}" for r in RULES) + ".",
              "", f"Command: `{doc['command']}`, sslcombo {doc['sslcombo']}, {doc['date']}.", ""]
    return "\n".join(lines)


def plot_replays(doc: dict, path: Path) -> Path:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    es = doc["experiments"]
    cols = 3
    rows = -(-(len(es) + 1) // cols)
    fig, axes = plt.subplots(rows, cols, figsize=(4.2 * cols, 2.9 * rows), sharey=True, squeeze=False)
    colours = {"thompson": "tab:blue", "stp": "tab:orange"}
    for ax, e in zip(axes.flat, es):
        for rule in RULES:
            c = e["adaptive_replay"][rule]["curve_mean"]
            ax.plot([WINDOW * (i + 1) for i in range(len(c))], c, color=colours[rule], label=f"adaptive {rule}")
        best = e["plays"][e["best_forced"]]["goals"]["rate"]
        ax.axhline(best, color="k", ls="--", lw=1, label="best forced play")
        ax.axhline(e["plays"]["auto"]["goals"]["rate"], color="tab:green", ls=":", lw=1.5, label="auto")
        ax.axhline(e["oracle"]["rate"], color="grey", ls="-.", lw=1, label="oracle")
        ax.set_title(f"{e['defence']} (best forced: {e['best_forced']})", fontsize=9)
        ax.set_ylim(-0.02, 1.02)
    ax = axes.flat[len(es)]
    sw = doc["switching_replay"]
    for rule in RULES:
        c = sw[rule]["curve_mean"]
        ax.plot([WINDOW * (i + 1) for i in range(len(c))], c, color=colours[rule], label=f"adaptive {rule}")
    for k in range(0, doc["episodes"], sw["period"]):
        ax.axvline(k, color="grey", lw=0.5)
    ax.set_title(f"switching {' / '.join(sw['defences'])}\nevery {sw['period']}", fontsize=8)
    for ax in axes.flat[len(es) + 1:]:
        ax.axis("off")
    for ax in axes[-1]:
        ax.set_xlabel("episode")
    for ax in axes[:, 0]:
        ax.set_ylabel(f"goal rate per {WINDOW}")
    handles, labels = axes.flat[0].get_legend_handles_labels()
    fig.legend(handles, labels, loc="lower center", ncol=len(labels), fontsize=8, frameon=False)
    fig.suptitle(f"Adaptive selector replayed on the measured outcomes ({doc['situations']} situations per defence, "
                 f"mean of {es[0]['adaptive_replay']['thompson']['replays']} replays)", fontsize=10)
    fig.tight_layout(rect=(0, 0.04, 1, 1))
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path


# -- learning runs on the simulator -----------------------------------------------------------
def run_tag(defence: str | None, switch, rule: str) -> str:
    name = f"fixed-{defence}" if defence else "switching-" + "-".join(switch)
    return re.sub(r"[^A-Za-z0-9_.-]+", "_", f"{name}-{rule}")


def adaptive_study(out, *, defence: str | None = None, switch=SWITCH, period: int = PERIOD, episodes: int = 300,
                   seed: int = 16, rule: str = "thompson", adapt_file=None, command: str | None = None,
                   progress=None, record: int = 3) -> dict:
    """One learning run (a fixed ``defence``, or the ``switch`` schedule); writes its JSON and redraws the PNG."""
    out = Path(out)
    sched = fixed(defence, episodes) if defence else switching(switch, episodes, period)
    config = LearnerConfig(rule=rule)
    learner = new_learner(config, adapt_file)
    start = learner.to_dict()
    tag = run_tag(defence, switch, rule)
    recs = learning_run(sched, seed, learner, adapt_file=adapt_file, progress=progress, record=record,
                        record_dir=out / STUDY_DIR / f"adaptive-{tag}")
    doc = document([], workers=1, backend="local", command=command, study="adaptive", seed=seed, rule=rule,
                   code=code_hash(),
                   schedule={"defence": defence, "switch": None if defence else list(switch), "period": period},
                   episodes=episodes, late_start=LATE, late_rate=late_rate(recs, LATE), windows=windows(recs),
                   check=check_against_study(out, seed, recs), adapt_file=None if adapt_file is None else str(adapt_file),
                   learner_start=start, learner_end=learner.to_dict(), records=recs)
    d = out / STUDY_DIR
    write_json(doc, d / f"adaptive-{tag}.json")
    plot_learning(d, d / "adaptive.png")
    return doc


def check_against_study(out: Path, seed: int, recs: list[dict]) -> dict:
    """Episodes of the run whose situation the study's journals hold for the play the learner
    picked: how many gave the study's outcome (they must all: same seeds, same play)."""
    same = differ = 0
    examples, cache = [], {}
    for r in recs:
        key = (r["defence"], r["play"])
        if key not in cache:
            j = cell_dir(out, *key) / "trials.jsonl"
            lines = j.read_text(encoding="utf-8").splitlines() if j.exists() else []
            same_seed = bool(lines) and json.loads(lines[0]).get("scenario", {}).get("seed") == seed
            cache[key] = {rec["trial"]: rec for rec in map(json.loads, lines[1:])} if same_seed else {}
        rec = cache[key].get(r["episode"])
        if rec is None:
            continue
        if bool(goal(rec)) == r["goal"] and rec["cls"] == r["cls"]:
            same += 1
        else:
            differ += 1
            examples.append({"episode": r["episode"], "run": r["cls"], "study": rec["cls"]})
    return {"compared": same + differ, "same": same, "differ": differ, "examples": examples[:5]}


def plot_learning(folder: Path, path: Path) -> Path | None:
    """Learning curves of every ``adaptive-*.json`` in ``folder``, with the study's forced-play rates."""
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    runs = [json.loads(p.read_text(encoding="utf-8")) for p in sorted(folder.glob("adaptive-*.json"))]
    if not runs:
        return None
    study = folder / "selection.json"
    ref = {e["defence"]: e for e in json.loads(study.read_text(encoding="utf-8"))["experiments"]} if study.exists() else {}
    fig, axes = plt.subplots(2, len(runs), figsize=(5.0 * len(runs), 6.0), squeeze=False, sharey="row")
    for k, run in enumerate(runs):
        ax, ax2 = axes[0, k], axes[1, k]
        ws = run["windows"]
        x = [w["end"] for w in ws]
        ax.step([w["start"] for w in ws] + [ws[-1]["end"]], [w["rate"] for w in ws] + [ws[-1]["rate"]],
                where="post", color="tab:blue", label=f"adaptive ({run['rule']}), per {WINDOW} episodes")
        sched = run["schedule"]
        for w in ws:  # the study's rates of the defence that played in this window
            e = ref.get(w["defence"])
            if e:
                ax.hlines(e["plays"][e["best_forced"]]["goals"]["rate"], w["start"], w["end"], colors="k",
                          linestyles="--", lw=1, label="best forced play (study)" if w is ws[0] else None)
                ax.hlines(e["plays"]["auto"]["goals"]["rate"], w["start"], w["end"], colors="tab:green",
                          linestyles=":", lw=1.5, label="auto (study)" if w is ws[0] else None)
        if sched["switch"]:
            for s in range(0, run["episodes"], sched["period"]):
                ax.axvline(s, color="grey", lw=0.5)
            title = f"switching every {sched['period']}: " + " / ".join(sched["switch"])
        else:
            title = f"fixed: {sched['defence']}"
        ax.set_title(f"{title} [{run['rule']}]", fontsize=9)
        ax.set_ylim(-0.02, 1.02)
        ax.axvline(run["late_start"], color="tab:red", lw=0.8)
        ax.text(run["late_start"] + 3, 0.55, f"from episode {run['late_start']}:\n{_pct(run['late_rate'])} % goals",
                fontsize=8, color="tab:red")
        bottom = np.zeros(len(ws))
        for arm, c in zip(ARMS, ("tab:purple", "tab:olive", "tab:cyan")):
            share = np.array([w["plays"][arm] for w in ws])
            ax2.bar(x, share, width=-WINDOW * 0.9, align="edge", bottom=bottom, color=c, label=arm)
            bottom += share
        ax2.set_xlabel("episode")
        ax.legend(fontsize=7, loc="center left", bbox_to_anchor=(0.0, 0.72), frameon=False)
    axes[0, 0].set_ylabel("goal rate")
    axes[1, 0].set_ylabel("share of the plays picked")
    axes[1, 0].legend(fontsize=7, loc="lower right")
    fig.suptitle("Adaptive selector on the simulator: fresh random situations, one learner carried through the run",
                 fontsize=10)
    fig.tight_layout()
    save_figure(fig, path, dpi=110)
    plt.close(fig)
    return path
