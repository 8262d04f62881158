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
"""

from __future__ import annotations

import logging
import time
from collections.abc import Callable
from dataclasses import dataclass, field

from ..errors import ConfigError
from ..frames import TEAMS, RobotCommand
from ..geometry.field import Field, load_field
from ..world.ball_model import TwoPhaseBall, load_ball
from . import convert
from .ports import LOOPBACK, SIM_VISION_PORT, VISION_GROUP, Endpoint, SimulatorPorts
from .team_io import CommandOutput, VisionInput

log = logging.getLogger("sslcombo.protocol")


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

    def __post_init__(self) -> None:
        if self.team not in TEAMS:
            raise ConfigError(f"team must be one of {TEAMS}, got {self.team!r}")
        if self.protocol not in ("simulation", "grsim"):
            raise ConfigError(f"protocol must be 'simulation' or 'grsim', got {self.protocol!r}")


#: builds the team AI once the field is known: (field, ball) -> object with tick(world) -> output
BrainFactory = Callable[[Field, TwoPhaseBall], object]


class TeamProcess:
    """See the module docstring. ``brain_factory`` builds the AI once the field is known;
    ``on_report`` (if given) is called with {"t", "play", "roles"} whenever the play or the roles
    change, before the commands of that tick are sent."""

    def __init__(self, config: AiConfig, brain_factory: BrainFactory, ball: TwoPhaseBall | None = None,
                 on_report: Callable[[dict], None] | None = None):
        self.config = config
        self.on_report = on_report
        self.brain_factory = brain_factory
        self.ball = ball or load_ball()
        self.input = VisionInput(config.team, config.vision, config.referee, interfaces=config.interfaces,
                                 side_mode=config.side)
        try:
            self.output = CommandOutput(config.team, config.protocol, config.simulator)
        except BaseException:
            self.input.close()
            raise
        self.field: Field | None = load_field(config.field_name) if config.field_name else None
        self.world = None
        self.brain = None
        self.ticks = 0
        self.frames = 0
        self.world_time = 0.0  #: [s] vision time of the latest tick
        self.last_output = None
        self._side = None
        self._reported = None
        self._last_status = time.monotonic()

    @property
    def vision_port(self) -> int:
        return self.input.vision.port

    def setup(self) -> None:
        """Build the world model and the AI for the field and ball of the geometry packet (if one
        came; else the Division B field), in the frame of the side we play on. ``tick`` and ``run``
        call it when needed; call it early to compile the AI before the first frame."""
        from ..world.model import WorldModel

        if self.field is None:
            g = self.input.geometry
            self.field = convert.geometry_to_field(g) if g is not None else load_field("div-b")
            if g is None:
                log.warning("no geometry packet arrived; assuming the %s field", self.field.name)
        if self.input.geometry is not None:
            self.ball = convert.geometry_to_ball(self.input.geometry, self.ball)
        self.world = WorldModel(self.field, self.ball, our_team=self.config.team, attack_positive_x=True)
        self.brain = self.brain_factory(self.field, self.ball)
        self._side = self.input.side
        log.info("%s AI on the %s field, attacking %s x of the vision frame", self.config.team, self.field.name,
                 "-" if self._side.flip else "+")

    def wait_geometry(self) -> None:
        """Wait (at most ``geometry_wait`` s) for a geometry packet when no field preset is given."""
        if self.field is not None:
            return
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
        for f in frames:
            self.world.update(f)
        now = max(f.t_sent for f in frames)
        self.world_time = now
        state = self.world.state(now)
        ref = self.input.referee
        if ref is not None and ref.halted:
            commands = self._stop_all(state)
        else:
            out = self.brain.tick(state)
            self.last_output = out
            self._report(out)
            commands = out.commands
        self.output.send(commands, timestamp=now)
        self.world.command_sent(commands, now)
        self.ticks += 1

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
        log.info(self.status_line())
        return {"frames": self.frames, "ticks": self.ticks, "input": self.input.counter.as_dict(),
                "replies": self.output.counter.as_dict()}

    def close(self) -> None:
        self.input.close()
        self.output.close()


def print_report(report: dict) -> None:
    """``on_report`` for the command line: one JSON line on stdout."""
    import json
    import sys

    sys.stdout.write(json.dumps(report) + "\n")
    sys.stdout.flush()


def team_ai_factory(team: str, profile_name: str = "modern", speed_limit: float | None = None,
                    scenario=None, dt: float = 1 / 60) -> BrainFactory:
    """A factory of ``sslcombo.stp.team.TeamAI`` for ``team`` (with a scenario's play parameters and roles)."""

    def make(fld: Field, ball: TwoPhaseBall):
        from ..kick_model import RedirectModel
        from ..profiles import load_robot_profile
        from ..stp.team import TeamAI

        kw: dict = {"team": team, "redirect": RedirectModel(), "dt": dt}
        prof_name, limit = profile_name, speed_limit
        if scenario is not None:
            from ..runner.setup import ROLE_IDS, play_params

            kw["params"] = play_params(scenario)
            kw["roles"] = {r: ROLE_IDS[r] for r in scenario.attackers}
            prof_name, limit = scenario.profile, scenario.speed_limit if limit is None else limit
        profile = load_robot_profile(prof_name).limited(limit)
        return TeamAI(fld, profile, ball, **kw)

    return make
