"""Datagram readers: the bytes that arrive on each port, to sslcombo values, with every drop counted.

One function per port kind. They never raise on bad input: whatever is wrong is dropped and
counted in the ``DropCounter`` passed in, and the rest is returned. They hold no state and open
no socket, so the fuzz targets in ``fuzz/`` call exactly what the servers and the AI call.
"""

from __future__ import annotations

from dataclasses import dataclass, field

from ..errors import SslComboError
from ..frames import VisionFrame
from . import convert
from .packets import DropCounter, parse
from .proto import grSim_Packet_pb2 as grsim_pb
from .proto import ssl_gc_referee_message_pb2 as referee_pb
from .proto import ssl_simulation_control_pb2 as control_pb
from .proto import ssl_simulation_robot_control_pb2 as robot_pb
from .proto import ssl_simulation_robot_feedback_pb2 as feedback_pb
from .proto import ssl_vision_wrapper_pb2 as wrapper_pb
from .proto import ssl_vision_wrapper_tracked_pb2 as tracked_pb


@dataclass(frozen=True, slots=True)
class VisionPacket:
    """What one vision datagram carried."""

    frame: VisionFrame | None  #: detection, in our frame
    geometry: object | None  #: SSL_GeometryData


def read_vision(data: bytes, side: convert.Side, counter: DropCounter) -> VisionPacket | None:
    msg = parse(wrapper_pb.SSL_WrapperPacket, data, counter)
    if msg is None:
        return None
    if not (msg.HasField("detection") or msg.HasField("geometry")):
        counter.drop("no_content", "(wrapper without detection or geometry)")
        return None
    geometry = None
    if msg.HasField("geometry"):
        try:
            convert.geometry_to_field(msg.geometry)
        except SslComboError as exc:  # InputError (impossible sizes) or ConfigError (a Field check)
            counter.drop("bad_value", f"({exc})")
        else:
            geometry = msg.geometry
            counter.accept("geometry")
    frame = None
    if msg.HasField("detection"):
        frame, drops = convert.detection_to_frame(msg.detection, side)
        for reason in drops:
            counter.drop(reason, "(in a detection frame)")
        if frame is not None:
            counter.accept("detection")
    return VisionPacket(frame, geometry)


@dataclass(frozen=True, slots=True)
class RefereeView:
    """What the AI uses of the latest referee message."""

    command: str  #: e.g. "HALT", "STOP", "FORCE_START", "NORMAL_START"
    stage: str
    blue_on_positive_half: bool | None  #: None: the message does not say
    score_blue: int
    score_yellow: int
    packet_timestamp: float  #: [s] unix time

    @property
    def halted(self) -> bool:
        return self.command in ("HALT", "STOP", "TIMEOUT_BLUE", "TIMEOUT_YELLOW")


def referee_view(msg) -> RefereeView:
    return RefereeView(
        command=referee_pb.Referee.Command.Name(msg.command),
        stage=referee_pb.Referee.Stage.Name(msg.stage),
        blue_on_positive_half=msg.blue_team_on_positive_half if msg.HasField("blue_team_on_positive_half") else None,
        score_blue=int(msg.blue.score), score_yellow=int(msg.yellow.score),
        packet_timestamp=msg.packet_timestamp / 1e6)


def read_referee(data: bytes, counter: DropCounter) -> RefereeView | None:
    """A referee datagram as a ``RefereeView`` (None if dropped)."""
    msg = parse(referee_pb.Referee, data, counter)
    if msg is None:
        return None
    counter.accept("referee")
    return referee_view(msg)


def read_tracked(data: bytes, counter: DropCounter):
    """A ``TrackerWrapperPacket`` (validated structure; None if dropped)."""
    msg = parse(tracked_pb.TrackerWrapperPacket, data, counter)
    if msg is not None:
        counter.accept("tracked")
    return msg


@dataclass(frozen=True, slots=True)
class RobotControlRequest:
    """What one ``RobotControl`` asked for."""

    commands: tuple[convert.IncomingCommand, ...]
    notes: tuple[tuple[str, str], ...] = ()  #: (reason, detail) of what was dropped or changed


