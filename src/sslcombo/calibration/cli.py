"""What ``sslcombo calibrate`` (``protocol.calibrate_cli``) prints and how it runs the routine: the
progress bar and the table of what was measured."""

from __future__ import annotations

def run_with_progress(run, bed, nominal, rng, budget, sim_time_cap, info, quiet):
    """The routine, with a progress bar unless ``quiet``."""
    from rich.console import Console
    from rich.progress import BarColumn, MofNCompleteColumn, Progress, TextColumn, TimeElapsedColumn

    if quiet:
        return run(bed, nominal, rng, budget_s=budget, sim_time_cap=sim_time_cap, info=info)
    with Progress(TextColumn("{task.description:<14}"), BarColumn(), MofNCompleteColumn(), TimeElapsedColumn(),
                  console=Console(stderr=True), transient=True) as bar:
        task = bar.add_task("start", total=1)

        def progress(stage: str, done: int, total: int) -> None:
            bar.update(task, description=stage, completed=done, total=max(total, 1))

        return run(bed, nominal, rng, budget_s=budget, sim_time_cap=sim_time_cap, progress=progress, info=info)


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
