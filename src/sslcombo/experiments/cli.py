"""The experiment commands: ``sslcombo reproduce``, ``sslcombo run`` and ``sslcombo study``.

Bad input (a missing or broken scenario file, bad values, an unreachable scheduler) ends in a
clear click error naming the problem, never a traceback. An interrupted run (Ctrl-C, a kill)
keeps every finished trial in its journal; the same command again resumes it.
"""

from __future__ import annotations

import functools
from pathlib import Path

import click

from ..errors import SslComboError
from ..scenario import B_CONTROLS, ENGINES, MAX_TRIALS
from .backends import BACKENDS


def _common(default_trials: int | None, trials_help: str):
    def deco(f):
        opts = [
            click.option("--trials", type=click.IntRange(min=1, max=MAX_TRIALS), default=default_trials, show_default=True,
                         help=trials_help),
            click.option("--workers", type=click.IntRange(min=1), default=None,
                         help="Parallel workers [default: all cores]."),
            click.option("--backend", type=click.Choice(BACKENDS), default="local", show_default=True,
                         help="local processes, or a Dask distributed cluster."),
            click.option("--scheduler", default=None, metavar="ADDRESS",
                         help="Dask scheduler to use (backend dask); default: a local cluster."),
            click.option("--seed", type=click.IntRange(min=0), default=None,
                         help="Replace the scenarios' seeds [default: each scenario's own]."),
            click.option("--fresh", is_flag=True, help="Discard earlier trials of the same scenarios (no resume)."),
            click.option("--record", type=click.IntRange(min=0), default=6, show_default=True,
                         help="Trials per scenario recorded for the trajectory plots."),
            click.option("--progress/--no-progress", default=True, show_default=True, help="Show a progress bar."),
            click.option("--plant", type=click.Choice(_plant_names()), default=None,
                         help="The simulator's plant profile, hidden from the AI [default: each scenario's own, "
                              "'exact' unless it says]."),
            click.option("--plants", type=click.IntRange(min=0), default=None,
                         help="Plants drawn per scenario; trial i runs on plant i % N; 0: a new plant every "
                              "trial [default: the scenario's, 10]."),
            click.option("--engine", type=click.Choice(ENGINES), default=None,
                         help="Physics engine [default: the scenario's, mujoco]; rsim needs `make rsim`."),
            click.option("--calibration", default=None, metavar="FILE|auto",
                         help="What the AI believes: a calibration file (sslcombo calibrate), or 'auto' to "
                              "calibrate each plant on its own test bed first (cached) [default: nominal models]."),
            click.option("--ai", default=None, metavar="NAME",
                         help="Which AI plays: 'ours', 'paper-2006' (the paper's system) or "
                              "'paper-2006+IMPROVEMENT+...' [default: the scenario's, ours]."),
            click.option("--vision", type=click.Choice(_vision_names()), default=None,
                         help="The vision profile [default: the scenario's, realistic]."),
            click.option("--adapt", default=None, metavar="FILE",
                         help="Online adaptation: every kick the AI sees updates its kicker and redirect models, "
                              "kept per test bed in FILE (JSON; created if missing) and carried from trial to "
                              "trial: the trials then run one after the other, in order, in one process."),
        ]
        for o in reversed(opts):
            f = o(f)
        return f
    return deco


def _vision_names() -> list[str]:
    from ..data import load_table

    return sorted(load_table("vision.toml"))


def _plant_names() -> list[str]:
    from ..data import load_table

    return sorted(load_table("plants.toml"))


def _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant=None, plants=None,
             engine=None, calibration=None, ai=None, vision=None, adapt=None):
    from ..ai_presets import parse_ai
    from .batch import RunOptions

    if scheduler and backend != "dask":
        raise click.BadParameter("--scheduler needs --backend dask", param_hint="--scheduler")
    if ai is not None:
        try:
            parse_ai(ai)
        except SslComboError as exc:
            raise click.BadParameter(str(exc), param_hint="--ai") from None
    return RunOptions(trials=trials, workers=workers, backend=backend, scheduler=scheduler, seed=seed,
                      fresh=fresh, record=record, progress=progress, plant=plant, plants=plants, engine=engine,
                      calibration=calibration, ai=ai, vision=vision, adapt=adapt)


def _guard(f):
    """Turn the package's errors and interruptions into click errors."""

    @functools.wraps(f)
    def wrapper(*args, **kwargs):
        try:
            return f(*args, **kwargs)
        except SslComboError as exc:
            raise click.ClickException(str(exc)) from None
        except KeyboardInterrupt:
            raise click.ClickException("interrupted: finished trials are kept in the journals; "
                                       "run the same command again to resume") from None
        except OSError as exc:
            raise click.ClickException(f"{exc.filename or ''}: {exc.strerror or exc}") from None
    return wrapper


