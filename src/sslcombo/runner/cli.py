"""``sslcombo episode``: run one episode of a scenario, print how it ended, save its recording."""

from __future__ import annotations

import json

import click


@click.command(name="episode")
@click.argument("scenario", required=False)
@click.option("--seed", type=int, default=None, help="Episode seed (default: the scenario's seed).")
@click.option("--out", "out", type=click.Path(dir_okay=False), default=None,
              help="Write the recording here (.json or .json.gz).")
@click.option("--replay", "replay_path", type=click.Path(exists=True, dir_okay=False), default=None,
              help="Instead: re-run this recording and check that it replays identically.")
@click.option("--json", "as_json", is_flag=True, help="Print the result as JSON.")
@click.option("--plant", default=None, help="The simulator's plant profile (exact, varied, grsim-like, rsim-like) "
                                            "[default: the scenario's].")
@click.option("--plant-seed", type=click.IntRange(min=0), default=None,
              help="Which plant of the profile [default: the episode seed].")
@click.option("--engine", type=click.Choice(["mujoco", "rsim"]), default=None,
              help="Physics engine [default: the scenario's, mujoco].")
def episode(scenario: str | None, seed: int | None, out: str | None, replay_path: str | None, as_json: bool,
            plant: str | None, plant_seed: int | None, engine: str | None) -> None:
    """Run one episode of SCENARIO (a scenario file or a shipped name such as experiment-1).

    With --replay FILE, re-run a recording's scenario and seed and check it is identical."""
    from .. import recording
    from ..errors import SslComboError

    try:
        if replay_path is not None:
            from .replay import replay

            ignored = [f"SCENARIO {scenario!r}" if scenario is not None else None,
                       *(f"--{n}" for n, v in (("seed", seed), ("out", out), ("plant", plant),
                                               ("plant-seed", plant_seed), ("engine", engine),
                                               ("json", as_json or None)) if v is not None)]
            ignored = [x for x in ignored if x]
            if ignored:
                raise click.UsageError(f"--replay re-runs the recording's own scenario, seed and plant; "
                                       f"it cannot take {', '.join(ignored)} as well (drop them, or drop --replay)")

            result, check = replay(replay_path)
            click.echo(f"replay of {replay_path}: {check.detail} ({check.frames} frames)")
            if not check.identical:
                raise SystemExit(1)
            return
        from ..scenario import load_scenario
        from .episode import run_episode

        if scenario is None:
            raise click.UsageError("give a SCENARIO (or --replay FILE)")

        s = load_scenario(scenario)
        s = s.with_(**{k: v for k, v in (("plant", plant), ("engine", engine)) if v is not None})
        result = run_episode(s, s.seed if seed is None else seed, record=out is not None, plant_seed=plant_seed)
        if out is not None:
            recording.save(result.recording, out)
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    summary = {"scenario": result.scenario, "seed": result.seed, "outcome": result.outcome,
               "failure": result.failure, "play": result.play, "duration": result.duration,
               "metrics": {k: v for k, v in result.metrics.items() if k not in ("kicks", "decisions", "plant")},
               "plant": result.metrics.get("plant"),
               "decisions": [d["branch"] for d in result.metrics.get("decisions", [])]}
    if as_json:
        click.echo(json.dumps(summary, default=str))
        return
    click.echo(f"{result.scenario} seed {result.seed}: {result.outcome}"
               + (f" ({result.failure})" if result.failure else "") + f", play {result.play}, "
               f"{result.duration:.2f} s")
    click.echo("decisions: " + ", ".join(summary["decisions"]))
    p = summary["plant"]
    if p and p.get("seed") is not None:
        click.echo(f"plant {p['profile']} seed {p['seed']}: ball {p['ball']['acc_slide']:.2f} / {p['ball']['acc_roll']:.2f} "
                   f"m/s^2, switch {p['ball']['k_switch']:.2f}; redirect {p['redirect']['normal_damping']:.2f} / "
                   f"{p['redirect']['tangential_keep']:.2f}, spin kept {p['redirect']['keep_spin']}; vision delay "
                   f"{1000 * p['vision']['delay']:.0f} ms, radio {1000 * p['vision']['command_delay']:.0f} ms, "
                   f"{100 * p['vision']['frame_drop']:.0f} % frames dropped")
    for k, v in summary["metrics"].items():
        click.echo(f"  {k}: {v:.3f}" if isinstance(v, float) else f"  {k}: {v}")
    if out is not None:
        click.echo(f"recording: {out}")
