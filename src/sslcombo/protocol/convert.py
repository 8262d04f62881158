"""The boundary between protobuf messages and sslcombo's types: mm <-> m and the side flip.

Inside sslcombo everything is SI and the AI's team attacks +x. On the wire, ssl-vision
detections and geometry are in millimetres, the simulation protocol and grSim commands are
SI, and the frame is the vision frame, in which our team may attack -x. ``Side`` holds that
choice; with ``flip`` the AI's frame is the vision frame turned by 180 degrees
(x, y -> -x, -y; heading + pi). Robot-local velocities need no flip.

Every number that crosses is checked: a non-finite or absurd value, or a robot id outside
0..15, drops its item (a ball, a robot, a command, a teleport) with a reason, which the caller
counts; the rest of the packet is kept.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, replace

from ..errors import InputError
from ..frames import BallDetection, KickMode, RobotCommand, RobotDetection, VisionFrame
from ..geometry.field import Field, field_names, load_field
from ..world.ball_model import TwoPhaseBall
from .proto import grSim_Packet_pb2 as grsim_pb
from .proto import ssl_gc_common_pb2 as gc_common
from .proto import ssl_simulation_control_pb2 as control_pb
from .proto import ssl_simulation_robot_control_pb2 as robot_pb
from .proto import ssl_vision_detection_pb2 as detection_pb
from .proto import ssl_vision_geometry_pb2 as geometry_pb

MM = 1000.0  #: millimetres per metre
MAX_ROBOT_ID = 15
MAX_COORD = 50.0  #: [m] |x|, |y| beyond this are absurd for any field
MAX_SPEED = 20.0  #: [m/s] translational command/teleport speeds beyond this are absurd
MAX_ANGULAR = 100.0  #: [rad/s]
MAX_KICK = 20.0  #: [m/s] kick speeds beyond this are absurd (the rules allow 6.5)
MAX_ANGLE = 1e3  #: [rad] orientations beyond this are absurd even before wrapping
MAX_TIME = 1e11  #: [s] timestamps beyond this (year 5138) are absurd
MAX_RPM = 1e6  #: dribbler speeds beyond this are absurd
MAX_ITEMS = 64  #: balls per frame, robots per team per frame, commands per packet
DRIBBLER_FULL_RPM = 1000.0  #: dribbler speed sent for ``RobotCommand.dribbler == 1``


def wrap(a: float) -> float:
    """Angle wrapped to (-pi, pi]."""
    w = math.remainder(a, 2 * math.pi)
    return math.pi if w == -math.pi else w


@dataclass(frozen=True, slots=True)
class Side:
    """Our team and how our frame (attacking +x) relates to the vision frame."""

    team: str = "blue"  #: "blue" or "yellow"
    flip: bool = False  #: True when our team attacks -x in the vision frame

    def __post_init__(self) -> None:
        if self.team not in ("blue", "yellow"):
            raise InputError(f"team must be 'blue' or 'yellow', got {self.team!r}")

    @property
    def other(self) -> str:
        return "yellow" if self.team == "blue" else "blue"

    def xy(self, x: float, y: float) -> tuple[float, float]:
        """A point or a world-frame vector from one frame to the other (the flip is its own inverse)."""
        return (-x, -y) if self.flip else (x, y)

    def angle(self, a: float) -> float:
        return wrap(a + math.pi) if self.flip else wrap(a)

    @staticmethod
    def for_team(team: str, blue_on_positive_half: bool | None = None) -> "Side":
        """The side from the referee's ``blue_team_on_positive_half`` (None: blue attacks +x)."""
        if blue_on_positive_half is None:
            blue_attacks_positive = True
        else:
            blue_attacks_positive = not blue_on_positive_half  # blue defends +x -> attacks -x
        attacks_positive = blue_attacks_positive if team == "blue" else not blue_attacks_positive
        return Side(team, flip=not attacks_positive)


def all_finite(*values: float) -> bool:
    """Whether every value is a finite number (no NaN, no infinity)."""
    return all(math.isfinite(v) for v in values)


def _coord_ok(x: float, y: float) -> bool:
    return all_finite(x, y) and abs(x) <= MAX_COORD and abs(y) <= MAX_COORD


