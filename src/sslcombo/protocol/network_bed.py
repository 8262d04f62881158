"""The network test bed: a simulator on the league's protocols, driven as a team drives it.

``NetworkBed`` is a ``calibration.bed.TestBed`` over UDP: vision from SSL-Vision packets
(``protocol.team_io.VisionInput``, the vision frame as it is: no side flip), robot commands over
the simulation protocol (``RobotControl`` to the team's port; ER-Force's simulator, our
``SimServer``) or grSim's legacy ``grSim_Packet`` (``protocol.team_io.CommandOutput``),
placements through the simulation protocol's ``SimulatorCommand`` teleports (control port) or
grSim's replacement packet (``protocol.convert``), the ball with a velocity if asked.

- **Clock**: the frames' ``t_sent`` (the newest one received); the frames' ``t_capture`` is on the
  same clock on a simulator, which is what the routine's response fit assumes.
- **Step**: one command packet (every robot of ours; those not commanded are told to stop), then
  wait for the next vision frame(s). ``control_dt`` is the camera's frame period, measured when
  connecting. Against a simulator in lockstep with us (``sslcombo sim serve --lockstep blue``) a
  step is exactly one frame; against a real-time one, whatever arrived since, and the frames that
  queued up while the routine was fitting are taken before it places or commands, and before a
  placement the next frame is awaited (the clock is then the newest frame's; a command goes out up
  to a frame after that ``t_sent``, which the fitted radio delay includes).
- **Feedback**: ``ball_contact`` from the simulation protocol's ``RobotControlResponse``
  (``dribbler_ball_contact``; grSim: never). Neither protocol says when a kicker fired, so kicks
  are inferred from vision (``calibration.kick_seen.KickSeen``); ``feedback_delay`` is the camera's delay
  plus the detections that takes.
- **Errors**: nothing on the vision port, no geometry, our robots not in the frames, no answer
  on the simulation protocol's team port, a placement the simulator refuses or that vision does
  not show: each a ``ConfigError`` naming the address and what was expected.
"""

from __future__ import annotations

import logging
import math
import time
from collections.abc import Mapping, Sequence

import numpy as np

from ..calibration.bed import BedObservation, Feedback, RobotKey
from ..calibration.kick_seen import POST, KickSeen
from ..errors import ConfigError
from ..frames import KickMode, RobotCommand
from ..geometry.field import Field
from . import convert
from .packets import DropCounter, parse
from .ports import LOOPBACK, Endpoint, SimulatorPorts
from .proto import ssl_simulation_control_pb2 as control_pb
from .team_io import CommandOutput, VisionInput
from .transport import UdpSender

log = logging.getLogger("sslcombo.calibration")

PROBE_FRAMES = 30  #: frames stepped when connecting (frame period, delay, our robots seen)
PLACE_TOLERANCE = 0.05  #: [m] a placed robot must be seen this close to where it was put ...
PLACE_SEEN = 0.6  #: [s] ... within this much bed time after the placement


