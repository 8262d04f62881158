"""A team's network ends: vision and referee in (as ``VisionFrame``s in our frame), commands out.

``VisionInput`` receives ``SSL_WrapperPacket``s (and, when configured, ``Referee`` packets),
keeps the latest geometry and referee message, decides the side (from the referee's
``blue_team_on_positive_half`` when there is one) and converts detections to our frame.
``KickGate`` keeps it to one kick command per robot per vision frame. ``CommandOutput`` sends our ``RobotCommand``s as ssl-simulation-protocol ``RobotControl`` (to
the team's port) or as grSim's legacy ``grSim_Packet``, and reads the simulator's answers.
"""

from __future__ import annotations

import logging
import math
from collections.abc import Iterable, Sequence
from dataclasses import replace

from ..errors import ConfigError
from ..frames import KickMode, RobotCommand, VisionFrame
from . import convert, inbound
from .inbound import RefereeView
from .packets import DropCounter
from .ports import LOOPBACK, Endpoint, SimulatorPorts
from .transport import UdpReceiver, UdpSender, wait_readable

log = logging.getLogger("sslcombo.protocol")

PROTOCOLS = ("simulation", "grsim")
SIDE_MODES = ("auto", "positive", "negative")


class VisionInput:
    """Vision (and referee) receiver for one team; see the module docstring.

    ``side_mode``: "auto" (referee decides; without one blue attacks +x), "positive" or
    "negative" (our team attacks +x / -x of the vision frame, whatever the referee says).
    """

    def __init__(self, team: str, vision: Endpoint, referee: Endpoint | None = None, *,
                 interfaces: Sequence[str] = (LOOPBACK,), side_mode: str = "auto"):
        if side_mode not in SIDE_MODES:
            raise ConfigError(f"side must be one of {SIDE_MODES}, got {side_mode!r}")
        self.team = team
        self.side_mode = side_mode
        self.counter = DropCounter(f"{team} in")
        self.vision = UdpReceiver(vision, interfaces)
        try:
            self.referee_rx = UdpReceiver(referee, interfaces) if referee is not None else None
        except BaseException:
            self.vision.close()
            raise
        self.geometry = None  #: the latest SSL_GeometryData
        self.referee: RefereeView | None = None
        self.side = self._side()

    def _side(self) -> convert.Side:
        if self.side_mode == "positive":
            return convert.Side(self.team, flip=False)
        if self.side_mode == "negative":
            return convert.Side(self.team, flip=True)
        blue_pos = self.referee.blue_on_positive_half if self.referee is not None else None
        return convert.Side.for_team(self.team, blue_pos)

    def sources(self) -> list:
        return [s for s in (self.vision, self.referee_rx) if s is not None]

    def handle_vision(self, data: bytes) -> VisionFrame | None:
        """One vision datagram: geometry kept, detection converted (None if it had none)."""
        pkt = inbound.read_vision(data, self.side, self.counter)
        if pkt is None:
            return None
        if pkt.geometry is not None:
            self.geometry = pkt.geometry
        return pkt.frame

    def handle_referee(self, data: bytes) -> None:
        view = inbound.read_referee(data, self.counter)
        if view is not None:
            self.referee = view
            self.side = self._side()

    def poll(self, timeout: float) -> list[VisionFrame]:
        """Vision frames that arrived within ``timeout`` [s] (waits only until the first arrives)."""
        ready = wait_readable(self.sources(), timeout)
        frames = []
        if self.referee_rx is not None and self.referee_rx in ready:
            for data, _ in self.referee_rx.drain():
                self.handle_referee(data)
        if self.vision in ready:
            for data, _ in self.vision.drain():
                f = self.handle_vision(data)
                if f is not None:
                    frames.append(f)
        return frames

    def close(self) -> None:
        for s in self.sources():
            s.close()


class KickGate:
    """At most one kick command per robot per vision frame on the wire.

    grSim fires a legacy kick on every packet that arrives while the ball touches the kicker,
    and an armed simulation-protocol kicker fires again once a packet re-arms it; an AI that
    ticks more than once per frame (one tick per camera packet) would kick twice. A frame is
    known by its capture time (the cameras of one simulator frame share it): the first command
    of a frame that kicks robot r goes out, later ones of the same frame lose their kick (the
    motion is kept)."""

    def __init__(self) -> None:
        self._kicked: dict[int, float] = {}  #: robot id -> capture time of the frame it was last sent a kick in
        self.stripped = 0  #: kicks held back so far

    def filter(self, commands: Iterable[RobotCommand], t_capture: float) -> list[RobotCommand]:
        out = []
        for c in commands:
            if c.kick_mode is not KickMode.NONE and c.kick_speed > 0:
                if self._kicked.get(c.robot_id, -math.inf) >= t_capture:
                    c = replace(c, kick_speed=0.0, kick_mode=KickMode.NONE)
                    self.stripped += 1
                else:
                    self._kicked[c.robot_id] = t_capture
            out.append(c)
        return out


class CommandOutput:
    """Sends one team's commands to a simulator; see the module docstring."""

    def __init__(self, team: str, protocol: str = "simulation", ports: SimulatorPorts = SimulatorPorts(),
                 *, dribbler_full_rpm: float = convert.DRIBBLER_FULL_RPM):
        if protocol not in PROTOCOLS:
            raise ConfigError(f"protocol must be one of {PROTOCOLS}, got {protocol!r}")
        self.team = team
        self.protocol = protocol
        self.dribbler_full_rpm = dribbler_full_rpm
        port = ports.team_port(team) if protocol == "simulation" else ports.grsim
        self.target = Endpoint(ports.host, port)
        bind = LOOPBACK if Endpoint(ports.host, 0).loopback else "0.0.0.0"
        self.sender = UdpSender(bind=bind)
        self.counter = DropCounter(f"{team} replies")
        self.ball_contact: dict[int, bool] = {}  #: robot id -> dribbler_ball_contact (simulation protocol)
        self.errors: list[str] = []  #: the latest distinct simulator error codes

    def send(self, commands: Iterable[RobotCommand], timestamp: float = 0.0) -> bool:
        own = []
        for c in commands:
            if c.team != self.team:
                self.counter.drop("not_ours", f"(command for {c.team} {c.robot_id})")
                continue
            own.append(c)
        if self.protocol == "simulation":
            msg = convert.commands_to_robot_control(own, self.dribbler_full_rpm)
        else:
            msg = convert.commands_to_grsim(own, self.team, timestamp)
        return self.sender.send(msg.SerializeToString(), self.target)

    def read_replies(self) -> None:
        """Take the simulator's RobotControlResponses (simulation protocol; grSim sends none here)."""
        for data, _ in self.sender.drain():
            msg = inbound.read_robot_control_response(data, self.counter)
            if msg is None:
                continue
            for fb in msg.feedback:
                self.ball_contact[int(fb.id)] = bool(fb.dribbler_ball_contact)
            for err in msg.errors:
                code = err.code or "error"
                if code not in self.errors:
                    self.errors = (self.errors + [code])[-8:]
                    log.warning("simulator error for %s: %s %s", self.team, code, err.message)

    def close(self) -> None:
        self.sender.close()
