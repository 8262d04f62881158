"""Scenario episodes over the network: the simulator behind ``SimServer``, our AI in its own process.

``run_episode_over_udp(scenario, seed)`` is the protocol-path twin of
``sslcombo.runner.episode.run_episode``: the same set-up (``runner.episode.build``: field,
profiles, seeded start poses, the scripted opponents, which run inside the server), the same
episode referee, the same ``EpisodeResult``; but our team is a separate process
(``TeamProcess`` with ``TeamAI``) that sees only SSL vision packets over UDP on loopback and
answers with ``RobotControl`` (or grSim) packets. The server runs in lockstep with it, so the
run is deterministic and as fast as the two processes allow. The AI reports its play and roles
through a pipe (written before the commands of the same tick), so the referee can classify
the play exactly as in the embedded run.
"""

from __future__ import annotations

import logging
import math
import multiprocessing
import time

from ..errors import SslComboError
from .ports import LOOPBACK, Endpoint, SimulatorPorts
from .server import ServerConfig, SimServer

log = logging.getLogger("sslcombo.protocol")

READY_TIMEOUT = 600.0  #: [s] for the AI process to import, bind and warm up (a cold numba compile included)
LOCKSTEP_TIMEOUT = 120.0  #: [s] for one AI answer (its first ticks compile kernels; a timeout breaks reproducibility)


class NetRunError(SslComboError, RuntimeError):
    """The AI process did not start, or died during the episode."""


def _scenario(scenario):
    from ..scenario import Scenario, load_scenario

    return scenario if isinstance(scenario, Scenario) else load_scenario(scenario)


def scenario_server_parts(scenario, seed: int, opponents_in_server: bool = True, plant_seed: int | None = None):
    """(simulator, server-side controllers, episode referee) of a scenario episode.

    The simulator is set up exactly as ``runner.episode.build`` does; the yellow opponents run
    as a server-side controller with their own world model, unless ``opponents_in_server`` is
    False (then yellow takes commands from the network like blue).
    """
    from ..runner.episode import build
    from ..runner.outcome import EpisodeReferee
    from ..runner.setup import ROLE_IDS

    s = _scenario(scenario)
    setup = build(s, seed, plant_seed)
    sim, yellow_wm, opponents, ours = setup.sim, setup.yellow_wm, setup.opponents, setup.ours
    referee = EpisodeReferee(timeout=s.timeout, kicker_offset=ours.kicker_offset, team="blue")
    referee.set_play(s.play if s.play != "auto" else "", {r: ROLE_IDS[r] for r in s.attackers})
    controllers = {}
    if opponents_in_server:
        def yellow(obs):
            if obs is None:
                return []
            if yellow_wm is not None:
                for f in obs.frames:
                    yellow_wm.update(f)
            world = yellow_wm.state(obs.time) if yellow_wm is not None else None
            return list(opponents.tick(world, obs.time).commands)

        controllers["yellow"] = yellow
    return sim, controllers, referee


def _ai_main(conn, scenario, seed: int, calibration, protocol: str, sim_host: str, blue_port: int, grsim_port: int,
             idle_timeout: float, adapt: tuple[str, str] | None = None) -> None:
    """Body of the AI process: a TeamProcess for blue (believing ``calibration``, or the nominal
    models, and drawing as the embedded runner's AI of episode ``seed``; learning into
    ``adapt`` = (file, bed) if given), reporting through ``conn``."""
    from .team_process import AiConfig, TeamProcess, team_adaptation, team_ai_factory, team_beliefs

    logging.basicConfig(level=logging.WARNING)
    cfg = AiConfig(team="blue", protocol=protocol, vision=Endpoint(LOOPBACK, 0), referee=None,
                   simulator=SimulatorPorts(sim_host, 0, blue_port, 0, grsim_port), field_name=scenario.field_name,
                   idle_timeout=idle_timeout, start_timeout=60.0, status_every=0)
    try:
        beliefs = team_beliefs("blue", scenario=scenario, calibration=calibration)
        learner = team_adaptation(*adapt, "blue", scenario=scenario, beliefs=beliefs) if adapt else None
        proc = TeamProcess(cfg, team_ai_factory("blue", scenario=scenario, seed=seed), beliefs,
                           on_report=lambda r: conn.send(("report", r)), adapt=learner)
    except Exception as exc:  # report it instead of dying silently
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        return
    try:
        # build (and warm up) the AI before saying ready, so imports and compilation do not eat into the episode
        proc.setup()
        conn.send(("ready", proc.vision_port))  # the server adds the port to its targets, then serves
        summary = proc.run()
        conn.send(("done", summary))
    except Exception as exc:
        conn.send(("error", f"{type(exc).__name__}: {exc}"))
        raise
    finally:
        proc.close()


