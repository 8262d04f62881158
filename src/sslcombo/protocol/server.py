"""``SimServer``: the embedded simulator behind the league's network protocols.

It publishes SSL vision (``SSL_WrapperPacket`` with detection, and geometry with the two-phase
ball model every ``geometry_every`` packets) to the vision targets, each frame with the time it
goes out as its ``t_sent`` (the end of the control step that delivered it); it accepts ``RobotControl``
on the blue and yellow ports and grSim's legacy ``grSim_Packet`` on the grSim port, and
``SimulatorCommand`` (teleports, simulation speed) on the control port, and answers each with a
``RobotControlResponse`` / ``SimulatorResponse`` to the sender.

Commands stay in force for ``command_hold`` seconds of simulation time (as real simulators
keep the last command), except a kick: once the robot has kicked, the kick is cleared until a
new packet arms it again. An armed kicker fires as grSim's and ER-Force's do: at once if the ball
lies at its face (``KickMode.IMMEDIATE``), else when the ball comes into it (``ON_CONTACT``).
The teleports of one packet are applied together (checked against each other's new poses, as
``Simulator.arrange`` does); if they do not fit together, one by one, each answered. Teams run
by the server itself (``controllers``, e.g. scripted opponents) do not take commands from the
network.

The geometry packet carries the *nominal* ball model (``geometry_ball``, default the packaged
ball the AI assumes), as a real ssl-vision publishes what its operators configured: never the
plant's true ball, which would hand a networked AI the truth.

Timing: real time by default, ``speed`` times faster, ``math.inf`` as fast as possible; or in
lockstep with the teams named in ``lockstep``: after each step that published a vision frame
the server waits (at most ``lockstep_timeout`` wall seconds) for each of them to answer with a
command packet, which makes a run over UDP deterministic.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field, replace

from ..errors import ConfigError, InputError
from ..frames import TEAMS, KickMode, RobotCommand
from ..world.ball_model import TwoPhaseBall, load_ball
from . import convert, inbound
from .packets import DropCounter
from .ports import LOOPBACK, SIM_VISION_PORT, VISION_GROUP, Endpoint, SimulatorPorts, check_bind
from .proto import ssl_simulation_control_pb2 as control_pb
from .proto import ssl_simulation_error_pb2 as error_pb
from .proto import ssl_simulation_robot_feedback_pb2 as feedback_pb
from .proto import ssl_vision_wrapper_pb2 as wrapper_pb
from .transport import UdpReceiver, UdpSender, wait_readable

log = logging.getLogger("sslcombo.protocol")

LOCKSTEP_GIVE_UP = 3  #: answers a lockstep team may miss in a row before the server stops waiting for it
AT_FACE = 0.01  #: [m] an armed kicker fires at once when the ball's surface is this close in front of its face ...
AT_FACE_SPEED = 0.5  #: [m/s] ... and the ball moves slower than this (a faster one is kicked as it comes in)

#: a team the server runs itself: observation (None before the first step) -> commands
Controller = Callable[[object], Sequence[RobotCommand]]


@dataclass(frozen=True, slots=True)
class ServerConfig:
    """Network and timing of ``SimServer``."""

    bind: str = LOOPBACK  #: address the command/control ports bind (loopback unless allow_remote)
    allow_remote: bool = False  #: allow ``bind`` to be a non-loopback address
    ports: SimulatorPorts = field(default_factory=SimulatorPorts)  #: port numbers (its host is ignored)
    grsim: bool = True  #: also listen on grSim's legacy command port
    vision_targets: tuple[Endpoint, ...] = (Endpoint(VISION_GROUP, SIM_VISION_PORT),)
    vision_interface: str = LOOPBACK  #: interface multicast vision leaves by
    speed: float = 1.0  #: [1] simulated seconds per wall second; math.inf: as fast as possible
    lockstep: tuple[str, ...] = ()  #: teams the server waits for after each published frame
    lockstep_timeout: float = 10.0  #: [s] wall time to wait for a lockstep team before stepping anyway
    #: (generous: an AI's first ticks may compile its kernels; a dead client is given up after 3 misses)
    #: [s] wall time the first step waits for every lockstep team's first packet (an empty
    #: RobotControl will do; ``sslcombo ai`` sends one when it is ready)
    start_timeout: float = 120.0
    geometry_every: int = 60  #: one vision packet in this many carries the geometry (the first always)
    command_hold: float = 0.1  #: [s] simulated time a command stays in force without a new packet
    time_offset: float = 0.0  #: [s] added to the vision timestamps (e.g. a unix epoch)
    status_every: float = 5.0  #: [s] wall time between status log lines (0: never)
    #: the simulation protocol's tournament mode: one client per team port (the first sender
    #: owns it), and simulator control only from loopback addresses
    tournament: bool = False

    def __post_init__(self) -> None:
        check_bind(self.bind, self.allow_remote)
        if not (self.speed > 0):
            raise ConfigError(f"speed must be > 0 (math.inf: as fast as possible), got {self.speed!r}")
        for t in self.lockstep:
            if t not in TEAMS:
                raise ConfigError(f"lockstep teams must be among {TEAMS}, got {t!r}")
        if not (self.lockstep_timeout > 0 and math.isfinite(self.lockstep_timeout)):
            raise ConfigError(f"lockstep_timeout must be a finite number > 0 s, got {self.lockstep_timeout!r}")
        if not (isinstance(self.geometry_every, int) and self.geometry_every >= 1):
            raise ConfigError(f"geometry_every must be an int >= 1, got {self.geometry_every!r}")
        if not (self.command_hold > 0):
            raise ConfigError(f"command_hold must be > 0 s, got {self.command_hold!r}")


@dataclass(slots=True)
class _Held:
    cmd: convert.IncomingCommand
    since: float  #: [s] simulation time it arrived


def _error(code: str, message: str = "", capability: int | None = None):
    e = error_pb.SimulatorError(code=code, message=message[:300])
    if capability is not None:
        e.unsupported_capability = capability
    return e


_NOTE_CODES = {
    "unknown_robot": "SSLCOMBO_UNKNOWN_ROBOT",
    "duplicate_robot": "SSLCOMBO_DUPLICATE_ROBOT",
    "bad_value": "SSLCOMBO_BAD_VALUE",
    "too_many": "SSLCOMBO_TOO_MANY",
    "unsupported": "SSLCOMBO_UNSUPPORTED",
    "not_ours": "SSLCOMBO_TEAM_RUN_BY_SERVER",
    "mixed_teams": "SSLCOMBO_MIXED_TEAMS",
}


def _note_errors(notes) -> list:
    out = []
    for reason, detail in notes:
        cap = None
        if reason == "unsupported" and "wheel" in detail:
            cap = error_pb.SIMULATOR_CAPABILITY_MOVE_WHEEL_VELOCITY
        out.append(_error(_NOTE_CODES.get(reason, "SSLCOMBO_" + reason.upper()), detail, cap))
    return out


class SimServer:
    """The simulator ``sim`` (a ``sslcombo.sim.Simulator``) on the network; see the module docstring.

    ``controllers``: team -> function(observation) -> commands, for teams run in this process.
    ``on_step``: called with each observation (e.g. an episode referee); return True to stop.
    ``geometry_ball``: the ball model the geometry packet publishes (default: the nominal one).
    """

    def __init__(self, sim, config: ServerConfig = ServerConfig(), *,
                 controllers: Mapping[str, Controller] | None = None,
                 on_step: Callable[[object], bool] | None = None, geometry_ball: TwoPhaseBall | None = None):
        self.sim = sim
        self.config = config
        self.controllers = dict(controllers or {})
        for t in self.controllers:
            if t not in TEAMS:
                raise ConfigError(f"controllers must be keyed by team {TEAMS}, got {t!r}")
        self.on_step = on_step
        self.counter = DropCounter("sim server")
        self.speed = config.speed
        self.vision_targets: list[Endpoint] = list(config.vision_targets)  #: may grow while running
        self._held: dict[tuple[str, int], _Held] = {}
        self._grsim_senders: dict[tuple[str, int], str] = {}
        self._owners: dict[str, tuple[str, int]] = {}  #: tournament mode: port name -> its client
        self._answers: dict[str, int] = {t: 0 for t in TEAMS}  #: accepted command packets per team
        self._last_obs = None
        self.lockstep_timeouts = 0  #: steps taken without a lockstep team's answer (the run is then not reproducible)
        self._misses: dict[str, int] = {t: 0 for t in TEAMS}
        self._absent: set[str] = set()
        self._published = 0
        self._frames_sent = 0
        self._last_status = time.monotonic()
        self._sockets: dict[str, UdpReceiver] = {}
        p = config.ports
        try:
            self._sockets["control"] = UdpReceiver(Endpoint(config.bind, p.control))
            self._sockets["blue"] = UdpReceiver(Endpoint(config.bind, p.blue))
            self._sockets["yellow"] = UdpReceiver(Endpoint(config.bind, p.yellow))
            if config.grsim:
                self._sockets["grsim"] = UdpReceiver(Endpoint(config.bind, p.grsim))
            self.vision = UdpSender(bind=config.bind, interface=config.vision_interface)
        except BaseException:
            self.close()
            raise
        radius = max((s.profile.radius for s in sim.specs), default=0.09)
        self._geometry = convert.field_to_geometry(sim.field, geometry_ball or load_ball(), robot_radius=radius)
        self._kick_max = {s.key: s.profile.max_kick_speed for s in sim.specs}
        self._front = {s.key: (s.profile.kicker_offset, s.profile.radius) for s in sim.specs}

    @property
    def published(self) -> int:
        """Vision frames published so far (a step that publishes none leaves it unchanged)."""
        return self._published

    # -- addresses --------------------------------------------------------------------------
    def port(self, name: str) -> int:
        """The bound port of "control", "blue", "yellow" or "grsim" (useful with port 0)."""
        return self._sockets[name].port

    # -- inputs -----------------------------------------------------------------------------
    def _ball_at_face(self, key) -> bool:
        """The ball lies (slowly) in front of robot ``key``'s kicker face, within ``AT_FACE``."""
        obs = self._last_obs
        truth = obs.truth if obs is not None else self.sim.truth()
        r = truth.robots[key]
        offset, radius = self._front[key]
        c, s = math.cos(float(r.theta)), math.sin(float(r.theta))
        dx, dy = float(truth.ball_pos[0] - r.pos[0]), float(truth.ball_pos[1] - r.pos[1])
        ahead, side = c * dx + s * dy, -s * dx + c * dy
        gap = ahead - offset - self.sim.config.ball.radius
        half_face = math.sqrt(max(radius * radius - offset * offset, 0.0))
        return (abs(side) <= half_face and -0.005 < gap <= AT_FACE
                and math.hypot(*(float(v) for v in truth.ball_vel)) < AT_FACE_SPEED)

    def _truth_theta(self, key) -> float:
        obs = self._last_obs
        truth = obs.truth if obs is not None else self.sim.truth()
        return float(truth.robots[key].theta)

    def _take_commands(self, team: str, cmds, notes: list) -> list:
        """Hold the commands of ``team``; return the RobotFeedback messages for the answer."""
        feedback = []
        if team in self.controllers:
            for c in cmds:
                self.counter.drop("not_ours", f"({team} is run by the server)")
                notes.append(("not_ours", f"{team} {c.robot_id} is run by the server"))
            return feedback
        fb_now = self._last_obs.feedback if self._last_obs is not None else {}
        for c in cmds:
            key = (team, c.robot_id)
            if key not in self.sim.index:
                self.counter.drop("unknown_robot", f"({team} {c.robot_id} is not in the simulation)")
                notes.append(("unknown_robot", f"{team} {c.robot_id} is not in the simulation"))
                continue
            self._held[key] = _Held(c, self.sim.time)
            fb = fb_now.get(key)
            feedback.append(feedback_pb.RobotFeedback(id=c.robot_id,
                                                      dribbler_ball_contact=bool(fb.ball_contact) if fb else False))
        self._answers[team] += 1
        self._misses[team] = 0
        self._absent.discard(team)
        return feedback

    def _owned(self, port: str, sender) -> bool:
        """Tournament mode: True if ``sender`` is (or becomes) the client of ``port``."""
        if not self.config.tournament:
            return True
        owner = self._owners.setdefault(port, sender)
        if owner != sender:
            self.counter.drop("second_client", f"({sender[0]}:{sender[1]} on the {port} port of {owner[0]}:{owner[1]})")
            return False
        return True

    def _on_team_port(self, team: str, data: bytes, sender) -> None:
        if not self._owned(team, sender):
            return
        req = inbound.read_robot_control(data, self.counter)
        if req is None:
            return
        notes = list(req.notes)
        feedback = self._take_commands(team, req.commands, notes)
        resp = feedback_pb.RobotControlResponse(feedback=feedback, errors=_note_errors(notes))
        self._reply(self._sockets[team], resp, sender)

    def _on_grsim(self, data: bytes, sender) -> None:
        req = inbound.read_grsim(data, self.counter)
        if req is None:
            return
        notes = list(req.notes)
        if req.team is not None:
            bound = self._grsim_senders.setdefault(sender, req.team)
            if bound != req.team:
                self.counter.drop("mixed_teams", f"({sender[0]}:{sender[1]} sent {bound} before, now {req.team})")
            else:
                self._take_commands(req.team, req.commands, notes)
        self._apply_teleports(req.teleports, notes)

    def _on_control(self, data: bytes, sender) -> None:
        if self.config.tournament and not Endpoint(sender[0], 0).loopback:
            self.counter.drop("second_client", f"(simulator control from {sender[0]} in tournament mode)")
            return
        req = inbound.read_simulator_command(data, self.counter)
        if req is None:
            return
        notes = list(req.notes)
        self._apply_teleports(req.teleports, notes)
        if req.speed is not None:
            self.speed = req.speed
        errors = _note_errors(notes)
        if req.config is not None:
            errors.append(_error("SSLCOMBO_UNSUPPORTED_CONFIG",
                                 "this simulator takes its field, robots and realism from its command line"))
        self._reply(self._sockets["control"], control_pb.SimulatorResponse(errors=errors), sender)

    def _apply_teleports(self, teleports, notes: list) -> None:
        """All of a packet's teleports together if they fit (``arrange``), else one by one."""
        if not teleports:
            return
        if len(teleports) > 1 and self._arrange_together(teleports):
            self._last_obs = None
            return
        self._apply_one_by_one(teleports, notes)

    def _arrange_together(self, teleports) -> bool:
        sim = self.sim
        truth = sim.truth()
        robots, ball = {}, None
        for t in teleports:
            if t.target == "ball":
                cur = truth.ball_pos
                ball = (t.x if t.x is not None else float(cur[0]), t.y if t.y is not None else float(cur[1]), t.vx, t.vy)
                continue
            key = (t.team, t.robot_id)
            if key not in sim.index or t.present is False or key in robots:
                return False
            rt = truth.robots[key]
            robots[key] = (t.x if t.x is not None else float(rt.pos[0]), t.y if t.y is not None else float(rt.pos[1]),
                           t.theta if t.theta is not None else float(rt.theta), t.vx, t.vy)
        try:
            sim.arrange(robots, ball=ball)
        except InputError:
            return False
        for key in robots:
            self._held.pop(key, None)
        for _ in teleports:
            self.counter.accept("teleport")
        return True

    def _apply_one_by_one(self, teleports, notes: list) -> None:
        sim = self.sim
        for t in teleports:
            try:
                if t.target == "ball":
                    cur = sim.truth().ball_pos
                    sim.place_ball(t.x if t.x is not None else float(cur[0]),
                                   t.y if t.y is not None else float(cur[1]), t.vx, t.vy)
                else:
                    key = (t.team, t.robot_id)
                    if key not in sim.index:
                        self.counter.drop("unknown_robot", f"(teleport of {t.team} {t.robot_id})")
                        notes.append(("unknown_robot", f"teleport of {t.team} {t.robot_id}"))
                        continue
                    if t.present is False:
                        self.counter.drop("unsupported", "(removing a robot)")
                        notes.append(("unsupported", f"removing {t.team} {t.robot_id} from the field"))
                        continue
                    rt = sim.truth().robots[key]
                    sim.place_robot(t.team, t.robot_id, t.x if t.x is not None else float(rt.pos[0]),
                                    t.y if t.y is not None else float(rt.pos[1]),
                                    t.theta if t.theta is not None else float(rt.theta), t.vx, t.vy)
                    self._held.pop(key, None)
                self.counter.accept("teleport")
            except InputError as exc:
                self.counter.drop("bad_value", f"(teleport rejected: {exc})")
                notes.append(("bad_value", f"teleport rejected: {exc}"))
        self._last_obs = None

    def _reply(self, sock: UdpReceiver, msg, sender) -> None:
        try:
            sock.sock.sendto(msg.SerializeToString(), sender)
        except OSError:
            self.counter.drop("unsupported", f"(cannot answer {sender})")

    def poll(self, timeout: float) -> int:
        """Handle every datagram that arrives within ``timeout`` [s]; return how many there were."""
        ready = wait_readable(list(self._sockets.values()), timeout)
        n = 0
        for name, sock in self._sockets.items():
            if sock not in ready:
                continue
            for data, sender in sock.drain(200):
                n += 1
                if name in TEAMS:
                    self._on_team_port(name, data, sender)
                elif name == "grsim":
                    self._on_grsim(data, sender)
                else:
                    self._on_control(data, sender)
        return n

    # -- stepping ---------------------------------------------------------------------------
    def _commands(self) -> list[RobotCommand]:
        sim = self.sim
        now = sim.time
        out = []
        for key, held in list(self._held.items()):
            if now - held.since > self.config.command_hold:
                del self._held[key]
                continue
            cmd = held.cmd
            if cmd.kick_speed > self._kick_max[key]:
                cmd = replace(cmd, kick_speed=self._kick_max[key])
            mode = KickMode.IMMEDIATE if cmd.kick_speed > 0 and self._ball_at_face(key) else KickMode.ON_CONTACT
            out.append(cmd.to_command(key[0], self._truth_theta(key), mode))
        for team, ctl in self.controllers.items():
            for c in ctl(self._last_obs):
                if c.team == team:
                    out.append(c)
        return out

    def step(self):
        """One control period: commands in force -> simulator -> vision out. Returns the observation."""
        obs = self.sim.step(self._commands())
        self._last_obs = obs
        for key, fb in obs.feedback.items():
            held = self._held.get(key)
            if fb.kicked and held is not None and held.cmd.kick_speed > 0:
                held.cmd = replace(held.cmd, kick_speed=0.0)  # fired: re-armed only by a new packet
        for frame in obs.frames:
            self.publish(frame)
        self._status()
        return obs

    def publish(self, frame) -> None:
        """Send one vision frame (with the geometry every ``geometry_every`` packets)."""
        if frame.t_sent < self.sim.time:  # it goes out now, at the end of the control step that delivered it
            frame = replace(frame, t_sent=float(self.sim.time))
        w = wrapper_pb.SSL_WrapperPacket()
        w.detection.CopyFrom(convert.frame_to_detection(frame, self.config.time_offset))
        if self._frames_sent % self.config.geometry_every == 0:
            w.geometry.CopyFrom(self._geometry)
        w.source = wrapper_pb.SSL_SOURCE_OTHER
        data = w.SerializeToString()
        for target in self.vision_targets:
            self.vision.send(data, target)
        self._frames_sent += 1
        self._published += 1

    def publish_geometry(self) -> None:
        """Send a packet with only the geometry."""
        geo = wrapper_pb.SSL_WrapperPacket(geometry=self._geometry, source=wrapper_pb.SSL_SOURCE_OTHER)
        for target in self.vision_targets:
            self.vision.send(geo.SerializeToString(), target)

    def _status(self, force: bool = False) -> None:
        every = self.config.status_every
        now = time.monotonic()
        if force or (every > 0 and now - self._last_status >= every):
            self._last_status = now
            log.info("t=%.2f s, %d vision frames sent, %s", self.sim.time, self._frames_sent, self.counter.line())

    def status_line(self) -> str:
        return f"t={self.sim.time:.2f} s, {self._frames_sent} vision frames sent, {self.counter.line()}"

    def _wait_lockstep(self, before: dict[str, int]) -> None:
        """Wait for each lockstep team's answer to the frame just published.

        A team that missed ``LOCKSTEP_GIVE_UP`` answers in a row is not waited for any more
        until it sends again (a dead client must not slow the simulation to one step per
        timeout).
        """
        deadline = time.monotonic() + self.config.lockstep_timeout
        waiting = [t for t in self.config.lockstep if t not in self.controllers and t not in self._absent]
        while waiting:
            left = deadline - time.monotonic()
            if left <= 0:
                self.lockstep_timeouts += 1
                for t in waiting:
                    self._misses[t] += 1
                    if self._misses[t] >= LOCKSTEP_GIVE_UP:
                        self._absent.add(t)
                        log.warning("lockstep: %s missed %d answers in a row; not waiting for it until it sends again",
                                    t, self._misses[t])
                log.warning("lockstep: no answer from %s in %.2f s at t=%.3f s; stepping anyway (%d so far)",
                            waiting, self.config.lockstep_timeout, self.sim.time, self.lockstep_timeouts)
                return
            self.poll(left)
            waiting = [t for t in waiting if self._answers[t] == before[t]]

    def _wait_start(self) -> None:
        """Lockstep: wait until every lockstep team has sent a packet (geometry re-sent meanwhile)."""
        deadline = time.monotonic() + self.config.start_timeout
        waiting = [t for t in self.config.lockstep if t not in self.controllers and self._answers[t] == 0]
        last_geo = time.monotonic()
        while waiting and time.monotonic() < deadline:
            self.poll(0.1)
            if time.monotonic() - last_geo > 0.5:
                self.publish_geometry()
                last_geo = time.monotonic()
            waiting = [t for t in waiting if self._answers[t] == 0]
        if waiting:
            log.warning("lockstep: %s did not show up within %.0f s; starting without", waiting,
                        self.config.start_timeout)

    def serve(self, duration: float | None = None, wall_limit: float | None = None) -> object:
        """Run until ``duration`` [s] of simulated time, ``wall_limit`` [s] of wall time, ``on_step``
        returning True, or KeyboardInterrupt. Returns the last observation."""
        sim = self.sim
        dt = sim.config.control_dt
        t_end = None if duration is None else sim.time + duration
        wall_end = None if wall_limit is None else time.monotonic() + wall_limit
        next_tick = time.monotonic()
        obs = None
        self.publish_geometry()  # before the first frame, so clients can set up
        if self.config.lockstep:
            self._wait_start()
        try:
            while True:
                if t_end is not None and sim.time >= t_end - 1e-9:
                    break
                if wall_end is not None and time.monotonic() >= wall_end:
                    break
                if self.config.lockstep:
                    self.poll(0.0)
                else:
                    while True:  # take input until the next tick
                        left = next_tick - time.monotonic() if math.isfinite(self.speed) else 0.0
                        self.poll(max(left, 0.0))
                        if left <= 0:
                            break
                before = dict(self._answers)
                published = self._published
                obs = self.step()
                if self.on_step is not None and self.on_step(obs):
                    break
                if self.config.lockstep and self._published > published:
                    self._wait_lockstep(before)
                if math.isfinite(self.speed):
                    next_tick += dt / self.speed
                    if time.monotonic() - next_tick > 0.25:  # far behind: do not burst to catch up
                        next_tick = time.monotonic()
        except KeyboardInterrupt:
            log.info("interrupted")
        self._status(force=True)
        return obs

    def close(self) -> None:
        for s in self._sockets.values():
            s.close()
        if getattr(self, "vision", None) is not None:
            self.vision.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
