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
from ..scenario import ENGINES
from .backends import BACKENDS


def _common(default_trials: int | None, trials_help: str):
    def deco(f):
        opts = [
            click.option("--trials", type=click.IntRange(min=1), default=default_trials, show_default=True,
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
            click.option("--adapt", default=None, metavar="FILE",
                         help="Online adaptation: every kick the AI sees updates its kicker and redirect models, "
                              "kept per test bed in FILE (JSON; created if missing) and carried from trial to "
                              "trial: the trials then run one after the other, in order, in one process."),
        ]
        for o in reversed(opts):
            f = o(f)
        return f
    return deco


def _plant_names() -> list[str]:
    from ..data import load_table

    return sorted(load_table("plants.toml"))


def _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant=None, plants=None,
             engine=None, calibration=None, adapt=None):
    from .batch import RunOptions

    if scheduler and backend != "dask":
        raise click.BadParameter("--scheduler needs --backend dask", param_hint="--scheduler")
    return RunOptions(trials=trials, workers=workers, backend=backend, scheduler=scheduler, seed=seed,
                      fresh=fresh, record=record, progress=progress, plant=plant, plants=plants, engine=engine,
                      calibration=calibration, adapt=adapt)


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
@_common(400, "Trials per experiment (about +-5 points of 95 % CI).")
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory.")
@_guard
def reproduce(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine, calibration,
              adapt, out):
    """Reproduce the paper's Table 1: the three experiments, side by side with the paper.

    Writes OUT/table1.json, OUT/table1.md and OUT/experiment-N-trajectories.png; the trials
    are journaled under OUT/runs/ (an interrupted run resumes).
    """
    from .table1 import reproduce as run

    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                    calibration, adapt)
    con = _console()
    doc = run(out, opts, console=con)
    con.print(f"wrote {Path(out) / 'table1.json'}, {Path(out) / 'table1.md'} and "
              f"{sum(1 for e in doc['experiments'] if e.get('trajectories'))} trajectory plot(s) in {out}/")
    _fail_on_errors(doc)


@click.command()
@click.argument("scenario_file")
@_common(None, "Trials [default: the scenario's own].")
@click.option("--out", type=click.Path(file_okay=False), default="results/run", show_default=True,
              help="Output directory.")
@_guard
def run(scenario_file, trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
        calibration, adapt, out):
    """Run any scenario file (or a shipped scenario's name) for N trials.

    Writes OUT/result.json (the same format as table1.json), OUT/result.md and a trajectory
    plot; the trials are journaled under OUT/runs/ (an interrupted run resumes).
    """
    from ..scenario import load_scenario
    from .batch import run_many, write_results
    from .results import print_table

    s = load_scenario(scenario_file)
    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                    calibration, adapt)
    sets, w, b = run_many([s], out, opts)
    doc = write_results(sets, out, "result", workers=w, backend=b, title=f"Success rate: {s.name}")
    con = _console()
    print_table(doc, con, title=f"{s.name}")
    con.print(f"wrote {Path(out) / 'result.json'} and {Path(out) / 'result.md'}")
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
    def cmd(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine, calibration, adapt,
            out):
        from .studies import STUDIES, run_studies

        opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                    calibration, adapt)
        names = list(STUDIES) if name == "all" else [name]
        docs = run_studies(names, out, opts)
        click.echo(f"wrote {', '.join(names)} to {Path(out) / 'study'}/")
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
_study_command("all", 100, "Every study.")


@study.command(name="engines")
@_common(400, "Trials per experiment on each MuJoCo test bed (drawn plants: trial i on plant i % --plants).")
@click.option("--rsim-trials", type=click.IntRange(min=1), default=100, show_default=True,
              help="Trials per experiment on rSim (slower than our simulator).")
@click.option("--beds", default=None, metavar="LIST",
              help="Comma-separated test beds to run [default: all of: mujoco exact, mujoco varied, "
                   "mujoco grsim-like, mujoco rsim-like, rsim].")
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory (files go to OUT/study/).")
@_guard
def engines_cmd(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                calibration, adapt, rsim_trials, beds, out):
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
                    adapt)
    be = make_backend(opts.backend, opts.workers, opts.scheduler)
    try:
        doc = engines(out, opts, backend=be, rsim_trials=rsim_trials, beds=chosen)
    finally:
        be.close()
    click.echo(f"wrote {Path(out) / 'study' / 'engines.json'} and engines.md")
    _fail_on_errors(doc)


@study.command(name="learning")
@_common(200, "Consecutive episodes on each plant.")
@click.option("--scenario", "scenario_name", default="experiment-3", show_default=True,
              help="The scenario played (a shipped name or a file).")
@click.option("--window", type=click.IntRange(min=1), default=25, show_default=True,
              help="Episodes per point of the curve.")
@click.option("--out", type=click.Path(file_okay=False), default="results", show_default=True,
              help="Output directory (files go to OUT/study/).")
@_guard
def learning_cmd(trials, workers, backend, scheduler, seed, fresh, record, progress, plant, plants, engine,
                 calibration, adapt, scenario_name, window, out):
    """Online adaptation from the nominal models: success per window of consecutive episodes on plants the
    AI does not know (default: 1 plant of 'varied'), against the nominal models on the same plants and seeds."""
    from .learning import learning_curve

    if adapt is not None:
        raise click.BadParameter("the learning study keeps its own adaptation file in OUT/study/", param_hint="--adapt")
    opts = _options(trials, workers, backend, scheduler, seed, fresh, record, progress, None, None, engine,
                    calibration)
    doc = learning_curve(out, opts, scenario=scenario_name, plant=plant or "varied", plants=plants or 1,
                         episodes=trials, window=window)
    click.echo(f"wrote {Path(out) / 'study' / 'learning.json'}, learning.md and learning.png")
    _fail_on_errors(doc)