def _fail_on_errors(doc: dict) -> None:
    from .results import error_summary

    msg = error_summary(doc)
    if msg:
        raise click.ClickException(msg)


def _console():
    from rich.console import Console

    return Console()


@click.command()
@_common(200, "Trials per experiment and system (about +-7 points of 95 % CI).")
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory.")
@_guard
def reproduce(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine, calibration,
              ai, vision, adapt, out):
    """Reproduce the paper's Table 1 twice: the paper's 2006 system and ours, beside the paper.

    Runs on the 'varied' plant unless --plant says otherwise; --ai runs one system only.
    Writes OUT/table1.json (OUT/table1-VISION.json with --vision), OUT/table1.md and a
    trajectory plot per scenario; the trials are journaled under OUT/runs/ (an interrupted run
    resumes).
    """
    from .batch import files_written, wrote_text
    from .table1 import reproduce as run

    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                    calibration, ai, vision, adapt)
    con = _console()
    doc = run(out, opts, console=con)
    stem = f"table1-{vision}" if vision else "table1"
    con.print(wrote_text(files_written(doc, out, stem)), highlight=False)
    _fail_on_errors(doc)


@click.command()
@click.argument("scenario_file")
@_common(None, "Trials [default: the scenario's own].")
@click.option("--out", type=click.Path(file_okay=False), default="results/run", show_default=True,
              help="Output directory.")
@_guard
def run(scenario_file, trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
        calibration, ai, vision, adapt, out):
    """Run any scenario file (or a shipped scenario's name) for N trials.

    Writes OUT/result.json (the same format as table1.json), OUT/result.md and a trajectory
    plot; the trials are journaled under OUT/runs/ (an interrupted run resumes).
    """
    from ..scenario import load_scenario
    from .batch import files_written, run_many, write_results, wrote_text
    from .results import print_table

    s = load_scenario(scenario_file)
    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                    calibration, ai, vision, adapt)
    sets, w, b = run_many([s], out, opts)
    doc = write_results(sets, out, "result", workers=w, backend=b, title=f"Success rate: {s.name}")
    con = _console()
    print_table(doc, con, title=f"{s.name}")
    con.print(wrote_text(files_written(doc, out, "result")), highlight=False)
    _fail_on_errors(doc)


@click.group()
def study():
    """Studies beyond the paper: the 2x2 table, the angle and distance sweeps, real opponents."""


def _study_command(name: str, default_trials: int, doc: str):
    @study.command(name=name, help=doc)
    @_common(default_trials, "Trials per point.")
    @click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
                  help="Output directory (files go to OUT/study/).")
    @_guard
    def cmd(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine, calibration,
            ai, vision, adapt, out):
        from .studies import STUDIES, run_studies

        opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                        calibration, ai, vision, adapt)
        names = [n for n in STUDIES if n != "ablation"] if name == "all" else [name]  # the ablation is its own
        docs = run_studies(names, out, opts)
        from .batch import wrote_text

        study_dir = Path(out) / "study"
        click.echo(wrote_text(sorted(p for n in names for p in study_dir.glob(f"{n}.*"))))
        errors = sum(e.get("errors", 0) for d in docs.values() for e in d.get("experiments", ())) + \
            sum(p.get("errors", 0) for d in docs.values() for p in d.get("points", ()))
        if errors:
            raise click.ClickException(f"{errors} trial(s) raised an error and were left out of the results "
                                       f"(see the journals); they are retried when the same command runs again")
    return cmd


_study_command("2x2", 400, "Both arrangements (90 and 30 deg) x both control modes of B.")
_study_command("angle", 100, "Success rate against the redirect angle at B (0-120 deg), both modes.")
_study_command("distance", 100, "Success rate against the pass distance A-B, both modes.")
_study_command("opponents", 100, "Shot vs direct pass vs 1-2-3 against an active goalie and an interceptor.")
_study_command("ablation", 100, "From the paper's 2006 system, our improvements one at a time: points gained "
               "in each experiment and on random arrangements (on the varied plant unless --plant).")
_study_command("all", 100, "Every study.")


@study.command(name="engines")
@_common(400, "Trials per experiment on each MuJoCo test bed (drawn plants: trial i on plant i % --plants).")
@click.option("--rsim-trials", type=click.IntRange(min=1, max=MAX_TRIALS), default=100, show_default=True,
              help="Trials per experiment on rSim (slower than our simulator).")
