"""Result files of a Monte Carlo run: the JSON document, its Markdown table, the console table.

The JSON document (``format: sslcombo-results``) has top-level metadata (sslcombo version,
command, date, workers, backend, ``code`` (the hash of the code that decides a trial,
``journal.code_hash``), ``versions`` of Python and the packages the physics and the
figures depend on) and a list ``experiments``; each entry has ``name``,
``paper: {success, trials, rate, ci95}`` (null when the scenario has no paper figures),
``measured: {success, trials, rate, ci95: [low, high]}``, ``failures`` (counts by class),
``failure_rates``, ``scenario`` (the file used), ``seed``, the full scenario ``config``,
medians of per-trial metrics and ``pass_criteria``: per pass of the play (``A-B``, ``B-C``,
``A-C``), the rates of the league's criteria over the trials in which the pass was kicked
(``runner.outcome``: the ball within one robot radius of the receiver's kicker, the receiver
within 0.5 m of the planned target, the arrival within 0.35 s of the planned time). Files are
written atomically.
"""

from __future__ import annotations

import math
import statistics
import sys
from datetime import datetime, timezone
from pathlib import Path

from .. import __version__, atomic
from ..runner.outcome import FAILURE_CLASSES
from .journal import code_hash
from .montecarlo import TrialSet
from .stats import rate, wilson

FORMAT = "sslcombo-results"
VERSION = 1
#: per-trial metrics whose median over the trials is kept in the result entry
METRIC_MEDIANS = ("redirect_angle_deg", "redirect_error_deg", "b_speed_in", "b_speed_out", "t_pass_ab",
                  "t_pass_bc", "t_pass_ac", "closest_B", "closest_C")


def paper_figures(extra: dict) -> dict | None:
    """``{success, trials, rate, ci95}`` from a scenario's ``extra.paper``, or None."""
    p = (extra or {}).get("paper")
    if not isinstance(p, dict) or not isinstance(p.get("success"), int) or not isinstance(p.get("trials"), int):
        return None
    k, n = p["success"], p["trials"]
    return {"success": k, "trials": n, "rate": k / n, "ci95": list(wilson(k, n))}


def _medians(records) -> dict:
    out = {}
    for key in METRIC_MEDIANS:
        vals = [r["metrics"][key] for r in records
                if isinstance(r.get("metrics"), dict) and isinstance(r["metrics"].get(key), (int, float))]
        vals = [v for v in vals if math.isfinite(v)]
        if vals:
            out[key] = {"median": statistics.median(vals), "n": len(vals)}
    durations = [r["duration"] for r in records if r.get("cls") == "success" and isinstance(r.get("duration"), (int, float))]
    if durations:
        out["duration_of_goals"] = {"median": statistics.median(durations), "n": len(durations)}
    return out


PASS_CRITERIA = ("ball_at_kicker", "receiver_on_target", "on_time")  #: the league's per-pass criteria


def pass_criteria(records) -> dict:
    """``{pass: {"kicked": n, criterion: {count, rate, ci95}}}`` over the trials' ``metrics.passes``
    (a criterion's rate is over the passes for which it was judged: with a plan for the two
    that need one)."""
    out: dict = {}
    for r in records:
        m = r.get("metrics") if isinstance(r, dict) else None
        for p in (m or {}).get("passes", ()) if isinstance(m, dict) else ():
            d = out.setdefault(p["pass"], {"kicked": 0, **{c: [0, 0] for c in PASS_CRITERIA}})
            d["kicked"] += 1
            for c in PASS_CRITERIA:
                if c in p:
                    d[c][0] += bool(p[c])
                    d[c][1] += 1
    return {name: {"kicked": d["kicked"], **{c: (rate(*d[c]) if d[c][1] else None) for c in PASS_CRITERIA}}
            for name, d in sorted(out.items())}