# -- vision: detection frames ---------------------------------------------------------------

def detection_to_frame(det, side: Side) -> tuple[VisionFrame | None, list[str]]:
    """An ``SSL_DetectionFrame`` as a ``VisionFrame`` in our frame (m); and the drop reasons.

    The frame itself is None (reason "bad_value") when its timestamps are not finite times.
    """
    drops: list[str] = []
    if not (all_finite(det.t_capture, det.t_sent) and 0 <= det.t_capture <= MAX_TIME and 0 <= det.t_sent <= MAX_TIME):
        return None, ["bad_value"]
    balls = []
    for b in det.balls[:MAX_ITEMS]:
        x, y = b.x / MM, b.y / MM
        if not (_coord_ok(x, y) and math.isfinite(b.confidence)):
            drops.append("bad_value")
            continue
        fx, fy = side.xy(x, y)
        balls.append(BallDetection(fx, fy, min(max(float(b.confidence), 0.0), 1.0)))
    drops += ["too_many"] * max(0, len(det.balls) - MAX_ITEMS)
    teams = {}
    for team, robots in (("blue", det.robots_blue), ("yellow", det.robots_yellow)):
        out = []
        for r in robots[:MAX_ITEMS]:
            if not r.HasField("robot_id") or r.robot_id > MAX_ROBOT_ID:
                drops.append("unknown_robot")
                continue
            x, y = r.x / MM, r.y / MM
            theta = r.orientation if r.HasField("orientation") else 0.0
            if not (_coord_ok(x, y) and math.isfinite(theta) and abs(theta) <= MAX_ANGLE and math.isfinite(r.confidence)):
                drops.append("bad_value")
                continue
            fx, fy = side.xy(x, y)
            out.append(RobotDetection(int(r.robot_id), fx, fy, side.angle(float(theta)),
                                      min(max(float(r.confidence), 0.0), 1.0)))
        drops += ["too_many"] * max(0, len(robots) - MAX_ITEMS)
        teams[team] = tuple(out)
    frame = VisionFrame(frame_number=int(det.frame_number), t_capture=float(det.t_capture), t_sent=float(det.t_sent),
                        camera_id=int(det.camera_id), balls=tuple(balls),
                        robots_blue=teams["blue"], robots_yellow=teams["yellow"])
    return frame, drops


def frame_to_detection(frame: VisionFrame, time_offset: float = 0.0):
    """A ``VisionFrame`` in the vision frame (m) as an ``SSL_DetectionFrame`` (mm).

    ``time_offset`` [s] is added to both timestamps (e.g. a unix epoch for clients that expect
    wall-clock times).
    """
    det = detection_pb.SSL_DetectionFrame(frame_number=frame.frame_number, camera_id=frame.camera_id,
                                          t_capture=frame.t_capture + time_offset, t_sent=frame.t_sent + time_offset)
    for b in frame.balls:
        det.balls.add(confidence=b.confidence, x=b.x * MM, y=b.y * MM, z=0.0, pixel_x=b.x * MM, pixel_y=b.y * MM)
    for team, robots in (("blue", frame.robots_blue), ("yellow", frame.robots_yellow)):
        target = det.robots_blue if team == "blue" else det.robots_yellow
        for r in robots:
            target.add(confidence=r.confidence, robot_id=r.robot_id, x=r.x * MM, y=r.y * MM,
                       orientation=r.orientation, pixel_x=r.x * MM, pixel_y=r.y * MM, height=150.0)
    return det


# -- vision: geometry -----------------------------------------------------------------------

def _line(size, name, x1, y1, x2, y2, thickness, shape=None):
    seg = size.field_lines.add(name=name, thickness=thickness)
    seg.p1.x, seg.p1.y, seg.p2.x, seg.p2.y = x1, y1, x2, y2
    if shape is not None:
        seg.type = shape


def _arc(size, name, cx, cy, radius, a1, a2, thickness, shape=None):
    arc = size.field_arcs.add(name=name, radius=radius, a1=a1, a2=a2, thickness=thickness)
    arc.center.x, arc.center.y = cx, cy
    if shape is not None:
        arc.type = shape


