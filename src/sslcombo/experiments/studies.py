"""Studies beyond the paper, on scenario variants computed from the shipped experiments.

- ``two_by_two``: both arrangements (90 deg, experiments 1/3; 30 deg, experiment 2) x both
  control modes of B;
- ``angle_sweep``: success against the redirect angle at B (A moved around B; B, C fixed);
- ``distance_sweep``: success against the pass distance A-B at the experiment-1 angle;
- ``opponents``: the three experiments against an active goalkeeper, and against an active
  goalkeeper plus an intercepting defender, for the direct shot, the direct pass A->C and the
  1-2-3 shoot (the question of the paper's introduction).

Every variant is derived with ``arrangement`` (geometry computed, nothing placed by hand); a
variant that cannot be built (robots overlapping, a robot on a pass line) is reported as
infeasible with the reason, not silently dropped.
"""

from __future__ import annotations

import math
from pathlib import Path

from .. import __version__
from ..errors import ConfigError
from ..scenario import B_CONTROLS, Scenario, load_scenario
from .arrangement import geometry, place_a, with_defence
from .backends import make_backend
from .batch import RunOptions, run_many
from .figures import plot_grouped_rates, plot_sweep
from .results import document, entry, paper_figures, versions, write_atomic, write_json
from .table1 import EXPERIMENTS

STUDY_DIR = "study"
ANGLES = tuple(range(0, 121, 15))  #: [deg]
DISTANCES = (0.6, 0.9, 1.2, 1.5, 1.8, 2.1, 2.4)  #: [m]
PLAYS = ("shoot", "direct-pass", "123")
DEFENCES = ("active-goalie", "active-goalie+interceptor")


def _pct(x):
    return "–" if x is None else f"{100 * x:.0f}"


def _cell(e: dict) -> str:
    m = e["measured"]
    if m["rate"] is None:
        return f"no result ({e.get('errors', 0)} errors)"
    return f"{_pct(m['rate'])} % ({_pct(m['ci95'][0])}–{_pct(m['ci95'][1])}), {m['success']}/{m['trials']}"


def _run(scenarios, out, opts, backend):
    sets, workers, name = run_many(scenarios, out, opts, backend=backend)
    return {ts.scenario.name: ts for ts in sets}, workers, name


def two_by_two(out: str | Path, opts: RunOptions, *, backend=None) -> dict:
    """Both arrangements x both control modes; writes study/2x2.json and .md."""
    out = Path(out)
    e1, e2 = load_scenario("experiment-1"), load_scenario("experiment-2")
    cells = {}
    for arr, base in (("90°", e1), ("30°", e2)):
        for mode in B_CONTROLS:
            if base.b_control == mode:
                s = base
            elif arr == "90°":
                s = load_scenario("experiment-3")  # experiment 1 with the perpendicular control
            else:
                s = base.with_(b_control=mode, name=f"{base.name}-{mode}", extra={**base.extra, "paper": None})
            cells[(arr, mode)] = s
    sets, workers, bname = _run(list(cells.values()), out, opts, backend)
    entries = {k: entry(sets[s.name], root=out) for k, s in cells.items()}
    doc = document([{**e, "arrangement": k[0], "b_control": k[1]} for k, e in entries.items()],
                   workers=workers, backend=bname, study="2x2")
    lines = ["# Success rate: arrangement x control mode of B", "",
             "| Redirect angle at B | " + " | ".join(B_CONTROLS) + " |", "|---|---|---|"]
    for arr in ("90°", "30°"):
        row = []
        for mode in B_CONTROLS:
            e = entries[(arr, mode)]
            p = e["paper"]
            row.append(_cell(e) + (f"; paper {_pct(p['rate'])} % ({p['success']}/{p['trials']})" if p else ""))
        lines.append(f"| {arr} | " + " | ".join(row) + " |")
    lines += ["", "Rates with 95 % Wilson intervals.", "", f"Command: `{doc['command']}`", ""]
    d = out / STUDY_DIR
    write_json(doc, d / "2x2.json")
    write_atomic(d / "2x2.md", "\n".join(lines))
    return doc


def _sweep(out: Path, opts: RunOptions, variants: dict, key: str, xlabel: str, title: str, backend,
           paper_marks) -> dict:
    feasible = {k: v for k, v in variants.items() if isinstance(v, Scenario)}
    sets, workers, bname = _run(list(feasible.values()), out, opts, backend)
    series: dict[str, list[dict]] = {}
    points = []
    for (mode, x), v in variants.items():
        if isinstance(v, Scenario):
            e = entry(sets[v.name], root=out)
            m = e["measured"]
            pt = {"x": x, "b_control": mode, "rate": m["rate"], "ci95": m["ci95"], "success": m["success"],
                  "trials": m["trials"], "failures": e["failures"], "scenario": v.name,
                  "errors": e["errors"],
                  "geometry": {"redirect_angle_deg": math.degrees(geometry(v).redirect_angle),
                               "pass_ab": geometry(v).pass_ab, "pass_bc": geometry(v).pass_bc}}
        else:
            pt = {"x": x, "b_control": mode, "rate": None, "infeasible": v}
        points.append(pt)
        series.setdefault(f"B {mode}", []).append(pt)
    d = out / STUDY_DIR
    d.mkdir(parents=True, exist_ok=True)
    plot_sweep(series, xlabel, d / f"{key}.png", title=title, paper=paper_marks)
    doc = {"format": "sslcombo-study", "version": 1, "sslcombo": __version__, "study": key,
           "command": document([], workers=workers, backend=bname)["command"], "versions": versions(),
           "workers": workers,
           "backend": bname, "x": xlabel, "points": points}
    write_json(doc, d / f"{key}.json")
    return doc