def entry(ts: TrialSet, *, root: Path | None = None) -> dict:
    """The result entry of one scenario's trials."""
    s = ts.summary()
    sc = ts.scenario
    journal = ts.journal
    if root is not None:
        try:
            journal = journal.resolve().relative_to(Path(root).resolve())
        except ValueError:
            pass
    e = {
        "name": sc.name,
        "description": sc.description,
        "situation": sc.extra.get("situation", sc.description),
        "figure": sc.extra.get("figure"),
        "paper": paper_figures(sc.extra),
        "measured": {"success": s["success"], "trials": s["trials"], "rate": s["rate"], "ci95": s["ci95"]},
        "failures": s["failures"],
        "failure_rates": s["failure_rates"],
        "errors": s["errors"],
        "scenario": sc.source,
        "seed": sc.seed,
        "complete": ts.complete,
        "trials_requested": ts.trials,
        "config": sc.to_dict(),
        "metric_medians": _medians(ts.records),
        "pass_criteria": pass_criteria(ts.records),
        "journal": str(journal),
    }
    learnt = [r for r in ts.records if isinstance(r.get("metrics"), dict) and isinstance(r["metrics"].get("adapt"), dict)]
    if learnt:  # an adapting run: what the AI had learnt after its last trial
        last = learnt[-1]
        e["adapt"] = {"after_trial": last["trial"], "bed": last.get("adapt_bed"),
                      **{k: v for k, v in last["metrics"]["adapt"].items() if k not in ("kicks", "skipped")}}
    errs = [r for r in ts.records if r.get("cls") == "error"]
    if errs:
        e["error_examples"] = [{"trial": r["trial"], "error": r.get("error")} for r in errs[:10]]
    return e


#: the packages whose versions every result file records (MuJoCo's physics changes between releases)
VERSIONED = ("mujoco", "mujoco-core", "numpy", "scipy", "matplotlib", "protobuf", "click", "rich", "websockets", "rc-robosim")


def versions() -> dict:
    """``{"python": ..., package: version}`` of the packages in VERSIONED that are installed."""
    import platform
    from importlib.metadata import PackageNotFoundError, version

    out = {"python": platform.python_version()}
    for name in VERSIONED:
        try:
            out[name] = version(name)
        except PackageNotFoundError:
            continue
    return out


def document(entries: list[dict], *, workers: int, backend: str, command: str | None = None, **extra) -> dict:
    """The whole result document."""
    return {
        "format": FORMAT, "version": VERSION, "sslcombo": __version__,
        "command": command if command is not None else " ".join(["sslcombo", *sys.argv[1:]]),
        "date": datetime.now(timezone.utc).isoformat(timespec="seconds"),
        "workers": workers, "backend": backend, "versions": versions(), "code": code_hash(), **extra,
        "experiments": entries,
    }


write_atomic = atomic.write_text  #: (path, text): written whole or not at all
write_json = atomic.write_json  #: (doc, path)


def _pct(x: float | None) -> str:
    return "–" if x is None else f"{100 * x:.0f}"


def _ci(ci) -> str:
    return "–" if ci is None else f"{100 * ci[0]:.0f}–{100 * ci[1]:.0f}"


COLUMNS = ("Experiment", "Situation", "Paper", "Paper %", "Paper 95 % CI", "Measured", "Measured %",
           "95 % CI", *(c.replace("_", " ") for c in FAILURE_CLASSES))


def rows(doc: dict) -> list[list[str]]:
    """The table rows (strings) of a result document."""
    out = []
    for e in doc["experiments"]:
        p, m = e["paper"], e["measured"]
        out.append([
            e["name"], e["situation"],
            f"{p['success']}/{p['trials']}" if p else "–", _pct(p["rate"]) if p else "–", _ci(p["ci95"]) if p else "–",
            f"{m['success']}/{m['trials']}" + ("" if e.get("complete", True) else " (partial)"),
            _pct(m["rate"]), _ci(m["ci95"]),
            *(str(e["failures"].get(c, 0)) for c in FAILURE_CLASSES),
        ])
    return out


def markdown(doc: dict, title: str = "Success rate of the 1-2-3 shoot (Table 1)") -> str:
    """The result table in Markdown, with the command and metadata under it."""
    lines = [f"# {title}", "",
             "| " + " | ".join(COLUMNS) + " |", "|" + "---|" * len(COLUMNS)]
    lines += ["| " + " | ".join(r) + " |" for r in rows(doc)]
    lines += ["", "Rates in %, 95 % Wilson score intervals. Failure columns count the trials of each class.",
              "", f"Command: `{doc['command']}`  ", f"sslcombo {doc['sslcombo']}, {doc['date']}, "
              f"{doc['workers']} worker(s), backend {doc['backend']}.", ""]
    extra_classes = sorted({c for e in doc["experiments"] for c in e["failures"] if c not in FAILURE_CLASSES})
    if extra_classes:
        lines += [f"Also counted: " + "; ".join(
            f"{e['name']}: " + ", ".join(f"{c} {e['failures'][c]}" for c in extra_classes if c in e["failures"])
            for e in doc["experiments"]), ""]
    errs = [f"{e['name']}: {e['errors']}" for e in doc["experiments"] if e.get("errors")]
    if errs:
        lines += ["Trials that raised an error (left out, retried on the next run): " + "; ".join(errs), ""]
    crit = [(e["name"], e.get("pass_criteria") or {}) for e in doc["experiments"]]
    if any(pc for _, pc in crit):
        lines += ["League pass criteria (% of the passes kicked: ball within one robot radius of the receiver's "
                  "kicker / receiver within 0.5 m of the planned target / arrival within 0.35 s of the planned time):", ""]
        for name, pc in crit:
            parts = [f"{p} ({d['kicked']}): " + " / ".join(_pct(d[c]["rate"]) if d.get(c) else "–" for c in PASS_CRITERIA)
                     for p, d in pc.items()]
            lines.append(f"- {name}: " + ("; ".join(parts) if parts else "no pass kicked"))
        lines.append("")
    return "\n".join(lines)


