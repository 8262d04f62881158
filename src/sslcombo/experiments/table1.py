"""The paper's Table 1, reproduced twice: the paper's own 2006 system and ours, side by side
with the paper's figures, on the plant profile the docs argue is the most realistic.

``reproduce`` runs the three shipped experiments once per AI (``SYSTEMS``: ``paper-2006``, the
system the paper describes, and ``ours``) on ``TABLE1_PLANT`` (unless the options name a plant)
and writes ``table1.json`` with a ``systems`` level (system -> its experiment entries; the flat
``experiments`` list holds every entry, each naming its ``system``), ``table1.md`` with one table
per system, and one trajectory plot per scenario. With ``RunOptions.vision`` (e.g. ``ssl-2006``)
the files are ``table1-<vision>.json`` / ``.md``; with ``RunOptions.ai`` only that system runs.
"""

from __future__ import annotations

from pathlib import Path

from ..scenario import load_scenario
from .batch import RunOptions, entries_of, on_test_bed, run_many
from .results import document, markdown, write_atomic, write_json

EXPERIMENTS = ("experiment-1", "experiment-2", "experiment-3")
SYSTEMS = ("paper-2006", "ours")  #: the AIs of Table 1 (``ai_presets``), in the order shown
#: the plant of Table 1: ``varied``, the profile docs/simulator.md builds from the spread of
#: published teams' and simulators' figures (redirect law, ball, latency, dropped frames, per-robot
#: drive and kicker) -- a team's robots are never its AI's model; ``exact`` is the AI's own model,
#: and ``grsim-like`` / ``rsim-like`` imitate one simulator each
TABLE1_PLANT = "varied"
#: default trials per experiment and system: a 95 % CI of about +-7 points at a 50 % rate, and
#: the whole demo (2 systems x 3 experiments) in the time 3 x 400 trials took before
DEFAULT_TRIALS = 200
TITLE = "Table 1: success rate of the 1-2-3 shoot, paper (20 trials each)"
SYSTEM_TITLES = {"paper-2006": "the paper's 2006 system (ai = paper-2006) on our simulator",
                 "ours": "our AI (ai = ours)"}


def reproduce(out: str | Path = "results", opts: RunOptions = RunOptions(trials=DEFAULT_TRIALS), *,
              console=None, stop_after: int | None = None, command: str | None = None) -> dict:
    """Run the three experiments with each system; write ``table1[-<vision>].json`` and ``.md``
    and the trajectory plots; the document."""
    from dataclasses import replace

    from .results import print_side_by_side, print_table

    out = Path(out)
    systems = (opts.ai,) if opts.ai else SYSTEMS
    base = replace(opts, ai=None, plant=opts.plant or TABLE1_PLANT)
    scenarios = [load_scenario(n) for n in EXPERIMENTS]
    beds = [on_test_bed(s, base.plant, base.plants, base.engine, base.calibration, None, base.vision)
            for s in scenarios]
    variants = [on_test_bed(s, ai=ai) for ai in systems for s in beds]
    sets, workers, backend = run_many(variants, out, base, stop_after=stop_after)
    entries = entries_of(sets, out)
    by_system: dict = {ai: [] for ai in systems}
    for e, ts, s in zip(entries, sets, [s for _ in systems for s in scenarios]):
        e["system"], e["label"] = ts.scenario.ai, s.name
        by_system[ts.scenario.ai].append(e)
    stem = "table1" if not opts.vision else f"table1-{opts.vision}"
    doc = document(entries, workers=workers, backend=backend, command=command, plant=base.plant,
                   vision=opts.vision, systems=by_system)
    write_json(doc, out / f"{stem}.json")
    parts = []
    for ai in systems:
        sub = dict(doc, experiments=by_system[ai])
        parts.append(markdown(sub, f"{TITLE}, and {SYSTEM_TITLES.get(ai, ai)}; plant {base.plant}"
                                   + (f", vision {opts.vision}" if opts.vision else "")))
        if console is not None:
            print_table(sub, console, title=f"{SYSTEM_TITLES.get(ai, ai)}, plant {base.plant}"
                                            + (f", vision {opts.vision}" if opts.vision else ""),
                        measured="2006" if ai == "paper-2006" else "Ours")
    write_atomic(out / f"{stem}.md", "\n".join(parts))
    if console is not None and len(systems) > 1:
        print_side_by_side({ai: by_system[ai] for ai in systems}, console,
                           title=f"Table 1 side by side: success % (95 % CI), plant {base.plant}"
                                 + (f", vision {opts.vision}" if opts.vision else ""))
    return doc