def field_to_geometry(field: Field, ball: TwoPhaseBall, *, robot_radius: float = 0.09,
                      line_thickness: float = 0.01):
    """``SSL_GeometryData`` (mm; ball model in m/s^2, negative as the spec says) for a field preset."""
    g = geometry_pb.SSL_GeometryData()
    s = g.field
    L, W = field.length * MM, field.width * MM
    hl, hw = L / 2, W / 2
    t = line_thickness * MM
    s.field_length, s.field_width = round(L), round(W)
    s.goal_width, s.goal_depth = round(field.goal_width * MM), round(field.goal_depth * MM)
    s.boundary_width = round(field.boundary * MM)
    s.center_circle_radius = round(field.center_circle_radius * MM)
    s.line_thickness = round(t)
    s.ball_radius = ball.radius * MM
    s.max_robot_radius = robot_radius * MM
    if field.defense_shape == "rectangle":
        depth, width = field.defense_depth * MM, field.defense_width * MM
    else:  # old rules: quarter circles around the posts joined by a stretch -> bounding box
        depth, width = field.defense_radius * MM, (2 * field.defense_radius + field.defense_stretch) * MM
    s.penalty_area_depth, s.penalty_area_width = round(depth), round(width)
    T = geometry_pb
    _line(s, "TopTouchLine", -hl, hw, hl, hw, t, T.TopTouchLine)
    _line(s, "BottomTouchLine", -hl, -hw, hl, -hw, t, T.BottomTouchLine)
    _line(s, "LeftGoalLine", -hl, -hw, -hl, hw, t, T.LeftGoalLine)
    _line(s, "RightGoalLine", hl, -hw, hl, hw, t, T.RightGoalLine)
    _line(s, "HalfwayLine", 0, -hw, 0, hw, t, T.HalfwayLine)
    _line(s, "CenterLine", -hl, 0, hl, 0, t, T.CenterLine)
    _arc(s, "CenterCircle", 0, 0, field.center_circle_radius * MM, 0, 2 * math.pi, t, T.CenterCircle)
    if field.defense_shape == "rectangle":
        for sign, side in ((-1, "Left"), (1, "Right")):
            x_in = sign * (hl - depth)
            _line(s, f"{side}PenaltyStretch", x_in, -width / 2, x_in, width / 2, t,
                  T.LeftPenaltyStretch if side == "Left" else T.RightPenaltyStretch)
            _line(s, f"{side}FieldLeftPenaltyStretch", sign * hl, -sign * width / 2, x_in, -sign * width / 2, t,
                  T.LeftFieldLeftPenaltyStretch if side == "Left" else T.RightFieldLeftPenaltyStretch)
            _line(s, f"{side}FieldRightPenaltyStretch", sign * hl, sign * width / 2, x_in, sign * width / 2, t,
                  T.LeftFieldRightPenaltyStretch if side == "Left" else T.RightFieldRightPenaltyStretch)
    else:
        r, st = field.defense_radius * MM, field.defense_stretch * MM / 2
        _line(s, "LeftPenaltyStretch", -hl + r, -st, -hl + r, st, t, T.LeftPenaltyStretch)
        _line(s, "RightPenaltyStretch", hl - r, -st, hl - r, st, t, T.RightPenaltyStretch)
        _arc(s, "LeftFieldLeftPenaltyArc", -hl, st, r, 0, math.pi / 2, t)
        _arc(s, "LeftFieldRightPenaltyArc", -hl, -st, r, 1.5 * math.pi, 2 * math.pi, t)
        _arc(s, "RightFieldLeftPenaltyArc", hl, -st, r, math.pi, 1.5 * math.pi, t)
        _arc(s, "RightFieldRightPenaltyArc", hl, st, r, math.pi / 2, math.pi, t)
    two = g.models.straight_two_phase
    two.acc_slide, two.acc_roll, two.k_switch = -ball.acc_slide, -ball.acc_roll, ball.k_switch
    cal = g.calib.add(camera_id=0, focal_length=500.0, principal_point_x=390.0, principal_point_y=290.0,
                      distortion=0.0, q0=0.0, q1=1.0, q2=0.0, q3=0.0, tx=0.0, ty=0.0, tz=4000.0)
    cal.derived_camera_world_tx, cal.derived_camera_world_ty, cal.derived_camera_world_tz = 0.0, 0.0, 4000.0
    return g