#: printed under the console table: what its short column names mean (runner/outcome.py's classes)
TABLE_LEGEND = ("Paper, Ours: goals/trials and %; 95% CI: Wilson score interval of ours. Failures (trials): "
                "miss = missed redirect (the ball never got to the shooter C), bnc = body bounce (the ball "
                "came off B's body, B's kicker never fired), int = intercepted (an opponent touched it before "
                "the shot), saved (an opponent touched the shot), wide (the shot left the field or stopped "
                "outside the goal), t/o = timeout (the time limit came first).")


def print_table(doc: dict, console=None, title: str = "Table 1: success rate of the 1-2-3 shoot",
                measured: str = "Ours") -> None:
    """Print the result table to the console (rich), compact enough for 80 columns (an entry's
    ``label``, when it has one, stands for its name; ``measured`` heads the measured column)."""
    from rich import box
    from rich.console import Console
    from rich.table import Table

    console = console or Console()
    t = Table(title=title, box=box.SIMPLE_HEAD, padding=(0, 1), collapse_padding=True, pad_edge=False)
    for c in ("Experiment", "Paper", measured, "95% CI", "miss", "bnc", "int", "saved", "wide", "t/o"):
        t.add_column(c, justify="left" if c == "Experiment" else "right", no_wrap=True)
    for e in doc["experiments"]:
        p, m = e["paper"], e["measured"]
        f = e["failures"]
        t.add_row(e.get("label", e["name"]), f"{p['success']}/{p['trials']} {_pct(p['rate'])}%" if p else "–",
                  f"{m['success']}/{m['trials']} {_pct(m['rate'])}%" + ("" if e.get("complete", True) else "*"),
                  _ci(m["ci95"]), *(str(f.get(c, 0)) for c in FAILURE_CLASSES))
    console.print(t)
    console.print(TABLE_LEGEND, highlight=False)
    if not all(e.get("complete", True) for e in doc["experiments"]):
        console.print("* partial: not every trial asked for has finished")
    extra = [f"{e['name']}: " + ", ".join(f"{c} {n}" for c, n in e["failures"].items() if c not in FAILURE_CLASSES and n)
             for e in doc["experiments"] if any(c not in FAILURE_CLASSES and n for c, n in e["failures"].items())]
    if extra:
        console.print("[bold red]also:[/] " + "; ".join(extra))


def print_side_by_side(columns: dict, console=None, title: str = "") -> None:
    """Print one row per experiment with the paper's rate and each column's (``columns``: heading ->
    the entries, in the same experiment order), each with its 95 % interval."""
    from rich import box
    from rich.console import Console
    from rich.table import Table

    console = console or Console()
    t = Table(title=title, box=box.SIMPLE_HEAD, padding=(0, 1), collapse_padding=True, pad_edge=False)
    t.add_column("Experiment", no_wrap=True)
    for c in ("Paper", *columns):
        t.add_column(c, justify="right", no_wrap=True)
    for row in zip(*columns.values()):
        p = row[0]["paper"]
        cells = [f"{_pct(p['rate'])}% ({_ci(p['ci95'])})" if p else "–"]
        cells += [f"{_pct(e['measured']['rate'])}% ({_ci(e['measured']['ci95'])})" for e in row]
        t.add_row(row[0].get("label", row[0]["name"]), *cells)
    console.print(t)


def error_summary(doc: dict) -> str | None:
    """A one-line account of the trials that raised, or None when none did."""
    total = sum(e.get("errors", 0) for e in doc["experiments"])
    if not total:
        return None
    first = next((e["error_examples"][0]["error"] for e in doc["experiments"] if e.get("error_examples")), "?")
    return (f"{total} trial(s) raised an error and were left out of the results (first: {first}); "
            f"they are retried when the same command runs again")