@click.option("--beds", default=None, metavar="LIST",
              help="Comma-separated test beds to run [default: all of: mujoco exact, mujoco varied, "
                   "mujoco grsim-like, mujoco rsim-like, rsim].")
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory (files go to OUT/study/).")
@_guard
def engines_cmd(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                calibration, ai, vision, adapt, rsim_trials, beds, out):
    """Experiments 1-3 on MuJoCo with each plant profile and on rSim: the AI on test beds it does not know."""
    from .backends import make_backend
    from .engines_study import TEST_BEDS, engines

    if plant is not None or engine is not None:
        raise click.BadParameter("the engines study runs every test bed; use --beds to choose", param_hint="--plant")
    chosen = TEST_BEDS
    if beds:
        names = [b.strip() for b in beds.split(",") if b.strip()]
        known = {b[0]: b for b in TEST_BEDS}
        bad = [b for b in names if b not in known]
        if bad:
            raise click.BadParameter(f"unknown test beds {bad}; expected some of {list(known)}", param_hint="--beds")
        chosen = tuple(known[b] for b in names)
    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, None, plants, None, calibration,
                    ai, vision, adapt)
    be = make_backend(opts.backend, opts.workers, opts.scheduler)
    try:
        doc = engines(out, opts, backend=be, rsim_trials=rsim_trials, beds=chosen)
    finally:
        be.close()
    click.echo(f"wrote {Path(out) / 'study' / 'engines.json'} and {Path(out) / 'study' / 'engines.md'}")
    _fail_on_errors(doc)


def _situation_run_options(f):
    """--workers, --backend and --progress of the studies that run one trial per random situation."""
    for opt in reversed((click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True),
                         click.option("--backend", type=click.Choice(BACKENDS), default="local", show_default=True),
                         click.option("--progress/--no-progress", default=False, show_default=True))):
        f = opt(f)
    return f


@study.command(name="success-model")
@click.option("--trials", type=click.IntRange(min=40), default=900, show_default=True,
              help="Monte Carlo trials (random situations, B and C placed at random, random kick speeds).")
@click.option("--seed", type=click.IntRange(min=0), default=1, show_default=True)
@_situation_run_options
@click.option("--model-out", type=click.Path(dir_okay=False), default=None,
              help="Also write the model here (e.g. src/sslcombo/data/success_model.json, the shipped one).")
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory (files go to OUT/success/).")
@click.option("--fit-only", is_flag=True, default=False,
              help="Fit on those of the trials already in OUT/success/trials-seedS.jsonl; run none.")
@click.option("--on-policy", "on_policy", type=click.IntRange(min=0), default=0, show_default=True,
              help="Also this many trials at the search's own choices (random situations, positioning = search, "
                   "with the model the package ships), into OUT/success/trials-onpolicy-seedP.jsonl.")
@click.option("--on-policy-seed", type=click.IntRange(min=0), default=None,
              help="The on-policy trials' seed (must differ from --seed and from the study's).")
@_guard
def success_model_cmd(trials, seed, workers, backend, progress, model_out, out, fit_only, on_policy, on_policy_seed):
    """Fit the success model P(success | features) of the 1-2-3 shoot and the direct pass on our trials.

    Runs (or resumes) the trials into OUT/success/trials-seedS.jsonl, fits one logistic regression
    per play on the first 75 %, scores the last 25 % (Brier score beside a constant rate) and
    writes OUT/success/success_model.json, report.json and reliability.png.
    """
    from .success_data import make_model

    rep = make_model(out, trials, seed, workers=workers, backend=backend, progress=progress, model_out=model_out,
                     fit_only=fit_only, on_policy=on_policy, on_policy_seed=on_policy_seed)
    for play, r in rep["plays"].items():
        click.echo(f"{play}: {r['trials']} trials ({r['held_out']} held out), held-out Brier {r['brier']:.3f} "
                   f"vs constant rate {r['brier_constant']:.3f}; success rate {100 * r['train_success_rate']:.0f} %")
    click.echo(f"wrote {Path(out) / 'success'}/success_model.json, report.json, reliability.png")


@study.command(name="positioning")
@click.option("--situations", type=click.IntRange(min=2), default=60, show_default=True,
              help="Random starting situations (each played 4 ways: 2 positionings x 2 defences).")
