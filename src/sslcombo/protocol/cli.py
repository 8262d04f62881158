"""``sslcombo sim serve`` (the embedded simulator as a standard SSL simulator) and ``sslcombo ai``
(our AI as a standalone team process on the league's protocols)."""

from __future__ import annotations

import json
import logging
import math
import sys

import click

from ..errors import SslComboError
from .ports import (GRSIM_COMMAND_PORT, LOOPBACK, REFEREE_GROUP, REFEREE_PORT, SIM_BLUE_PORT, SIM_CONTROL_PORT,
                    SIM_VISION_PORT, SIM_YELLOW_PORT, TARGETS, VISION_GROUP, SimulatorPorts, parse_endpoint)


def _logging(level: str) -> None:
    logging.basicConfig(level=getattr(logging, level.upper()), stream=sys.stderr,
                        format="%(asctime)s %(name)s %(levelname)s %(message)s")


@click.group(name="sim")
def sim() -> None:
    """The embedded simulator as a standard SSL simulator (ssl-vision out, simulation protocol in)."""


@sim.command(name="serve")
@click.option("--field", "field_name", default="div-b", show_default=True, help="Field preset.")
@click.option("--vision", "vision_name", default="realistic", show_default=True, help="Vision profile.")
@click.option("--profile", default="modern", show_default=True, help="Robot profile of both teams.")
@click.option("--blue", "n_blue", default=6, show_default=True, help="Blue robots (ids 0..).")
@click.option("--yellow", "n_yellow", default=6, show_default=True, help="Yellow robots (ids 0..).")
@click.option("--scenario", default=None, help="Set up a scenario instead (robots, field, profiles); its "
              "opponents run inside the server unless --opponents network.")
@click.option("--opponents", type=click.Choice(["server", "network"]), default="server", show_default=True,
              help="With --scenario: who drives the yellow opponents.")
@click.option("--episode", is_flag=True, help="With --scenario: stop when the episode ends and print its result as JSON.")
@click.option("--seed", default=0, show_default=True, help="Seed of the simulator (noise, kick errors, jitter).")
@click.option("--plant", type=click.Choice(["exact", "varied", "grsim-like", "rsim-like", "latency"]), default="exact",
              show_default=True, help="Without --scenario: the hidden plant the simulator runs on, drawn around the "
              "nominal models (a test bed for `sslcombo calibrate --target sslcombo`).")
@click.option("--plant-seed", default=0, show_default=True, type=click.IntRange(min=0),
              help="Which plant of --plant (the same seed and robots give the same plant as `calibrate --plant`).")
@click.option("--speed", default=1.0, show_default=True, help="Simulated seconds per wall second.")
@click.option("--fast", is_flag=True, help="As fast as possible (with --lockstep: as fast as the teams answer).")
@click.option("--lockstep", multiple=True, type=click.Choice(["blue", "yellow"]),
              help="After each vision frame wait for this team's commands (repeatable); deterministic runs.")
@click.option("--lockstep-timeout", default=10.0, show_default=True, help="[s] How long to wait for a lockstep team.")
@click.option("--bind", default=LOOPBACK, show_default=True, help="Address of the command and control ports.")
@click.option("--allow-remote", is_flag=True, help="Allow --bind to be a non-loopback address.")
@click.option("--vision-to", "vision_to", multiple=True,
              help=f"Where vision goes, HOST:PORT (repeatable). [default: {VISION_GROUP}:{SIM_VISION_PORT}]")
@click.option("--vision-interface", default=LOOPBACK, show_default=True,
              help="Interface address multicast vision leaves by.")
