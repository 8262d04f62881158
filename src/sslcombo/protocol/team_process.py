"""Our AI as a standalone team process: vision (and referee) in, world model, plays, commands out.

``TeamProcess`` wires ``VisionInput`` -> ``WorldModel`` -> a team AI (``sslcombo.stp.team.TeamAI``
by default) -> ``CommandOutput``. The frames reach the world model already in our frame (the
protocol layer flips), so it always runs with ``attack_positive_x=True``; when the side changes
(a referee message at half time) the world model starts afresh.

One tick per batch of vision frames that arrived together: the world state is predicted to the
newest frame's ``t_sent`` (the vision clock, so a lockstep run is deterministic), the AI ticks,
the commands go out. Until the first frame arrives the process sends an empty command packet
twice a second, which tells a lockstep ``sslcombo sim serve`` that the team is ready (and is
harmless elsewhere). While the referee says HALT, STOP or a timeout, every robot of ours that
is seen gets a stop command instead.

What the AI believes (``calibration.beliefs.Beliefs``: ball, redirect law, robot response,
actuation) is built as the embedded runner builds it (``team_beliefs``, from the robot profile
and, with ``--calibration``, from what was measured); the world model runs with the robot
response model. The field and ball model come from the geometry packet when one arrives, also
with a field preset (``--field``, ``--scenario``), which is then only the fallback; a measured
ball is kept over the packet's. With ``adapt`` (``team_adapt.TeamAdaptation``, ``--adapt FILE``)
the AI learns from its kicks as the embedded runner does, and is rebuilt on what it learnt at each
new episode. Before the first frame the AI is warmed up (``warm_up``) so
that no kernel compiles during play, and ``KickGate`` lets out at most one kick command per
robot per vision frame.
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field, replace

from ..calibration.beliefs import Beliefs
from ..errors import ConfigError, InputError
from ..frames import TEAMS, RobotCommand
from ..geometry.field import Field, load_field
from ..kick_model import RedirectModel
from ..world.ball_model import TwoPhaseBall, load_ball
from . import convert
from .ports import LOOPBACK, SIM_VISION_PORT, VISION_GROUP, Endpoint, SimulatorPorts
from .team_io import CommandOutput, KickGate, VisionInput
from .warm_up import warm_up

log = logging.getLogger("sslcombo.protocol")

DEFAULT_VISION = "realistic"  #: the vision profile whose radio delay the nominal response assumes (``sim serve``'s default)


@dataclass(frozen=True, slots=True)
class AiConfig:
    """Where the AI listens and talks, and for how long."""

    team: str = "blue"
    protocol: str = "simulation"  #: "simulation" (ssl-simulation-protocol) or "grsim" (legacy packets)
    vision: Endpoint = Endpoint(VISION_GROUP, SIM_VISION_PORT)
    referee: Endpoint | None = None
    interfaces: tuple[str, ...] = (LOOPBACK,)  #: where multicast groups are joined
    simulator: SimulatorPorts = field(default_factory=SimulatorPorts)
    side: str = "auto"  #: "auto" (referee), "positive" or "negative": where our team attacks
    field_name: str | None = None  #: field preset; None: from the geometry packet
    geometry_wait: float = 5.0  #: [s] wall time to wait for geometry when no field is given
    duration: float | None = None  #: [s] of vision time to run (None: until stopped)
    idle_timeout: float | None = None  #: [s] wall time without vision (once it came) after which the process ends
    start_timeout: float | None = None  #: [s] wall time to wait for the first vision frame (None: for ever)
    status_every: float = 5.0  #: [s] wall time between status lines (0: never)
    warm_up: bool = True  #: tick a throwaway AI through a synthetic play before the first frame (compiles its kernels)

    def __post_init__(self) -> None:
        if self.team not in TEAMS:
            raise ConfigError(f"team must be one of {TEAMS}, got {self.team!r}")
        if self.protocol not in ("simulation", "grsim"):
            raise ConfigError(f"protocol must be 'simulation' or 'grsim', got {self.protocol!r}")


#: builds the team AI once the field is known: (field, beliefs) -> object with tick(world) -> output
BrainFactory = Callable[[Field, Beliefs], object]


class TeamProcess:
    """See the module docstring. ``brain_factory`` builds the AI once the field is known;
    ``on_report`` (if given) is called with {"t", "play", "roles"} whenever the play or the roles
    change, before the commands of that tick are sent."""

    def __init__(self, config: AiConfig, brain_factory: BrainFactory, beliefs: Beliefs | None = None,
                 on_report: Callable[[dict], None] | None = None, adapt=None):
        self.config = config
        self.on_report = on_report
        self.brain_factory = brain_factory
        #: what the AI believes before it learnt anything (default: the nominal ball, no response model)
        self.base_beliefs = beliefs or Beliefs(load_ball(), RedirectModel(), None, None)
        #: online adaptation (``team_adapt.TeamAdaptation``), None: off
        self.adapt = adapt
        #: what the AI believes in this episode (before the geometry packet's ball)
        self.beliefs = adapt.beliefs(self.base_beliefs) if adapt is not None else self.base_beliefs
        self._played = False  #: the AI played in this episode (an adapting AI's episode ends when play stops)
        self.ball = self.beliefs.ball  #: the ball model in use
        self.input = VisionInput(config.team, config.vision, config.referee, interfaces=config.interfaces,
                                 side_mode=config.side)
        try:
            self.output = CommandOutput(config.team, config.protocol, config.simulator)
        except BaseException:
            self.input.close()
            raise
        self.preset: Field | None = load_field(config.field_name) if config.field_name else None
        self.field: Field | None = None  #: the field in use (the geometry packet's, else the preset)
        self._geometry = None  #: the geometry packet the world model and the AI were built for
        self.kicks = KickGate()
        self.warmed = False
        self.world = None
        self.brain = None
        self.ticks = 0
        self.frames = 0
        self.hellos = 0  #: empty command packets sent before the first frame
        self.world_time = 0.0  #: [s] vision time of the latest tick
        self.last_output = None
        self._side = None
        self._reported = None
        self._last_status = time.monotonic()

    @property
    def vision_port(self) -> int:
        return self.input.vision.port

    def _from_geometry(self, g) -> tuple[Field, TwoPhaseBall]:
        """The field and ball of geometry packet ``g`` (None: the preset or Division B, and our ball).
        A measured (calibrated) ball is kept over the packet's model."""
        base = self.beliefs.ball
        if g is None:
            return self.preset or load_field("div-b"), base
        fld = convert.geometry_to_field(g, fallback=self.preset)
        return fld, base if self.beliefs.measured_ball else convert.geometry_to_ball(g, base)

    def setup(self) -> None:
        """Build the world model and the AI for the field and ball of the geometry packet (if one
        came; else the field preset or Division B, and the ball we believe), in the frame of the
        side we play on; the first time, warm the AI up (compile its kernels). ``tick`` and ``run``
        call it when needed (again when a geometry packet changes the field or the ball); call it
        early to compile the AI before the first frame."""
        from ..world.model import WorldModel

        g = self.input.geometry
        self.field, self.ball = self._from_geometry(g)
        self._geometry = g
        if g is None:  # a preset is what the user said; without one, say that we guess
            (log.info if self.preset is not None else log.warning)("no geometry packet yet; assuming the %s field",
                                                                   self.field.name)
        elif self.preset is not None and self.field.name != self.preset.name:
            log.warning("the geometry packet describes the %s field, not %s: playing on the packet's",
                        self.field.name, self.preset.name)
        beliefs = replace(self.beliefs, ball=self.ball)
        if self.config.warm_up and not self.warmed:
            warm_up(self.brain_factory, beliefs, self.field, self.config.team)
            self.warmed = True
        self.world = WorldModel(self.field, self.ball, our_team=self.config.team, attack_positive_x=True,
                                response=self.beliefs.response)
        self.brain = self.brain_factory(self.field, beliefs)
        self._side = self.input.side
        log.info("%s AI on the %s field, attacking %s x of the vision frame; ball %s", self.config.team,
                 self.field.name, "-" if self._side.flip else "+",
                 "measured" if self.beliefs.measured_ball else "from the geometry packet" if g is not None
                 else "nominal")

    def _geometry_changed(self) -> bool:
        """A new geometry packet that changes the field or the ball (a bad one is logged and ignored)."""
        g = self.input.geometry
        if g is None or g is self._geometry:
            return False
        try:
            fld, ball = self._from_geometry(g)
        except InputError as exc:
            log.warning("geometry packet ignored: %s", exc)
            self._geometry = g
            return False
        if (fld, ball) == (self.field, self.ball):
            self._geometry = g
            return False
        return True

    def wait_geometry(self) -> None:
        """Wait (at most ``geometry_wait`` s) for a geometry packet: its field and ball model are
        taken even when a field preset is given."""
        deadline = time.monotonic() + self.config.geometry_wait
        while self.input.geometry is None and time.monotonic() < deadline:
            self.input.poll(min(0.1, max(deadline - time.monotonic(), 0.0)))

    def _stop_all(self, world) -> list[RobotCommand]:
        return [RobotCommand(self.config.team, r.robot_id) for r in world.ours]

    def _report(self, out) -> None:
        if self.on_report is None:
            return
        roles = dict(getattr(out, "roles", {}) or {})
        key = (getattr(out, "play", ""), tuple(sorted(roles.items())))
        if key != self._reported:
            self._reported = key
            self.on_report({"t": self.world_time, "play": key[0], "roles": roles})

    def tick(self, frames) -> None:
        """Feed ``frames`` (already in our frame), tick the AI, send the commands."""
        if self.world is None:
            self.setup()
        if self.input.side != self._side:
            log.info("side changed: the world model starts afresh")
            self.setup()
            return
        if self._geometry_changed():
            log.info("the geometry packet changed the field or the ball: the world model starts afresh")
            self.setup()
        ref = self.input.referee
        halted = ref is not None and ref.halted
        if self.adapt is not None and halted == self._played:  # play stopped, or resumed: an episode boundary
            self._episode_boundary(starting=not halted)
        for f in frames:
            self.world.update(f)
        now = max(f.t_sent for f in frames)
        self.world_time = now
        state = self.world.state(now)
        if halted:
            commands = meant = self._stop_all(state)
        else:
            out = self.brain.tick(state)
            self.last_output = out
            self._report(out)
            commands = out.commands
            meant = getattr(out, "intended", ()) or commands  # achieved figures: what the response model expects
        commands = self.kicks.filter(commands, max(f.t_capture for f in frames))
        self.output.send(commands, timestamp=now)
        self.world.command_sent(meant, now)
        if self.adapt is not None and not halted:
            self.adapt.tick(state, self.world.ball_detections, commands)
        self.ticks += 1

    def _episode_boundary(self, starting: bool) -> None:
        """An adapting AI: play stopped (the episode's kicks are learnt and saved), or it resumes
        (the AI is rebuilt on what was learnt, as the embedded runner does between trials)."""
        if not starting:
            self.adapt.end_episode(self.world.ball_detections)
            self._played = False
            return
        if self.adapt.observer is None:  # a new episode after one that ended
            self.beliefs = self.adapt.beliefs(self.base_beliefs)
            self.setup()
            for_log = self.adapt.state.summary()
            log.info("new episode: the AI believes normal %.3f, tangential %.3f (%d kicks learnt)",
                     for_log["normal_damping"][0], for_log["tangential_keep"][0], for_log["accepted"])
        self._played = True

    def status_line(self) -> str:
        return (f"{self.config.team} AI: {self.frames} frames, {self.ticks} ticks; {self.input.counter.line()}; "
                f"{self.output.counter.line()}; {self.output.sender.errors} send errors")

    def run(self) -> dict:
        """Run until ``duration`` of vision time, ``idle_timeout`` without vision once it came,
        ``start_timeout`` without any vision, or Ctrl-C."""
        cfg = self.config
        self.wait_geometry()
        if self.world is None:
            self.setup()  # build the AI now: fail fast, and compile before the first frame
        t_start = None
        last_seen = time.monotonic()
        last_hello = -1.0
        try:
            while True:
                if t_start is None and time.monotonic() - last_hello >= 0.5:
                    self.output.send([])  # hello: a lockstep simulator starts once every team has spoken
                    last_hello = time.monotonic()
                    self.hellos += 1
                frames = self.input.poll(0.1)
                self.output.read_replies()
                if frames:
                    last_seen = time.monotonic()
                    self.frames += len(frames)
                    self.tick(frames)
                    if t_start is None:
                        t_start = self.world_time
                    if cfg.duration is not None and self.world_time - t_start >= cfg.duration:
                        break
                elif t_start is None:
                    if cfg.start_timeout is not None and time.monotonic() - last_seen > cfg.start_timeout:
                        log.warning("no vision within %.1f s: stopping", cfg.start_timeout)
                        break
                elif cfg.idle_timeout is not None and time.monotonic() - last_seen > cfg.idle_timeout:
                    log.info("no vision for %.1f s: stopping", cfg.idle_timeout)
                    break
                if cfg.status_every > 0 and time.monotonic() - self._last_status >= cfg.status_every:
                    self._last_status = time.monotonic()
                    log.info(self.status_line())
        except KeyboardInterrupt:
            pass
        finally:
            if self.adapt is not None and self.world is not None:
                self.adapt.end_episode(self.world.ball_detections)  # on exit: learnt and saved
        log.info(self.status_line())
        out = {"frames": self.frames, "ticks": self.ticks, "input": self.input.counter.as_dict(),
               "replies": self.output.counter.as_dict(), "kicks_held": self.kicks.stripped, "hellos": self.hellos}
        if self.adapt is not None:
            out["adapt"] = self.adapt.summary()
        return out

    def close(self) -> None:
        self.input.close()
        self.output.close()