def geometry_to_field(geom, fallback: Field | None = None) -> Field:
    """The ``Field`` a geometry packet describes: a packaged preset if one matches to 1 mm, else a
    rectangle-defence field built from the packet (``fallback`` supplies what the packet lacks)."""
    s = geom.field
    dims = (s.field_length, s.field_width, s.goal_width, s.goal_depth)
    if not all(isinstance(v, int) and 0 < v <= MAX_COORD * 2 * MM for v in dims) or s.goal_width >= s.field_width:
        raise InputError(f"geometry packet has impossible field sizes {dims} mm")
    for name in field_names():
        f = load_field(name)
        if all(abs(a - b * MM) <= 1 for a, b in zip(dims, (f.length, f.width, f.goal_width, f.goal_depth))):
            return f
    base = fallback
    depth = s.penalty_area_depth / MM if s.HasField("penalty_area_depth") and s.penalty_area_depth > 0 else None
    width = s.penalty_area_width / MM if s.HasField("penalty_area_width") and s.penalty_area_width > 0 else None
    if depth is None or width is None:
        if base is not None and base.defense_shape == "rectangle":
            depth, width = depth or base.defense_depth, width or base.defense_width
        else:  # Division A's proportions (1.8 m deep, 3.6 m wide on a 12 m field)
            depth, width = depth or s.field_length / MM * 0.15, width or s.field_length / MM * 0.3
    radius = s.center_circle_radius / MM if s.HasField("center_circle_radius") and s.center_circle_radius > 0 else 0.5
    return Field(name="vision", source="geometry packet", length=s.field_length / MM, width=s.field_width / MM,
                 boundary=max(s.boundary_width, 0) / MM, goal_width=s.goal_width / MM, goal_depth=s.goal_depth / MM,
                 goal_wall_thickness=0.02, defense_shape="rectangle", center_circle_radius=radius,
                 defense_depth=depth, defense_width=width)


def geometry_to_ball(geom, base: TwoPhaseBall) -> TwoPhaseBall:
    """``base`` with the packet's two-phase ball model and ball radius (where present and sane)."""
    out = base
    if geom.HasField("models") and geom.models.HasField("straight_two_phase"):
        m = geom.models.straight_two_phase
        slide, roll, k = abs(m.acc_slide), abs(m.acc_roll), m.k_switch
        if all_finite(slide, roll, k) and 0 < roll < slide < 100 and 0 < k < 1:
            out = replace(out, acc_slide=slide, acc_roll=roll, k_switch=k)
    r = geom.field.ball_radius / MM if geom.field.HasField("ball_radius") else None
    if r is not None and math.isfinite(r) and 0.01 < r < 0.05:
        out = replace(out, radius=r)
    return out


# -- robot commands: the AI sending ---------------------------------------------------------

def commands_to_robot_control(commands: Iterable[RobotCommand], dribbler_full_rpm: float = DRIBBLER_FULL_RPM):
    """Our commands (robot-local, SI) as an ssl-simulation-protocol ``RobotControl``.

    Both kick modes arm the kicker: in the simulation protocol a set ``kick_speed`` fires when
    the ball is at the kicker (there is no separate "kick now").
    """
    rc = robot_pb.RobotControl()
    for c in commands:
        cmd = rc.robot_commands.add(id=c.robot_id)
        v = cmd.move_command.local_velocity
        v.forward, v.left, v.angular = c.forward, c.left, c.angular
        if c.kick_mode is not KickMode.NONE and c.kick_speed > 0:
            cmd.kick_speed, cmd.kick_angle = c.kick_speed, 0.0
        cmd.dribbler_speed = max(0.0, c.dribbler) * dribbler_full_rpm
    return rc