def run_episode_over_udp(scenario, seed: int, *, protocol: str = "simulation", lockstep: bool = True,
                         wall_timeout: float | None = None, plant_seed: int | None = None, adapt=None):
    """Run one episode of ``scenario`` with ``seed`` (on plant ``plant_seed``, default ``seed``)
    through ``SimServer`` and an AI process over UDP; the AI believes what the embedded runner's
    would (``runner.episode.scenario_calibration``: the nominal models, or the scenario's calibration).

    Returns ``sslcombo.runner.episode.EpisodeResult`` (without a recording); its ``metrics``
    also hold ``"transport"``: the server's and the AI's packet counters, and the number of steps
    the server took without the AI's answer (``lockstep_timeouts``; 0 in a reproducible run).
    ``adapt`` (a file): the AI learns from its kicks into it (``sslcombo ai --adapt``), on the bed
    the embedded runner's ``--adapt`` names (``adapt.store.bed_key``); ``metrics["adapt"]`` is its summary.
    """
    from ..runner.episode import EpisodeResult, scenario_calibration

    s = _scenario(scenario)
    sim, controllers, referee = scenario_server_parts(s, seed, plant_seed=plant_seed)
    cal = scenario_calibration(s, int(seed) if plant_seed is None else plant_seed)
    learn = None
    if adapt is not None:
        from ..adapt.store import bed_key

        learn = (str(adapt), bed_key(s.engine, s.plant, None if s.plant == "exact" else
                                     (int(seed) if plant_seed is None else plant_seed)))
    cfg = ServerConfig(ports=SimulatorPorts(LOOPBACK, 0, 0, 0, 0), vision_targets=(), speed=math.inf,
                       lockstep=("blue",) if lockstep else (), lockstep_timeout=LOCKSTEP_TIMEOUT, status_every=0)
    ctx = multiprocessing.get_context("spawn")
    parent, child = ctx.Pipe()
    ai_summary: dict = {}
    with SimServer(sim, cfg, controllers=controllers) as server:
        proc = ctx.Process(target=_ai_main, name="sslcombo-ai", daemon=True,
                           args=(child, s, int(seed), cal, protocol, LOOPBACK, server.port("blue"), server.port("grsim"), 2.0,
                                 learn))
        proc.start()
        child.close()
        try:
            port = _wait_ready(parent, proc)
            server.vision_targets.append(Endpoint(LOOPBACK, port))

            def on_step(obs) -> bool:
                while parent.poll():
                    kind, payload = parent.recv()
                    if kind == "report":
                        referee.set_play(payload["play"], payload["roles"])
                    elif kind == "error":
                        raise NetRunError(f"the AI process failed: {payload}")
                return referee.observe(obs.truth, obs.events)

            server.on_step = on_step
            limit = wall_timeout if wall_timeout is not None else 120.0 + 30.0 * s.timeout
            server.serve(wall_limit=limit)
            referee.time_out(float(sim.time))
            server_counts = {**server.counter.as_dict(), "lockstep_timeouts": server.lockstep_timeouts}
        finally:
            ai_summary = _stop(parent, proc)
    metrics = referee.summary()
    if "adapt" in ai_summary:
        metrics["adapt"] = ai_summary.pop("adapt")
    metrics["transport"] = {"server": server_counts, "ai": ai_summary}
    return EpisodeResult(referee.outcome, referee.failure, referee.play or s.play, float(referee.end_time),
                         tuple(referee.events), metrics, None, s.name, int(seed))


def _wait_ready(conn, proc) -> int:
    deadline = time.monotonic() + READY_TIMEOUT
    while time.monotonic() < deadline:
        if conn.poll(0.2):
            kind, payload = conn.recv()
            if kind == "ready":
                return int(payload)
            if kind == "error":
                raise NetRunError(f"the AI process failed to start: {payload}")
        if not proc.is_alive():
            raise NetRunError(f"the AI process exited with code {proc.exitcode} before it was ready")
    raise NetRunError(f"the AI process was not ready within {READY_TIMEOUT:.0f} s")


def _stop(conn, proc) -> dict:
    """Let the AI process end (it stops on its idle timeout once vision stops); kill it if it does not."""
    summary: dict = {}
    deadline = time.monotonic() + 10.0
    while proc.is_alive() and time.monotonic() < deadline:
        if conn.poll(0.1):
            try:
                kind, payload = conn.recv()
            except EOFError:
                break
            if kind == "done":
                summary = payload
    proc.join(timeout=1.0)
    if proc.is_alive():
        proc.terminate()
        proc.join(timeout=2.0)
    while summary == {} and conn.poll(0):
        try:
            kind, payload = conn.recv()
        except EOFError:
            break
        if kind == "done":
            summary = payload
    conn.close()
    return summary