class NetworkBed:
    """``TestBed`` over the network; see the module docstring. ``connect`` builds one."""

    def __init__(self, name: str, protocol: str, vision: Endpoint, simulator: SimulatorPorts, robots: Sequence[int],
                 face: float, *, team: str = "blue", interfaces: Sequence[str] = (LOOPBACK,),
                 step_timeout: float = 5.0) -> None:
        self.name = str(name)
        self.protocol = protocol
        self.team = team
        self.robots: tuple[RobotKey, ...] = tuple((team, int(i)) for i in robots)
        if not self.robots:
            raise ConfigError("a test bed needs at least one robot")
        self.vision_at = vision
        self.step_timeout = float(step_timeout)
        self.input = VisionInput(team, vision, None, interfaces=interfaces, side_mode="positive")
        try:
            self.output = CommandOutput(team, protocol, simulator)
            self.control = UdpSender(bind=LOOPBACK if Endpoint(simulator.host, 0).loopback else "0.0.0.0")
        except BaseException:
            self.input.close()
            raise
        self.place_at = Endpoint(simulator.host, simulator.control if protocol == "simulation" else simulator.grsim)
        self.replies = DropCounter("simulator control replies")
        self.kicks = KickSeen(face)
        self.field: Field | None = None
        self.control_dt = 1 / 60  #: [s] measured when connecting
        self.feedback_delay = 0.25  #: [s] measured when connecting
        self._time = 0.0
        self._last_capture = -math.inf
        self._answered = False
        self._waiting: list = []  #: frames taken by ``_catch_up``, handed out with the next step's
        self._placed: tuple[float, dict] | None = None  #: (bed time, {robot id: (x, y)}) awaiting confirmation

    # -- connecting ---------------------------------------------------------------------------
    @classmethod
    def connect(cls, name: str, protocol: str, vision: Endpoint, simulator: SimulatorPorts, robots: Sequence[int],
                face: float, *, team: str = "blue", interfaces: Sequence[str] = (LOOPBACK,),
                timeout: float = 5.0) -> "NetworkBed":
        """A bed that has been ``start``ed."""
        bed = cls(name, protocol, vision, simulator, robots, face, team=team, interfaces=interfaces)
        try:
            bed.start(timeout)
        except BaseException:
            bed.close()
            raise
        return bed

    @property
    def vision_port(self) -> int:
        """The port vision is received on (useful when ``vision`` asked for port 0)."""
        return self.input.vision.port

    def start(self, timeout: float = 5.0) -> None:
        """Wait for vision and geometry, step ``PROBE_FRAMES`` frames, check our robots and the command port."""
        team = self.team
        self._wait_geometry(timeout)
        delays, stamps, seen = [], [], set()
        patience, self.step_timeout = self.step_timeout, max(self.step_timeout, timeout)  # a first step may compile
        for k in range(PROBE_FRAMES):
            obs = self.step()
            self.step_timeout = patience
            for f in obs.frames:
                delays.append(f.t_sent - f.t_capture)
                stamps.append(f.t_capture)
                seen |= {r.robot_id for r in (f.robots_blue if team == "blue" else f.robots_yellow)}
        gaps = np.diff(np.unique(stamps))
        if not len(gaps):
            raise ConfigError(f"vision on {self.vision_at} delivered frames without time stamps that advance")
        self.control_dt = float(np.median(gaps))
        self.feedback_delay = float(np.median(delays)) + (POST + 5) * self.control_dt
        missing = [i for _, i in self.robots if i not in seen]
        if missing:
            raise ConfigError(f"{team} robots {missing} are not in the vision frames from {self.vision_at} (it shows "
                              f"{team} {sorted(seen)}); expected every robot the calibration uses "
                              f"({[i for _, i in self.robots]})")
        if self.protocol == "simulation" and not self._answered:
            raise ConfigError(f"no RobotControlResponse from {self.output.target} after {PROBE_FRAMES} command packets: "
                              f"expected a simulator on the simulation protocol there (the {team} team's port; "
                              f"ER-Force and sslcombo: 10301 blue, 10302 yellow), or use --target grsim")

    def _wait_geometry(self, timeout: float) -> None:
        deadline = time.monotonic() + timeout
        got_any = False
        last_hello = -math.inf
        while self.input.geometry is None and time.monotonic() < deadline:
            if time.monotonic() - last_hello > 0.2:  # a lockstep simulator starts when we have spoken
                self.output.send([RobotCommand(k[0], k[1]) for k in self.robots])
                last_hello = time.monotonic()
            got_any |= bool(self.input.poll(0.05)) or sum(self.input.counter.accepted.values()) > 0
        if self.input.geometry is None:
            if got_any:
                raise ConfigError(f"vision on {self.vision_at} came without a geometry packet within {timeout:g} s: "
                                  f"expected SSL_GeometryData (the field's size) in the SSL_WrapperPackets")
            raise ConfigError(f"nothing arrived on {self.vision_at} within {timeout:g} s: expected SSL-Vision packets "
                              f"(SSL_WrapperPacket) from a simulator; is it running and publishing there "
                              f"(sslcombo sim serve, grSim, the ER-Force simulator; --vision HOST:PORT)?")
        self.field = convert.geometry_to_field(self.input.geometry)

    # -- the TestBed protocol -------------------------------------------------------------------
    @property
    def time(self) -> float:
        """[s] the bed's clock: the newest frame's ``t_sent``."""
        return self._time

    def place(self, robots: Mapping[RobotKey, Sequence[float]], ball: Sequence[float] | None = None,
              ball_velocity: Sequence[float] | None = None) -> None:
        """Teleport robots (x, y, theta) at rest and the ball (x, y), at rest or moving at ``ball_velocity``."""
        teleports, where = [], {}
        for key, pose in robots.items():
            if key not in self.robots:
                raise ConfigError(f"robot {key} is not one of the bed's robots {list(self.robots)}")
            x, y, th = (float(v) for v in pose)
            teleports.append(convert.Teleport("robot", key[0], key[1], x, y, th))
            where[key[1]] = (x, y)
        if ball is not None:
            vx, vy = (0.0, 0.0) if ball_velocity is None else (float(ball_velocity[0]), float(ball_velocity[1]))
            teleports.append(convert.Teleport("ball", x=float(ball[0]), y=float(ball[1]), vx=vx, vy=vy))
        elif ball_velocity is not None:
            raise ConfigError("a ball velocity needs a ball position")
        self._catch_up(fresh=True)  # a real-time simulator ran on while we were away: place it now, not then
        if self.protocol == "simulation":
            msg = convert.teleports_to_simulator_command(teleports)
        else:
            msg = convert.teleports_to_grsim(teleports)
        self.control.send(msg.SerializeToString(), self.place_at)
        self.kicks.reset(self._time)
        self._placed = (self._time, where)

    def step(self, commands: Sequence[RobotCommand] = ()) -> BedObservation:
        """Send one command per robot of ours (the others stop), then take the next vision frame(s)."""
        self._catch_up()
        given = {(c.team, c.robot_id): c for c in commands}
        out = [given.get(k, RobotCommand(k[0], k[1])) for k in self.robots]
        for c in out:
            if c.kick_mode is not KickMode.NONE and c.kick_speed > 0:
                self.kicks.sent(c.robot_id, self._time)
        self.output.send(out, timestamp=self._time)
        frames = self._next_frames()
        self._read_control()
        self.output.read_replies()
        self._answered |= bool(self.output.ball_contact)
        for f in frames:
            self.kicks.add(f, self.team)
        self._check_placed(frames)
        found = self.kicks.found(self._time)
        feedback = {k: Feedback(bool(self.output.ball_contact.get(k[1], False)), k[1] in found, found.get(k[1]))
                    for k in self.robots}
        return BedObservation(self._time, tuple(frames), feedback)

    # -- inside ---------------------------------------------------------------------------------
    def _catch_up(self, fresh: bool = False) -> None:
        """Take the frames already waiting (a real-time simulator runs on between our steps), so
        that the clock is the newest frame's before we place or command; kept for the next step.
        ``fresh``: if any were waiting, also wait for the next one to arrive (after a long pause the
        socket's buffer may hold old frames and have dropped the newer ones: the next is current)."""
        waiting = [f for f in self.input.poll(0.0) if f.t_capture > self._last_capture]
        if waiting and fresh:
            waiting += self._await_frames([f.t_capture for f in waiting])
        if waiting:
            self._waiting += waiting
            self._last_capture = max(f.t_capture for f in waiting)
            self._time = max(self._time, max(f.t_sent for f in waiting))

    def _await_frames(self, seen) -> list:
        """Frames newer than ``seen`` (capture times) as they arrive, waiting up to ``step_timeout``."""
        newest = max([self._last_capture, *seen])
        deadline = time.monotonic() + self.step_timeout
        frames: list = []
        while not frames:
            left = deadline - time.monotonic()
            if left <= 0:
                raise ConfigError(f"vision on {self.vision_at} stopped: no new frame for {self.step_timeout:g} s "
                                  f"(expected one per camera frame; did the simulator stop or stop waiting for us?)")
            frames = [f for f in self.input.poll(min(left, 0.5)) if f.t_capture > newest]
        return frames

    def _next_frames(self) -> list:
        frames = self._await_frames(())
        self._last_capture = max(f.t_capture for f in frames)
        self._time = max(self._time, max(f.t_sent for f in frames))
        frames, self._waiting = self._waiting + frames, []
        return frames

    def _read_control(self) -> None:
        """The simulator's answers to our teleports (simulation protocol); a refusal is an error."""
        for data, _ in self.control.drain():
            msg = parse(control_pb.SimulatorResponse, data, self.replies, allow_empty=True)  # empty: all done
            if msg is not None and msg.errors:
                what = "; ".join(f"{e.code} {e.message}".strip() for e in msg.errors)
                raise ConfigError(f"the simulator at {self.place_at} refused a placement: {what}")

    def _check_placed(self, frames) -> None:
        if self._placed is None:
            return
        t_place, where = self._placed
        mine = [f for f in frames if f.t_capture >= t_place + 0.1]
        for f in mine:
            seen = {r.robot_id: (r.x, r.y) for r in (f.robots_blue if self.team == "blue" else f.robots_yellow)}
            if all(i in seen and math.dist(seen[i], p) <= PLACE_TOLERANCE for i, p in where.items()):
                self._placed = None
                return
        if self._time - t_place > PLACE_SEEN + self.feedback_delay:
            how = "SimulatorCommand teleports" if self.protocol == "simulation" else "grSim replacement"
            raise ConfigError(f"robots placed through {self.place_at} ({how}) did not show up there in vision "
                              f"within {PLACE_SEEN:g} s; expected the simulator to take placements on that port")

    def close(self) -> None:
        self.input.close()
        self.output.close()
        self.control.close()

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()