def commands_to_grsim(commands: Iterable[RobotCommand], team: str, timestamp: float = 0.0):
    """Our commands as grSim's legacy ``grSim_Packet`` (grSim kicks now if the ball is at the kicker)."""
    pkt = grsim_pb.grSim_Packet()
    pkt.commands.timestamp = timestamp
    pkt.commands.isteamyellow = team == "yellow"
    for c in commands:
        kick = c.kick_speed if (c.kick_mode is not KickMode.NONE) else 0.0
        pkt.commands.robot_commands.add(id=c.robot_id, kickspeedx=kick, kickspeedz=0.0, veltangent=c.forward,
                                        velnormal=c.left, velangular=c.angular, spinner=c.dribbler > 0,
                                        wheelsspeed=False)
    return pkt


# -- robot commands: the simulator receiving ------------------------------------------------

@dataclass(frozen=True, slots=True)
class IncomingCommand:
    """One robot's command as received, before the simulator resolves global velocities."""

    robot_id: int
    frame: str  #: "local" (forward, left) or "global" (vx, vy in the vision frame) or "none"
    a: float  #: [m/s] forward or vx
    b: float  #: [m/s] left or vy
    angular: float  #: [rad/s]
    kick_speed: float  #: [m/s] horizontal kick speed (0: no kick)
    dribbler: float  #: [1] 0..1

    def to_command(self, team: str, theta: float, kick_mode: KickMode = KickMode.ON_CONTACT) -> RobotCommand:
        """The sslcombo command for a robot heading ``theta`` [rad] (global velocities rotated)."""
        if self.frame == "global":
            c, s = math.cos(theta), math.sin(theta)
            fwd, left = c * self.a + s * self.b, -s * self.a + c * self.b
        else:
            fwd, left = self.a, self.b
        kick = self.kick_speed > 0
        return RobotCommand(team=team, robot_id=self.robot_id, forward=fwd, left=left, angular=self.angular,
                            kick_speed=self.kick_speed if kick else 0.0,
                            kick_mode=kick_mode if kick else KickMode.NONE, dribbler=self.dribbler)


def _sane_motion(a: float, b: float, w: float) -> bool:
    return all_finite(a, b, w) and math.hypot(a, b) <= MAX_SPEED and abs(w) <= MAX_ANGULAR


def robot_control_to_incoming(rc, dribbler_full_rpm: float = DRIBBLER_FULL_RPM
                              ) -> tuple[list[IncomingCommand], list[tuple[str, str]]]:
    """The commands of a ``RobotControl``; and (reason, detail) for each dropped one.

    Wheel velocities are not supported (reason "unsupported"); a chip (kick_angle > 0) is
    executed as a flat kick with the horizontal part of the speed, with an "unsupported" note.
    """
    out: list[IncomingCommand] = []
    drops: list[tuple[str, str]] = []
    for c in _distinct_known_ids(rc.robot_commands, drops):
        frame, a, b, w = "none", 0.0, 0.0, 0.0
        if c.HasField("move_command"):
            which = c.move_command.WhichOneof("command")
            if which == "local_velocity":
                v = c.move_command.local_velocity
                frame, a, b, w = "local", v.forward, v.left, v.angular
            elif which == "global_velocity":
                v = c.move_command.global_velocity
                frame, a, b, w = "global", v.vel_x, v.vel_y, v.vel_angular
            elif which == "wheel_velocity":
                drops.append(("unsupported", f"robot {c.id}: wheel velocities"))
                continue
        kick = c.kick_speed if c.HasField("kick_speed") else 0.0
        angle = c.kick_angle if c.HasField("kick_angle") else 0.0
        rpm = c.dribbler_speed if c.HasField("dribbler_speed") else 0.0
        if not (_sane_motion(a, b, w) and all_finite(kick, angle, rpm) and 0 <= kick <= MAX_KICK
                and abs(angle) <= 90 and abs(rpm) <= MAX_RPM):
            drops.append(("bad_value", f"robot {c.id}"))
            continue
        if kick > 0 and angle != 0:
            drops.append(("unsupported", f"robot {c.id}: chip kick ({angle:g} deg) done as a flat kick"))
            kick = kick * math.cos(math.radians(angle))
        dribbler = min(abs(rpm) / dribbler_full_rpm, 1.0) if dribbler_full_rpm > 0 else 0.0
        out.append(IncomingCommand(int(c.id), frame, float(a), float(b), float(w), float(kick), dribbler))
    return out, drops