def print_report(report: dict) -> None:
    """``on_report`` for the command line: one JSON line on stdout."""
    import json
    import sys

    sys.stdout.write(json.dumps(report) + "\n")
    sys.stdout.flush()


def _our_profile(profile_name: str, speed_limit: float | None, scenario):
    """Our robots' profile: the scenario's (with its speed limit unless ``speed_limit`` is given), else ``profile_name``."""
    from ..profiles import load_robot_profile

    if scenario is not None:
        profile_name, speed_limit = scenario.profile, scenario.speed_limit if speed_limit is None else speed_limit
    return load_robot_profile(profile_name).limited(speed_limit)


def team_beliefs(team: str, profile_name: str = "modern", speed_limit: float | None = None, scenario=None,
                 calibration=None, dt: float = 1 / 60, vision_name: str = DEFAULT_VISION) -> Beliefs:
    """What ``team``'s networked AI believes, as the embedded runner builds it
    (``calibration.beliefs.our_beliefs``): the nominal ball, redirect law and robot response of
    its profile (the radio of the scenario's vision profile, else ``vision_name``), commanded
    every ``dt`` [s]; or, with a ``Calibration``, what it measured of the scenario's robots (all
    of this team's robots it measured, without a scenario)."""
    from ..calibration.beliefs import calibrated_ids, our_beliefs
    from ..profiles import load_vision_profile
    from ..runner.setup import ROLE_IDS

    ours = _our_profile(profile_name, speed_limit, scenario)
    vision = load_vision_profile(scenario.vision if scenario is not None else vision_name)
    if calibration is None:
        ids, aim = [], "spin"
    elif scenario is not None:
        ids, aim = [ROLE_IDS[r] for r in sorted(scenario.attackers)], scenario.redirect_aim
    else:
        ids, aim = calibrated_ids(calibration, team), "spin"
    return our_beliefs(calibration, load_ball(), ours, vision, ids, aim, period=dt, team=team)


