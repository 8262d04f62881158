"""``sslcombo calibrate``: calibrate a test bed -- an embedded engine on a hidden plant, or a simulator on
the network (``network_bed.NetworkBed``) -- from vision alone, print what was measured, write the file."""

from __future__ import annotations

import click

from ..calibration.cli import run_with_progress, summary
from .ports import (GRSIM_COMMAND_PORT, LOOPBACK, SIM_BLUE_PORT, SIM_CONTROL_PORT, SIM_VISION_PORT, SIM_YELLOW_PORT,
                    TARGETS, VISION_GROUP)

PLANTS = ("exact", "varied", "grsim-like", "rsim-like")


@click.command(name="calibrate")
@click.option("--target", type=click.Choice(sorted(TARGETS)), default=None,
              help="Calibrate a simulator on the network instead of an embedded engine: sslcombo (ours, served by "
                   "`sslcombo sim serve`), grsim or erforce; sets the command protocol and the league's ports.")
@click.option("--engine", type=click.Choice(["mujoco", "rsim"]), default=None,
              help="The embedded engine to calibrate (without --target). [default: mujoco]")
@click.option("--plant", type=click.Choice(PLANTS), default=None,
              help="The hidden plant profile the embedded engine runs on. [default: exact]")
@click.option("--plant-seed", type=click.IntRange(min=0), default=None,
              help="Which plant of the profile (the same seed gives the same plant as in episodes and runs). "
                   "[default: 0]")
@click.option("--field", default="f180-2006", show_default=True,
              help="Field preset of the embedded engine (a network target's field comes from its geometry packet).")
@click.option("--profile", default="cmrd2006", show_default=True, help="Nominal robot profile (limits, geometry).")
@click.option("--robots", type=click.IntRange(2, 8), default=3, show_default=True,
              help="Our robots (ids 0..N-1 of our team, the scenarios' A, B, C first).")
@click.option("--team", type=click.Choice(["blue", "yellow"]), default="blue", show_default=True,
              help="Our team on a network target.")
@click.option("--protocol", type=click.Choice(["simulation", "grsim"]), default=None,
              help="Command protocol on a network target (default: the target's): the ssl-simulation-protocol "
                   "(commands, teleports, ball-sensor feedback) or grSim's legacy packets (commands, replacement).")
@click.option("--vision", "vision", default=None,
              help=f"Where the target's SSL vision arrives, HOST:PORT (multicast group or local unicast). "
                   f"[default: {VISION_GROUP}:{SIM_VISION_PORT}]")
@click.option("--interface", "interfaces", multiple=True,
              help="Interface address to join multicast vision on (repeatable). [default: the target's]")
@click.option("--simulator", "sim_host", default=LOOPBACK, show_default=True, help="The target's host.")
@click.option("--control-port", default=SIM_CONTROL_PORT, show_default=True, help="Simulation protocol: teleports.")
@click.option("--blue-port", default=SIM_BLUE_PORT, show_default=True, help="Simulation protocol: blue commands.")
@click.option("--yellow-port", default=SIM_YELLOW_PORT, show_default=True, help="Simulation protocol: yellow commands.")
@click.option("--grsim-port", default=GRSIM_COMMAND_PORT, show_default=True,
              help="grSim protocol: commands and replacement.")
@click.option("--connect-timeout", type=click.FloatRange(min=0.1), default=5.0, show_default=True,
              help="[s] How long to wait for the target's vision and geometry.")
@click.option("--budget", type=click.FloatRange(min=1.0), default=300.0, show_default=True,
              help="Wall-time budget [s]; the plan is cut at a trial boundary when it runs out.")
@click.option("--sim-time-cap", type=click.FloatRange(min=1.0), default=1800.0, show_default=True,
              help="Cap on the bed's simulated time [s].")
@click.option("--seed", type=click.IntRange(min=0), default=0, show_default=True,
              help="Seed of the routine (layouts, jitter, hold-out folds) and of an embedded engine's noise.")