def _distinct_known_ids(commands, drops: list[tuple[str, str]]):
    """The robot commands (items with an ``id``) whose id is known and not seen before, at most
    MAX_ITEMS of them; each one left out is recorded in ``drops`` as (reason, detail)."""
    seen: set[int] = set()
    for i, c in enumerate(commands):
        if i >= MAX_ITEMS:
            drops.append(("too_many", f"{len(commands)} commands"))
            return
        if c.id > MAX_ROBOT_ID:
            drops.append(("unknown_robot", f"id {c.id}"))
            continue
        if c.id in seen:
            drops.append(("duplicate_robot", f"id {c.id}"))
            continue
        seen.add(c.id)
        yield c


def grsim_to_incoming(cmds) -> tuple[str, list[IncomingCommand], list[tuple[str, str]]]:
    """Team and commands of a ``grSim_Commands``; and (reason, detail) for each dropped one."""
    team = "yellow" if cmds.isteamyellow else "blue"
    out: list[IncomingCommand] = []
    drops: list[tuple[str, str]] = []
    for c in _distinct_known_ids(cmds.robot_commands, drops):
        if c.wheelsspeed:
            drops.append(("unsupported", f"robot {c.id}: wheel speeds"))
            continue
        if not (_sane_motion(c.veltangent, c.velnormal, c.velangular) and all_finite(c.kickspeedx, c.kickspeedz)
                and 0 <= c.kickspeedx <= MAX_KICK and 0 <= c.kickspeedz <= MAX_KICK):
            drops.append(("bad_value", f"robot {c.id}"))
            continue
        if c.kickspeedz > 0:
            drops.append(("unsupported", f"robot {c.id}: chip kick done as a flat kick"))
        out.append(IncomingCommand(int(c.id), "local", float(c.veltangent), float(c.velnormal), float(c.velangular),
                                   float(c.kickspeedx), 1.0 if c.spinner else 0.0))
    return team, out, drops


# -- teleports ------------------------------------------------------------------------------

@dataclass(frozen=True, slots=True)
class Teleport:
    """Put the ball or a robot somewhere (vision frame, SI). ``None``: keep the current value."""

    target: str  #: "ball" or "robot"
    team: str | None = None
    robot_id: int | None = None
    x: float | None = None  #: [m]
    y: float | None = None  #: [m]
    theta: float | None = None  #: [rad]
    vx: float = 0.0  #: [m/s]
    vy: float = 0.0  #: [m/s]
    present: bool | None = None  #: robots: add (True) or remove (False)


def _opt(msg, name):
    return float(getattr(msg, name)) if msg.HasField(name) else None


def _teleport_ok(t: Teleport) -> bool:
    nums = [v for v in (t.x, t.y, t.theta) if v is not None] + [t.vx, t.vy]
    if not all_finite(*nums):
        return False
    if any(v is not None and abs(v) > MAX_COORD for v in (t.x, t.y)):
        return False
    return math.hypot(t.vx, t.vy) <= MAX_SPEED and (t.theta is None or abs(t.theta) <= MAX_ANGLE)


def simulator_control_to_teleports(ctrl) -> tuple[list[Teleport], list[tuple[str, str]]]:
    """Teleports of a ``SimulatorControl``; and (reason, detail) for each dropped one."""
    out, drops = [], []
    if ctrl.HasField("teleport_ball"):
        b = ctrl.teleport_ball
        t = Teleport("ball", x=_opt(b, "x"), y=_opt(b, "y"), vx=float(b.vx), vy=float(b.vy))
        if b.by_force or (b.HasField("z") and b.z != 0) or (b.HasField("vz") and b.vz != 0):
            drops.append(("unsupported", "ball teleport by force or in 3D: done as a flat teleport"))
        if _teleport_ok(t):
            out.append(t)
        else:
            drops.append(("bad_value", "ball teleport"))
    seen = set()
    for i, r in enumerate(ctrl.teleport_robot):
        if i >= MAX_ITEMS:
            drops.append(("too_many", "robot teleports"))
            break
        team = {gc_common.BLUE: "blue", gc_common.YELLOW: "yellow"}.get(r.id.team)
        if team is None or not r.id.HasField("id") or r.id.id > MAX_ROBOT_ID:
            drops.append(("unknown_robot", f"teleport of {r.id}".replace("\n", " ")))
            continue
        if (team, r.id.id) in seen:
            drops.append(("duplicate_robot", f"teleport of {team} {r.id.id}"))
            continue
        seen.add((team, r.id.id))
        t = Teleport("robot", team, int(r.id.id), _opt(r, "x"), _opt(r, "y"), _opt(r, "orientation"),
                     float(r.v_x), float(r.v_y), bool(r.present) if r.HasField("present") else None)
        if _teleport_ok(t):
            out.append(t)
        else:
            drops.append(("bad_value", f"teleport of {team} {r.id.id}"))
    return out, drops