@click.option("--control-port", default=SIM_CONTROL_PORT, show_default=True)
@click.option("--blue-port", default=SIM_BLUE_PORT, show_default=True)
@click.option("--yellow-port", default=SIM_YELLOW_PORT, show_default=True)
@click.option("--grsim-port", default=GRSIM_COMMAND_PORT, show_default=True, help="grSim legacy commands.")
@click.option("--no-grsim", is_flag=True, help="Do not listen on the grSim legacy port.")
@click.option("--tournament", is_flag=True, help="One client per team port; simulator control from loopback only.")
@click.option("--duration", default=None, type=float, help="[s] Stop after this much simulated time.")
@click.option("--unix-time", is_flag=True, help="Vision timestamps in unix time instead of simulation time.")
@click.option("--status-every", default=5.0, show_default=True, help="[s] Status line interval (0: never).")
@click.option("--log-level", default="info", show_default=True, type=click.Choice(["debug", "info", "warning"]))
def serve(field_name, vision_name, profile, n_blue, n_yellow, scenario, opponents, episode, seed, plant, plant_seed,
          speed, fast,
          lockstep, lockstep_timeout, bind, allow_remote, vision_to, vision_interface, control_port, blue_port,
          yellow_port, grsim_port, no_grsim, tournament, duration, unix_time, status_every, log_level):
    """Run the embedded simulator as a standard SSL simulator on the league's ports."""
    import time

    from .server import ServerConfig, SimServer

    _logging(log_level)
    try:
        targets = tuple(parse_endpoint(v, default_port=SIM_VISION_PORT) for v in vision_to) or \
            (parse_endpoint(f"{VISION_GROUP}:{SIM_VISION_PORT}"),)
        cfg = ServerConfig(bind=bind, allow_remote=allow_remote,
                           ports=SimulatorPorts(bind, control_port, blue_port, yellow_port, grsim_port),
                           grsim=not no_grsim, vision_targets=targets, vision_interface=vision_interface,
                           speed=math.inf if fast else speed, lockstep=tuple(lockstep),
                           lockstep_timeout=lockstep_timeout, time_offset=time.time() if unix_time else 0.0,
                           status_every=status_every, tournament=tournament)
        if scenario:
            from .netrun import scenario_server_parts

            sim_, controllers, referee = scenario_server_parts(scenario, seed, opponents == "server")
            on_step = (lambda obs: referee.observe(obs.truth, obs.events)) if episode else None
        else:
            if episode:
                raise click.UsageError("--episode needs --scenario")
            import numpy as np

            from ..geometry.field import load_field
            from ..profiles import load_vision_profile
            from ..sim import SimConfig, Simulator, robot_specs
            from ..sim.plant import draw_plant, load_plant_profile
            from ..world.ball_model import load_ball

            drawn = draw_plant(load_plant_profile(plant), None if plant == "exact" else plant_seed, ball=load_ball(),
                               vision=load_vision_profile(vision_name), robots=robot_specs(profile, n_blue, n_yellow))
            cfg_sim = SimConfig(field=load_field(field_name), vision=drawn.vision, ball=drawn.ball,
                                redirect=drawn.redirect, kick_keeps_spin=drawn.kick_keeps_spin)
            sim_ = Simulator(cfg_sim, drawn.specs(), np.random.default_rng(seed))
            controllers, referee, on_step = {}, None, None
        with SimServer(sim_, cfg, controllers=controllers, on_step=on_step) as server:
            where = ", ".join(str(t) for t in targets)
            click.echo(f"sslcombo simulator: vision to {where}; control {bind}:{server.port('control')}, "
                       f"blue {server.port('blue')}, yellow {server.port('yellow')}"
                       + ("" if no_grsim else f", grSim {server.port('grsim')}"), err=True)
            server.serve(duration=duration)
        if episode and referee is not None:
            referee.time_out(float(sim_.time))
            click.echo(json.dumps({"outcome": referee.outcome, "failure": referee.failure, "play": referee.play,
                                   "duration": referee.end_time, "metrics": referee.summary()}, default=str))
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None


@click.command(name="ai")
@click.option("--team", type=click.Choice(["blue", "yellow"]), default="blue", show_default=True)
@click.option("--target", type=click.Choice(sorted(TARGETS)), default="sslcombo", show_default=True,
              help="Which simulator: sets the protocol and where multicast vision is received.")
@click.option("--protocol", type=click.Choice(["simulation", "grsim"]), default=None,
              help="Command protocol (default: the target's): ssl-simulation-protocol or grSim's legacy packets.")
@click.option("--vision", "vision", default=None,
              help=f"Vision address HOST:PORT (multicast group or local unicast). [default: {VISION_GROUP}:{SIM_VISION_PORT}]")
@click.option("--referee", "referee", default=f"{REFEREE_GROUP}:{REFEREE_PORT}", show_default=True,
              help="Referee address HOST:PORT.")
@click.option("--no-referee", is_flag=True, help="Do not listen for referee packets.")
@click.option("--interface", "interfaces", multiple=True,
              help="Interface address to join multicast on (repeatable; 0.0.0.0: the default one). "
                   "[default: the target's]")
@click.option("--simulator", "sim_host", default=LOOPBACK, show_default=True, help="Simulator host.")
@click.option("--control-port", default=SIM_CONTROL_PORT, show_default=True)
@click.option("--blue-port", default=SIM_BLUE_PORT, show_default=True)
@click.option("--yellow-port", default=SIM_YELLOW_PORT, show_default=True)
@click.option("--grsim-port", default=GRSIM_COMMAND_PORT, show_default=True)
@click.option("--side", type=click.Choice(["auto", "positive", "negative"]), default="auto", show_default=True,
              help="Where our team attacks in the vision frame (auto: the referee says; blue +x without one).")