def read_robot_control(data: bytes, counter: DropCounter) -> RobotControlRequest | None:
    """A team port's ``RobotControl`` (None if the datagram was dropped)."""
    msg = parse(robot_pb.RobotControl, data, counter, allow_empty=True)
    if msg is None:
        return None
    cmds, drops = convert.robot_control_to_incoming(msg)
    for reason, detail in drops:
        counter.drop(reason, detail)
    counter.accept("robot_control")
    return RobotControlRequest(tuple(cmds), tuple(drops))


@dataclass(frozen=True, slots=True)
class SimulatorRequest:
    """What one ``SimulatorCommand`` asked for."""

    teleports: tuple[convert.Teleport, ...] = ()
    speed: float | None = None  #: [1] simulation speed relative to real time
    config: object | None = None  #: SimulatorConfig, when present
    notes: tuple[tuple[str, str], ...] = field(default=())  #: (reason, detail) of what was dropped


def read_simulator_command(data: bytes, counter: DropCounter) -> SimulatorRequest | None:
    msg = parse(control_pb.SimulatorCommand, data, counter)
    if msg is None:
        return None
    teleports, drops = [], []
    speed = None
    if msg.HasField("control"):
        teleports, drops = convert.simulator_control_to_teleports(msg.control)
        if msg.control.HasField("simulation_speed"):
            s = msg.control.simulation_speed
            if convert.all_finite(s) and 0 < s <= 1000:
                speed = float(s)
            else:
                drops.append(("bad_value", f"simulation_speed {s!r}"))
    for reason, detail in drops:
        counter.drop(reason, detail)
    counter.accept("simulator_command")
    return SimulatorRequest(tuple(teleports), speed, msg.config if msg.HasField("config") else None, tuple(drops))


@dataclass(frozen=True, slots=True)
class GrSimRequest:
    """What one ``grSim_Packet`` asked for."""

    team: str | None  #: the commands' team (None: no commands)
    commands: tuple[convert.IncomingCommand, ...]
    teleports: tuple[convert.Teleport, ...]
    notes: tuple[tuple[str, str], ...] = ()


def read_grsim(data: bytes, counter: DropCounter) -> GrSimRequest | None:
    msg = parse(grsim_pb.grSim_Packet, data, counter)
    if msg is None:
        return None
    if not (msg.HasField("commands") or msg.HasField("replacement")):
        counter.drop("no_content", "(grSim packet without commands or replacement)")
        return None
    team, cmds, teleports = None, [], []
    drops = []
    if msg.HasField("commands"):
        team, cmds, drops = convert.grsim_to_incoming(msg.commands)
    if msg.HasField("replacement"):
        teleports, more = convert.grsim_replacement_to_teleports(msg.replacement)
        drops += more
    for reason, detail in drops:
        counter.drop(reason, detail)
    counter.accept("grsim")
    return GrSimRequest(team, tuple(cmds), tuple(teleports), tuple(drops))


def read_robot_control_response(data: bytes, counter: DropCounter):
    """A simulator's ``RobotControlResponse`` (None if dropped)."""
    msg = parse(feedback_pb.RobotControlResponse, data, counter)
    if msg is not None:
        counter.accept("response")
    return msg


def read_simulator_response(data: bytes, counter: DropCounter):
    msg = parse(control_pb.SimulatorResponse, data, counter)
    if msg is not None:
        counter.accept("simulator_response")
    return msg


#: port kind -> reader(data, counter) used by the fuzz targets and tests
READERS = {
    "vision": lambda data, counter: read_vision(data, convert.Side("blue"), counter),
    "vision-flipped": lambda data, counter: read_vision(data, convert.Side("yellow", flip=True), counter),
    "referee": read_referee,
    "tracked": read_tracked,
    "robot_control": read_robot_control,
    "simulator_command": read_simulator_command,
    "grsim": read_grsim,
    "robot_control_response": read_robot_control_response,
    "simulator_response": read_simulator_response,
}