def grsim_replacement_to_teleports(rep) -> tuple[list[Teleport], list[tuple[str, str]]]:
    """Teleports of a ``grSim_Replacement`` (robot ``dir`` is in degrees there)."""
    out, drops = [], []
    if rep.HasField("ball"):
        b = rep.ball
        t = Teleport("ball", x=_opt(b, "x"), y=_opt(b, "y"), vx=float(b.vx), vy=float(b.vy))
        (out.append(t) if _teleport_ok(t) else drops.append(("bad_value", "ball replacement")))
    for i, r in enumerate(rep.robots):
        if i >= MAX_ITEMS:
            drops.append(("too_many", "robot replacements"))
            break
        if r.id > MAX_ROBOT_ID:
            drops.append(("unknown_robot", f"replacement of id {r.id}"))
            continue
        team = "yellow" if r.yellowteam else "blue"
        theta = math.radians(r.dir) if math.isfinite(r.dir) else math.nan
        t = Teleport("robot", team, int(r.id), float(r.x), float(r.y), theta,
                     present=bool(r.turnon) if r.HasField("turnon") else None)
        (out.append(t) if _teleport_ok(t) else drops.append(("bad_value", f"replacement of {team} {r.id}")))
    return out, drops


def teleports_to_simulator_command(teleports: Sequence[Teleport]):
    """Teleports (vision frame, SI) as a ``SimulatorCommand`` for port 10300."""
    cmd = control_pb.SimulatorCommand()
    for t in teleports:
        if t.target == "ball":
            b = cmd.control.teleport_ball
            if t.x is not None:
                b.x = t.x
            if t.y is not None:
                b.y = t.y
            b.vx, b.vy = t.vx, t.vy
        else:
            r = cmd.control.teleport_robot.add()
            r.id.id = t.robot_id
            r.id.team = gc_common.BLUE if t.team == "blue" else gc_common.YELLOW
            for name, v in (("x", t.x), ("y", t.y), ("orientation", t.theta)):
                if v is not None:
                    setattr(r, name, v)
            r.v_x, r.v_y = t.vx, t.vy
            if t.present is not None:
                r.present = t.present
    return cmd


def teleports_to_grsim(teleports: Sequence[Teleport]):
    """Teleports (vision frame, SI) as a ``grSim_Packet`` with a ``replacement`` (robot ``dir`` in
    degrees; grSim's robot replacement has no velocity and needs every coordinate)."""
    pkt = grsim_pb.grSim_Packet()
    rep = pkt.replacement
    for t in teleports:
        if t.target == "ball":
            if t.x is None or t.y is None:
                raise InputError("a grSim ball replacement needs both x and y")
            rep.ball.x, rep.ball.y, rep.ball.vx, rep.ball.vy = t.x, t.y, t.vx, t.vy
        else:
            if t.x is None or t.y is None or t.theta is None:
                raise InputError(f"a grSim replacement of {t.team} {t.robot_id} needs x, y and theta")
            if t.vx or t.vy:
                raise InputError(f"grSim cannot give a replaced robot a velocity ({t.team} {t.robot_id}: "
                                 f"({t.vx:g}, {t.vy:g}) m/s); expected 0")
            rep.robots.add(x=t.x, y=t.y, dir=math.degrees(t.theta), id=t.robot_id, yellowteam=t.team == "yellow",
                           turnon=True if t.present is None else t.present)
    return pkt