@click.option("--field", "field_name", default=None, help="Field preset (default: from the geometry packet).")
@click.option("--scenario", default=None, help="Take the play parameters and roles from this scenario.")
@click.option("--profile", default="modern", show_default=True, help="Our robots' profile.")
@click.option("--calibration", "calibration_file", default=None, type=click.Path(dir_okay=False),
              help="What our AI believes about its ball, kickers, redirects and robots: a calibration file "
                   "(sslcombo calibrate) [default: the nominal models].")
@click.option("--adapt", "adapt_file", default=None, type=click.Path(dir_okay=False),
              help="Learn from every kick seen in play (online adaptation) and keep what was learnt in this file "
                   "(JSON, the store of `run --adapt`; read at start, written at each episode's end, on exit and "
                   "every 10 s). An episode ends when the referee stops play.")
@click.option("--adapt-bed", default=None,
              help="Name of this test bed in the --adapt file (one memory per field, ball and robots). "
                   "[default: the target, e.g. grsim]")
@click.option("--speed-limit", default=None, type=float, help="[m/s] Cap on our robots' speed.")
@click.option("--seed", default=0, show_default=True, help="Seed of the AI's own draws (the positioning search's "
              "candidates), as the embedded runner's AI in an episode of this seed.")
@click.option("--duration", default=None, type=float, help="[s] Stop after this much vision time.")
@click.option("--idle-timeout", default=None, type=float, help="[s] Stop after this long without vision (once it came).")
@click.option("--start-timeout", default=None, type=float, help="[s] Stop if no vision comes within this time.")
@click.option("--report", is_flag=True, help="Print JSON lines (ports, play and role changes) to stdout.")
@click.option("--status-every", default=5.0, show_default=True, help="[s] Status line interval (0: never).")
@click.option("--log-level", default="info", show_default=True, type=click.Choice(["debug", "info", "warning"]))
def ai(team, target, protocol, vision, referee, no_referee, interfaces, sim_host, control_port, blue_port,
       yellow_port, grsim_port, side, field_name, scenario, profile, calibration_file, adapt_file, adapt_bed,
       speed_limit, seed, duration, idle_timeout, start_timeout, report, status_every, log_level):
    """Run our AI as one team against a simulator (ours, grSim or the ER-Force simulator)."""
    from .team_process import AiConfig, TeamProcess, print_report, team_adaptation, team_ai_factory, team_beliefs

    _logging(log_level)
    preset = TARGETS[target]
    try:
        scen = None
        if scenario:
            from ..scenario import load_scenario

            scen = load_scenario(scenario)
            field_name = field_name or scen.field_name
        cfg = AiConfig(
            team=team, protocol=protocol or preset["protocol"],
            vision=parse_endpoint(vision, default_port=SIM_VISION_PORT) if vision else preset["vision"],
            referee=None if no_referee else parse_endpoint(referee, default_port=REFEREE_PORT),
            interfaces=tuple(interfaces) or preset["interfaces"],
            simulator=SimulatorPorts(sim_host, control_port, blue_port, yellow_port, grsim_port),
            side=side, field_name=field_name, duration=duration, idle_timeout=idle_timeout,
            start_timeout=start_timeout,
            status_every=status_every)
        cal = None
        if calibration_file:
            from ..calibration.file import load_calibration

            cal = load_calibration(calibration_file)
        beliefs = team_beliefs(team, profile, speed_limit, scen, cal)
        adapt = team_adaptation(adapt_file, adapt_bed or target, team, profile, speed_limit, scen, beliefs) \
            if adapt_file else None
        proc = TeamProcess(cfg, team_ai_factory(team, profile, speed_limit, scen, seed=seed), beliefs,
                           on_report=print_report if report else None, adapt=adapt)
    except SslComboError as exc:
        raise click.ClickException(str(exc)) from None
    try:
        if report:
            click.echo(json.dumps({"ready": True, "vision_port": proc.vision_port}))
            sys.stdout.flush()
        summary = proc.run()
    finally:
        proc.close()
    if "adapt" in summary:
        a = summary["adapt"]
        learnt = a["learnt"] or {}
        click.echo(f"adaptation: bed {a['bed']!r} in {a['file']}: {a['kicks']} kicks learnt this run "
                   f"({a['rejected']} rejected), {learnt.get('accepted', 0)} in all; normal "
                   f"{learnt.get('normal_damping', [0])[0]:.3f}, tangential {learnt.get('tangential_keep', [0])[0]:.3f}",
                   err=True)