@click.option("--seed", type=click.IntRange(min=0), default=2, show_default=True)
@_situation_run_options
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory (files go to OUT/study/).")
@_guard
def positioning_cmd(situations, seed, workers, backend, progress, out):
    """The paper's triangle against the real-time search, from random situations, two defences."""
    from .positioning_study import positioning_study

    doc = positioning_study(out, situations, seed, workers=workers, backend=backend, progress=progress)
    for c in doc["cells"].values():
        click.echo(f"{c['defence']:>10} {c['positioning']:>8}: {c['count']}/{c['trials']} = {100 * c['rate']:.0f} % "
                   f"({100 * c['ci95'][0]:.0f}-{100 * c['ci95'][1]:.0f}), xG/attempt {c['xg_per_attempt']:.2f}")
    click.echo(f"wrote {Path(out) / 'study'}/positioning.json, .md, .png")
    if doc["errors"]:
        raise click.ClickException(f"{doc['errors']} trial(s) raised an error; they are retried when the command runs again")


def _defence(value):
    from .situations import DEFENCES

    if value is not None and value not in DEFENCES:
        raise click.BadParameter(f"unknown defence {value!r}; expected one of {list(DEFENCES)}", param_hint="--defence")
    return value


def _switch(value: str):
    from .situations import DEFENCES

    names = tuple(v.strip() for v in value.split(",") if v.strip())
    bad = [n for n in names if n not in DEFENCES]
    if len(names) < 2 or bad:
        raise click.BadParameter(f"need two or more defences, comma-separated, of {list(DEFENCES)}; got {value!r}",
                                 param_hint="--switch")
    return names


_SWITCH_DEFAULT = "stationary keeper,active keeper"


@study.command(name="selection")
@click.option("--situations", type=click.IntRange(min=2), default=40, show_default=True,
              help="Random open-play situations per defence (every play runs each of them).")
@click.option("--seed", type=click.IntRange(min=0), default=16, show_default=True, help="Seed of the situations.")
@click.option("--workers", type=click.IntRange(min=1), default=1, show_default=True, help="Parallel workers.")
@click.option("--replays", type=click.IntRange(min=1), default=20, show_default=True,
              help="Replays of the adaptive selector on the measured outcomes, per rule and defence.")
@click.option("--switch", default=_SWITCH_DEFAULT, show_default=True, help="The switching opponent's defences.")
@click.option("--fresh", is_flag=True, help="Discard earlier trials of the study (no resume).")
@click.option("--progress/--no-progress", default=True, show_default=True)
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory (files go to OUT/study/).")
@_guard
def selection_cmd(situations, seed, workers, replays, switch, fresh, progress, out):
    """play = auto vs each forced play on random situations, per defence, and the adaptive selector replayed."""
    from .selection_study import selection_study

    doc = selection_study(out, seed=seed, situations=situations, workers=workers, fresh=fresh, progress=progress,
                          n_replays=replays, switch=_switch(switch))
    click.echo(f"wrote {Path(out) / 'study' / 'selection.json'}, selection.md and selection-replay.png "
               f"({len(doc['experiments'])} defences x {situations} situations)")


@study.command(name="adaptive")
@click.option("--defence", default=None, help="A fixed defence [default: the switching opponent].")
@click.option("--switch", default=_SWITCH_DEFAULT, show_default=True,
              help="Without --defence: the defences the opponent switches between.")
@click.option("--period", type=click.IntRange(min=1), default=50, show_default=True,
              help="Episodes between the switching opponent's changes.")
@click.option("--episodes", type=click.IntRange(min=1), default=300, show_default=True)
@click.option("--rule", type=click.Choice(["thompson", "stp"]), default="thompson", show_default=True)
@click.option("--seed", type=click.IntRange(min=0), default=16, show_default=True, help="Seed of the situations.")
@click.option("--adapt", "adapt_file", type=click.Path(dir_okay=False), default=None,
              help="The learner's file: loaded at the start if it exists, saved (atomically) after every episode.")
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory (files go to OUT/study/).")
@_guard
def adaptive_cmd(defence, switch, period, episodes, rule, seed, adapt_file, out):
    """The adaptive selector learning on the simulator, episode after episode; learning curves."""
    from .selection_study import adaptive_study

    doc = adaptive_study(out, defence=_defence(defence), switch=_switch(switch), period=period, episodes=episodes,
                         seed=seed, rule=rule, adapt_file=adapt_file,
                         progress=lambda i: click.echo(f"episode {i + 1}/{episodes}", err=True) if (i + 1) % 25 == 0
                         else None)
    c = doc["check"]
    click.echo(f"goal rate from episode {doc['late_start']}: {doc['late_rate']}; {c['same']} of {c['compared']} "
               f"episodes that the study also ran gave the study's outcome; curves in {Path(out) / 'study' / 'adaptive.png'}")


_STUDY_OUT = click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
                          help="Output directory (files go to OUT/study/).")


