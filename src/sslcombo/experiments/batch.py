"""Running several scenarios in one go on one backend, and writing their result files.

Shared by ``sslcombo reproduce``, ``sslcombo run`` and the studies: each scenario's trials are
journaled under ``<out>/runs/<scenario name>/``, so a later command with the same scenario
(e.g. the 2x2 study after ``reproduce``) resumes or reuses those trials instead of rerunning.
"""

from __future__ import annotations

import re
from dataclasses import dataclass
from pathlib import Path

from .. import recording
from ..errors import ConfigError
from ..scenario import Scenario
from .backends import make_backend
from .figures import plot_trajectories
from .montecarlo import TrialSet, run_trials
from .results import document, entry, markdown, write_atomic, write_json

RUNS_DIR = "runs"


@dataclass(frozen=True, slots=True)
class RunOptions:
    """How to run trials (the command-line options shared by every command)."""

    trials: int | None = None  #: trials per scenario; None: each scenario's own
    workers: int | None = None  #: None: all cores
    backend: str = "local"
    scheduler: str | None = None  #: Dask scheduler address (backend dask)
    seed: int | None = None  #: replaces every scenario's seed
    fresh: bool = False  #: discard existing journals
    record: int = 6  #: trials recorded per scenario (for the trajectory plots)
    progress: bool = True
    plant: str | None = None  #: replaces every scenario's plant profile (``data/plants.toml``)
    plants: int | None = None  #: replaces every scenario's number of plants (0: one per trial)
    engine: str | None = None  #: replaces every scenario's engine ("mujoco", "rsim")
    calibration: str | None = None  #: replaces every scenario's calibration ("auto" or a file)
    ai: str | None = None  #: replaces every scenario's AI ("ours", "paper-2006", ...: ``ai_presets``)
    vision: str | None = None  #: replaces every scenario's vision profile (``data/vision.toml``)
    adapt: str | None = None  #: adaptation file: the AI learns online, trials run in order (``run_trials``)


def on_test_bed(s: Scenario, plant: str | None = None, plants: int | None = None, engine: str | None = None,
                calibration: str | None = None, ai: str | None = None, vision: str | None = None) -> Scenario:
    """``s`` on another test bed, or played by another AI; its name says which
    (``experiment-3@varied``, ``experiment-3+rsim``, ``experiment-3~cal`` with a calibration,
    ``experiment-3,vision=ssl-2006``, ``experiment-3,ai=paper-2006``), so that its trials are
    journaled apart from the scenario's own."""
    changes, name = {}, s.name
    if plant is not None and plant != s.plant:
        changes["plant"], name = plant, f"{name}@{plant}"
    if plants is not None and plants != s.plants:
        changes["plants"] = plants
        if (plant or s.plant) != "exact":
            name = f"{name}x{plants}"
    if engine is not None and engine != s.engine:
        changes["engine"], name = engine, f"{name}+{engine}"
    if calibration is not None and calibration != s.calibration:
        tag = "cal" if calibration == "auto" else "cal-" + Path(calibration).stem
        changes["calibration"], name = calibration, f"{name}~{tag}"
    if vision is not None and vision != s.vision:
        changes["vision"], name = vision, f"{name},vision={vision}"
    if ai is not None and ai != s.ai:
        changes["ai"], name = ai, f"{name},ai={ai}"
    return s.with_(name=name, **changes) if changes else s


def run_dir(out: Path, scenario: Scenario) -> Path:
    """Where a scenario's journal and recordings live."""
    safe = re.sub(r"[^A-Za-z0-9_.@,+=-]+", "_", scenario.name)
    return Path(out) / RUNS_DIR / safe


def prepare_scenarios(scenarios: list[Scenario], opts: RunOptions) -> list[Scenario]:
    """The scenarios as ``run_many`` runs them: the options' seed, test bed, AI and adaptation applied."""
    if opts.seed is not None:
        scenarios = [s.with_(seed=opts.seed) for s in scenarios]
    scenarios = [on_test_bed(s, opts.plant, opts.plants, opts.engine, opts.calibration, opts.ai, opts.vision)
                 for s in scenarios]
    if opts.adapt is not None:  # journaled apart: each trial depends on the ones before
        scenarios = [s.with_(name=f"{s.name}~adapt-{Path(opts.adapt).stem}") for s in scenarios]
    return scenarios


def run_many(scenarios: list[Scenario], out: str | Path, opts: RunOptions, *, stop_after: int | None = None,
             backend=None) -> tuple[list[TrialSet], int, str]:
    """Run every scenario's trials on one backend; returns (trial sets, workers, backend name)."""
    out = Path(out)
    scenarios = prepare_scenarios(scenarios, opts)
    names = [s.name for s in scenarios]
    if len(set(names)) != len(names):
        raise ConfigError(f"scenario names must be distinct in one run, got {names}")
    be = backend or make_backend(opts.backend, opts.workers, opts.scheduler)
    try:
        sets = [run_trials(s, run_dir(out, s), trials=opts.trials, backend=be, record=opts.record, fresh=opts.fresh,
                           progress=opts.progress, stop_after=stop_after, adapt=opts.adapt) for s in scenarios]
    finally:
        if backend is None:
            be.close()
    return sets, be.workers, be.name


def trajectories_png(ts: TrialSet, path: Path) -> Path | None:
    """Plot the recorded trials of ``ts`` over the field; None when none was recorded."""
    recs, classes = [], []
    for r, p in ts.recorded():
        try:
            recs.append(recording.load(p))
        except recording.RecordingError:
            continue
        classes.append(r.get("cls", "unclassified"))
    if not recs:
        return None
    s = ts.summary()
    overall = "" if s["rate"] is None else f" (success {100 * s['rate']:.0f} % overall)"
    plot_trajectories(recs, classes, path, title=f"{ts.scenario.name}: {len(recs)} of {s['trials']} trials{overall}")
    return path


def entries_of(sets: list[TrialSet], out: str | Path, *, plots: bool = True) -> list[dict]:
    """The result entries of ``sets``, each with its trajectory plot (``<out>/<name>-trajectories.png``)."""
    out = Path(out)
    entries = []
    for ts in sets:
        e = entry(ts, root=out)
        if plots:
            png = trajectories_png(ts, out / f"{ts.scenario.name}-trajectories.png")
            e["trajectories"] = png.name if png else None
        entries.append(e)
    return entries


def write_results(sets: list[TrialSet], out: str | Path, stem: str, *, workers: int, backend: str,
                  title: str, plots: bool = True, command: str | None = None) -> dict:
    """Write ``<out>/<stem>.json``, ``<stem>.md`` and one trajectory plot per scenario."""
    out = Path(out)
    doc = document(entries_of(sets, out, plots=plots), workers=workers, backend=backend, command=command)
    write_json(doc, out / f"{stem}.json")
    write_atomic(out / f"{stem}.md", markdown(doc, title))
    return doc


def files_written(doc: dict, out: str | Path, stem: str) -> list[Path]:
    """Every file ``write_results`` wrote for ``doc``: the JSON, the Markdown and the trajectory plots."""
    out = Path(out)
    return [out / f"{stem}.json", out / f"{stem}.md",
            *(out / e["trajectories"] for e in doc["experiments"] if e.get("trajectories"))]


def wrote_text(paths) -> str:
    """``wrote a, b and c`` for a summary line."""
    names = [str(p) for p in paths]
    return "wrote " + (", ".join(names[:-1]) + " and " + names[-1] if len(names) > 1 else "".join(names))