def team_ai_factory(team: str, profile_name: str = "modern", speed_limit: float | None = None,
                    scenario=None, dt: float = 1 / 60, seed: int = 0) -> BrainFactory:
    """A factory of our ``sslcombo.stp.team.TeamAI`` for ``team`` (with a scenario's play parameters
    and roles), built as the embedded runner builds it (``runner.setup.our_team_ai``); each AI it
    makes draws from a fresh copy of the generator the embedded runner's AI gets in an episode
    seeded ``seed`` (``runner.setup.episode_rngs``)."""

    def make(fld: Field, beliefs: Beliefs):
        from ..runner.setup import episode_rngs, our_team_ai

        return our_team_ai(fld, _our_profile(profile_name, speed_limit, scenario), beliefs, team, dt, scenario,
                           rng=episode_rngs(seed)[2])

    return make


def team_adaptation(path, bed: str, team: str, profile_name: str = "modern", speed_limit: float | None = None,
                    scenario=None, beliefs: Beliefs | None = None):
    """The ``team_adapt.TeamAdaptation`` of ``sslcombo ai --adapt FILE`` for bed ``bed`` (the scenario's
    robots, else those it sees), with our profile's kicker and limits."""
    from ..runner.setup import ROLE_IDS
    from .team_adapt import TeamAdaptation

    ours = _our_profile(profile_name, speed_limit, scenario)
    ball = (beliefs or Beliefs(load_ball(), RedirectModel(), None, None)).ball
    robots = tuple(sorted(ROLE_IDS[r] for r in scenario.attackers)) if scenario is not None else ()
    return TeamAdaptation(str(path), str(bed), robots, ours.kicker_offset + ball.radius, ours.max_kick_speed,
                          ours.max_speed, team=team)