@click.option("--out", "out", type=click.Path(dir_okay=False), default="calibration.toml", show_default=True,
              help="Calibration file to write (TOML, written atomically).")
@click.option("--quiet", is_flag=True, help="No progress bar.")
def calibrate(target, engine, plant, plant_seed, field, profile, robots, team, protocol, vision, interfaces, sim_host,
              control_port, blue_port, yellow_port, grsim_port, connect_timeout, budget, sim_time_cap, seed, out,
              quiet) -> None:
    """Calibrate the ball, the kickers, the redirect and each robot's response on a test bed.

    The test bed is an embedded engine on a hidden plant (--engine, --plant), or a simulator on the
    network (--target: vision from SSL-Vision packets, commands and placements over the simulation
    protocol or grSim's). The routine sees only vision frames and the robots' feedback, never a
    simulator's truth; on the network it infers the kicks from vision (neither protocol reports them).

    \b
    sslcombo calibrate --plant varied --plant-seed 3 --out cal.toml
    sslcombo sim serve --plant varied --plant-seed 3 --lockstep blue --fast &
    sslcombo calibrate --target sslcombo --out cal-net.toml
    """
    import numpy as np

    from ..calibration.file import save_calibration
    from ..calibration.routine import calibrate as run
    from ..errors import SslComboError
    from ..profiles import load_robot_profile

    bed = None
    try:
        nominal = load_robot_profile(profile)
        engine_rng, routine_rng = np.random.default_rng(seed).spawn(2)
        if target is None:
            from ..calibration.embedded import embedded_bed

            plant, plant_seed = plant or "exact", 0 if plant_seed is None else plant_seed
            bed, _ = embedded_bed(engine=engine or "mujoco", plant=plant, plant_seed=plant_seed, field=field,
                                  profile=profile, robots=robots, rng=engine_rng)
            info = {"plant": plant, "plant_seed": plant_seed, "field": field, "robot_profile": profile, "seed": seed}
        else:
            given = [name for name, v in (("--engine", engine), ("--plant", plant), ("--plant-seed", plant_seed))
                     if v is not None]
            if given:
                raise click.UsageError(f"{', '.join(given)} {'is' if len(given) == 1 else 'are'} for the embedded "
                                       f"engine; --target {target} is a simulator on the network, which runs its own "
                                       f"plant (e.g. `sslcombo sim serve --plant varied --plant-seed 3`)")
            bed = network_bed(target, protocol, vision, interfaces, sim_host, control_port, blue_port, yellow_port,
                              grsim_port, team, robots, nominal, connect_timeout)
            info = {"plant": "", "plant_seed": None, "field": bed.field.name, "robot_profile": profile, "seed": seed}
        cal = run_with_progress(run, bed, nominal, routine_rng, budget, sim_time_cap, info, quiet)
        path = save_calibration(cal, out)
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    finally:
        if bed is not None and hasattr(bed, "close"):
            bed.close()
    click.echo(summary(cal))
    click.echo(f"wrote {path}")


def network_bed(target, protocol, vision, interfaces, sim_host, control_port, blue_port, yellow_port, grsim_port,
                team, robots, nominal, timeout):
    """The ``NetworkBed`` of ``--target`` (its protocol and addresses, the options overriding them), connected."""
    from ..world.ball_model import load_ball
    from .network_bed import NetworkBed
    from .ports import SimulatorPorts, parse_endpoint

    preset = TARGETS[target]
    return NetworkBed.connect(target, protocol or preset["protocol"],
                              parse_endpoint(vision, default_port=SIM_VISION_PORT) if vision else preset["vision"],
                              SimulatorPorts(sim_host, control_port, blue_port, yellow_port, grsim_port),
                              range(robots), nominal.kicker_offset + load_ball().radius, team=team,
                              interfaces=tuple(interfaces) or preset["interfaces"], timeout=timeout)
