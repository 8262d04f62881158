"""``sslcombo calibrate``: calibrate a test bed from vision alone, print what was measured, write the file."""

from __future__ import annotations

import click

PLANTS = ("exact", "varied", "grsim-like", "rsim-like")


@click.command(name="calibrate")
@click.option("--engine", type=click.Choice(["mujoco", "rsim"]), default="mujoco", show_default=True,
              help="The embedded engine to calibrate (the network targets grsim/erforce are not built yet).")
@click.option("--plant", type=click.Choice(PLANTS), default="exact", show_default=True,
              help="The hidden plant profile the embedded engine runs on.")
@click.option("--plant-seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Which plant of the profile (the same seed gives the same plant as in episodes and runs).")
@click.option("--field", default="f180-2006", show_default=True, help="Field preset.")
@click.option("--profile", default="cmrd2006", show_default=True, help="Nominal robot profile (limits, geometry).")
@click.option("--robots", type=click.IntRange(2, 8), default=3, show_default=True,
              help="Our robots (blue ids 0..N-1, the scenarios' A, B, C first).")
@click.option("--budget", type=click.FloatRange(min=1.0), default=300.0, show_default=True,
              help="Wall-time budget [s]; the plan is cut at a trial boundary when it runs out.")
@click.option("--sim-time-cap", type=click.FloatRange(min=1.0), default=1800.0, show_default=True,
              help="Cap on the bed's simulated time [s].")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Seed of the routine (layouts, jitter, hold-out folds) and of the engine's noise.")
@click.option("--out", "out", type=click.Path(dir_okay=False), default="calibration.toml", show_default=True,
              help="Calibration file to write (TOML, written atomically).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def calibrate(engine, plant, plant_seed, field, profile, robots, budget, sim_time_cap, seed, out, quiet) -> None:
    """Calibrate the ball, the kickers, the redirect and each robot's response on a test bed.

    The routine sees only vision frames and the robots' feedback, never the engine's truth."""
    import numpy as np
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    from ..errors import SslComboError
    from ..profiles import load_robot_profile
    from .embedded import embedded_bed
    from .file import save_calibration
    from .routine import calibrate as run

    console = Console(stderr=True)
    try:
        nominal = load_robot_profile(profile)
        engine_rng, routine_rng = np.random.default_rng(seed).spawn(2)
        bed, _ = embedded_bed(engine=engine, plant=plant, plant_seed=plant_seed, field=field, profile=profile,
                              robots=robots, rng=engine_rng)
        info = {"plant": plant, "plant_seed": plant_seed, "field": field, "robot_profile": profile, "seed": seed}
        if quiet:
            cal = run(bed, nominal, routine_rng, budget_s=budget, sim_time_cap=sim_time_cap, info=info)
        else:
            with Progress(TextColumn("{task.description:<14}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                          console=console, transient=True) as bar:
                task = bar.add_task("start", total=1)

                def progress(stage: str, done: int, total: int) -> None:
                    bar.update(task, description=stage, completed=done, total=max(total, 1))

                cal = run(bed, nominal, routine_rng, budget_s=budget, sim_time_cap=sim_time_cap, progress=progress,
                          info=info)
        path = save_calibration(cal, out)
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    click.echo(summary(cal))
    click.echo(f"wrote {path}")


def summary(cal) -> str:
    """A short table of what the calibration measured."""
    m, v, b, r = cal.measured, cal.vision, cal.ball, cal.redirect
    lines = [f"calibrated {m.target} ({m.field}, {m.robot_profile}) in {m.wall_time_s:.1f} s wall, "
             f"{m.sim_time_s:.0f} s bed time{'' if m.complete else '  (budget ran out: plan cut short)'}",
             f"vision    {v.rate:.0f} Hz, delay {v.delay * 1000:.0f} ms, {v.frame_drop:.0%} frames dropped, "
             f"{v.ball_miss:.0%} ball misses, ball sigma {v.ball_sigma * 1000:.1f} mm",
             f"ball      slide {b.model.acc_slide:.2f} m/s^2, roll {b.model.acc_roll:.3f} m/s^2, switch "
             f"{b.model.k_switch:.2f}{'  (early drop)' if b.early_drop else ''}; {b.kicks} kicks, "
             f"{b.speed_min:.1f}-{b.speed_max:.1f} m/s, residual {b.rms * 1000:.1f} mm rms",
             f"redirect {r.chosen}: normal {r.model.normal_damping:+.3f}, tangential {r.model.tangential_keep:.3f}, "
             f"kick {r.model.kick_gain:.3f}; immediate {r.immediate.normal_damping:.2f} / "
             f"{r.immediate.tangential_keep:.2f} / {r.immediate.kick_gain:.2f}, spin kept "
             f"{r.immediate.spin_kept:.2f} (bends {r.bend_deg:.0f} deg, settles in {r.settle_time:.2f} s)",
             f"          {r.redirects} redirects ({r.missed} missed, {r.skipped} skipped), redirect angle "
             f"{r.angle_min:.0f}-{r.angle_max:.0f} deg, incoming {r.speed_in_min:.1f}-{r.speed_in_max:.1f} m/s",
             "          held out (k-fold), settled direction: "
             + ", ".join(f"{s.name} {s.rms_deg:.1f} deg rms" for s in r.scores),
             "",
             "robot      kick gain  offset   radio    lag    drive gain  latency",
             ]
    for k, x in zip(cal.kicker, cal.response):
        lines.append(f"{k.team} {k.robot_id:<5} {k.gain:9.3f} {k.offset:+7.2f} {x.command_delay * 1000:6.1f} ms "
                     f"{x.time_constant * 1000:4.0f} ms {x.gain:9.3f}  {x.latency * 1000:5.0f} ms")
    return "\n".join(lines)