@study.command(name="learning")
@_common(200, "Consecutive episodes on each plant.")
@click.option("--scenario", "scenario_name", default="experiment-3", show_default=True,
              help="The scenario played (a shipped name or a file).")
@click.option("--window", type=click.IntRange(min=1), default=25, show_default=True,
              help="Episodes per point of the curve.")
@_STUDY_OUT
@_guard
def learning_cmd(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                 calibration, ai, vision, adapt, scenario_name, window, out):
    """Online adaptation from the nominal models: success per window of consecutive episodes on plants the
    AI does not know (default: 4 plants of 'varied'), a curve per plant and their mean, against the nominal
    models on the same plants and seeds."""
    from .learning import PLANTS, learning_curve

    if adapt is not None:
        raise click.BadParameter("the learning study keeps its own adaptation file in OUT/study/", param_hint="--adapt")
    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, None, None, engine,
                    calibration, ai, vision)
    doc = learning_curve(out, opts, scenario=scenario_name, plant=plant or "varied", plants=plants or PLANTS,
                         episodes=trials, window=window)
    click.echo(f"wrote {Path(out) / 'study' / 'learning.json'}, learning.md and learning.png")
    _fail_on_errors(doc)


@study.command(name="arrangements")
@_common(10, "Trials per arrangement and control of B.")
@click.option("--arrangements", type=click.IntRange(min=1), default=40, show_default=True,
              help="Random arrangements drawn (Division A and B fields in turn).")
@click.option("--arrangement-seed", type=click.IntRange(min=0), default=1313, show_default=True,
              help="Seed of the generator that draws the arrangements.")
@click.option("--controls", type=click.Choice(B_CONTROLS), multiple=True, default=B_CONTROLS, show_default=True,
              help="B's controls to run (repeat the option for several).")
@_STUDY_OUT
@_guard
def arrangements_cmd(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                     calibration, ai, vision, adapt, arrangements, arrangement_seed, controls, out):
    """The 1-2-3 shoot on random arrangements (redirect angle 20-110 deg, legs 0.8-2.5 m, Division A and B
    fields, a standing keeper), B perpendicular vs along the pass line; --calibration auto calibrates each
    plant once per field first."""
    from .arrangements_study import arrangements_study
    from .backends import make_backend

    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                    calibration, ai, vision, adapt)
    be = make_backend(opts.backend, opts.workers, opts.scheduler)
    try:
        doc = arrangements_study(out, opts, arrangements=arrangements, arrangement_seed=arrangement_seed, backend=be,
                                 controls=tuple(controls), echo=lambda m: click.echo(m, err=True))
    finally:
        be.close()
    for mode, s in doc["summary"].items():
        a = s["all"]
        click.echo(f"B {mode}: {a['success']}/{a['trials']} = {100 * a['rate']:.0f} % "
                   f"({100 * a['ci95'][0]:.0f}-{100 * a['ci95'][1]:.0f}) on {a['arrangements']} arrangements"
                   if a["rate"] is not None else f"B {mode}: no result")
    click.echo(f"wrote {Path(out) / 'study'}/arrangements.json, arrangements.md and arrangements.png")
    _fail_on_errors(doc)


@study.command(name="finish-table")
@_common(2, "Trials per arrangement and finish of C.")
@click.option("--arrangements", type=click.IntRange(min=1), default=40, show_default=True,
              help="Random arrangements drawn (Division A and B fields in turn).")
@click.option("--arrangement-seed", type=click.IntRange(min=0), default=2718, show_default=True,
              help="Seed of the generator that draws them (not the arrangements study's 1313).")
@_STUDY_OUT
@_guard
def finish_table_cmd(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                     calibration, ai, vision, adapt, arrangements, arrangement_seed, out):
    """C's finish table: the one-touch shot against receive-then-shoot on random arrangements, per bin of C's
    turn; the play chooses C's finish from it (copy study/finish_table.json to src/sslcombo/data/ to ship it)."""
    import sys

    from .backends import make_backend
    from .finish_table import finish_table_study, markdown

    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                    calibration, ai, vision, adapt)
    be = make_backend(opts.backend, opts.workers, opts.scheduler)
    try:
        table = finish_table_study(out, opts, arrangements=arrangements, arrangement_seed=arrangement_seed,
                                   command=" ".join(["sslcombo", *sys.argv[1:]]), backend=be,
                                   echo=lambda m: click.echo(m, err=True))
    finally:
        be.close()
    click.echo(markdown(table))
    click.echo(f"wrote {Path(out) / 'study'}/finish_table.json and finish_table.md")