def _paper_marks():
    marks = []
    for n in EXPERIMENTS:
        s = load_scenario(n)
        p = paper_figures(s.extra)
        if p:
            marks.append((math.degrees(geometry(s).redirect_angle), p["rate"], f"paper exp. {n[-1]} ({s.b_control})"))
    return marks


def angle_sweep(out: str | Path, opts: RunOptions, angles=ANGLES, base: str = "experiment-1", *, backend=None) -> dict:
    """Success against the redirect angle at B, for both control modes; study/angle.png + .json."""
    b = load_scenario(base)
    variants = {}
    for mode in B_CONTROLS:
        for a in angles:
            try:
                variants[(mode, a)] = place_a(b.with_(b_control=mode), a, name=f"angle-{a:g}deg-{mode}")
            except ConfigError as exc:
                variants[(mode, a)] = str(exc)
    g = geometry(b)
    return _sweep(Path(out), opts, variants, "angle", "redirect angle at B [deg]",
                  f"1-2-3 shoot vs redirect angle (A-B {g.pass_ab:.2f} m, B-C {g.pass_bc:.2f} m, {base});\n"
                  f"stars: the paper's rates, placed at our arrangements' angles (the paper gives none)",
                  backend, _paper_marks())


def distance_sweep(out: str | Path, opts: RunOptions, distances=DISTANCES, base: str = "experiment-1", *,
                   backend=None) -> dict:
    """Success against the pass distance A-B at the base's redirect angle; study/distance.png + .json."""
    b = load_scenario(base)
    ang = math.degrees(geometry(b).redirect_angle)
    variants = {}
    for mode in B_CONTROLS:
        for d in distances:
            try:
                variants[(mode, d)] = place_a(b.with_(b_control=mode), ang, d, name=f"distance-{d:g}m-{mode}")
            except ConfigError as exc:
                variants[(mode, d)] = str(exc)
    marks = []
    for n in EXPERIMENTS:
        s = load_scenario(n)
        p = paper_figures(s.extra)
        if p and abs(math.degrees(geometry(s).redirect_angle) - ang) < 1:
            marks.append((geometry(s).pass_ab, p["rate"], f"paper exp. {n[-1]} ({s.b_control})"))
    return _sweep(Path(out), opts, variants, "distance", "pass distance A-B [m]",
                  f"1-2-3 shoot vs pass distance A-B (redirect {ang:.0f}°, {base});\n"
                  f"stars: the paper's rates, placed at our arrangement's {geometry(b).pass_ab:.2f} m (the paper gives no distance)",
                  backend, marks)


def opponents(out: str | Path, opts: RunOptions, *, backend=None) -> dict:
    """The three experiments x {active goalie, + interceptor} x {shoot, direct pass, 1-2-3}."""
    out = Path(out)
    cells = {}
    for n in EXPERIMENTS:
        base = load_scenario(n)
        for defence in DEFENCES:
            v = with_defence(base, goalie="active-goalie", interceptor=defence.endswith("interceptor"))
            for play in PLAYS:
                cells[(n, defence, play)] = v.with_(play=play, name=f"{n}-{defence}-{play}")
    sets, workers, bname = _run(list(cells.values()), out, opts, backend)
    entries = []
    for (n, defence, play), s in cells.items():
        entries.append({**entry(sets[s.name], root=out), "experiment": n, "defence": defence, "play": play})
    doc = document(entries, workers=workers, backend=bname, study="opponents")
    lines = ["# Direct shot, direct pass A->C and 1-2-3 shoot against a real defence", "",
             "| Arrangement | Defence | " + " | ".join(PLAYS) + " |", "|---|---|" + "---|" * len(PLAYS)]
    by = {(e["experiment"], e["defence"], e["play"]): e for e in entries}
    for n in EXPERIMENTS:
        for defence in DEFENCES:
            lines.append(f"| {n} | {defence} | " + " | ".join(_cell(by[(n, defence, p)]) for p in PLAYS) + " |")
    lines += ["", "Success = a goal from the play's shooter (A for the shot, C otherwise); 95 % Wilson intervals.",
              "", "Failures by class:", ""]
    for e in entries:
        lines.append(f"- {e['name']}: " + ", ".join(f"{k} {v}" for k, v in e["failures"].items() if v))
    lines += ["", f"Command: `{doc['command']}`", ""]
    d = out / STUDY_DIR
    write_json(doc, d / "opponents.json")
    write_atomic(d / "opponents.md", "\n".join(lines))
    def label(n: str, defence: str) -> str:
        return "\n".join([n, *defence.replace("active-goalie", "active goalie").split("+")])

    groups = {label(n, defence): {p: by[(n, defence, p)]["measured"] for p in PLAYS}
              for n in EXPERIMENTS for defence in DEFENCES}
    plot_grouped_rates(groups, d / "opponents.png",
                       title="Direct shot (A), direct pass A->C and 1-2-3 shoot against a moving defence")
    return doc


STUDIES = {"2x2": two_by_two, "angle": angle_sweep, "distance": distance_sweep, "opponents": opponents}


def run_studies(names, out, opts: RunOptions) -> dict:
    """Run several studies on one backend."""
    be = make_backend(opts.backend, opts.workers, opts.scheduler)
    try:
        return {n: STUDIES[n](out, opts, backend=be) for n in names}
    finally:
        be.close()
