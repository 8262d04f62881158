"""Datagram decoding: garbage, truncation, oversize and wrong message types are dropped and counted."""

import pytest

from sslcombo.errors import InputError
from sslcombo.frames import BallDetection, VisionFrame
from sslcombo.protocol import convert
from sslcombo.protocol.packets import MAX_PACKET, DropCounter, parse
from sslcombo.protocol.proto import ssl_gc_referee_message_pb2 as ref_pb
from sslcombo.protocol.proto import ssl_simulation_control_pb2 as ctl_pb
from sslcombo.protocol.proto import ssl_simulation_robot_control_pb2 as rc_pb
from sslcombo.protocol.proto import ssl_vision_wrapper_pb2 as wrap_pb
from sslcombo.protocol.proto import ssl_vision_wrapper_tracked_pb2 as tracked_pb


def vision_bytes():
    w = wrap_pb.SSL_WrapperPacket()
    w.detection.CopyFrom(convert.frame_to_detection(VisionFrame(1, 0.5, 0.5, 0, (BallDetection(0.1, 0.2),), (), ())))
    return w.SerializeToString()


def referee_bytes():
    r = ref_pb.Referee(packet_timestamp=1, stage=ref_pb.Referee.NORMAL_FIRST_HALF, command=ref_pb.Referee.HALT,
                       command_counter=1, command_timestamp=1)
    for t in (r.yellow, r.blue):
        t.name, t.score, t.red_cards, t.yellow_cards, t.timeouts, t.timeout_time, t.goalkeeper = "x", 0, 0, 0, 4, 300, 0
    return r.SerializeToString()


def robot_control_bytes():
    rc = rc_pb.RobotControl()
    v = rc.robot_commands.add(id=3, kick_speed=2).move_command.local_velocity
    v.forward, v.left, v.angular = 1, 0, 0
    return rc.SerializeToString()


def test_good_packet_parses():
    c = DropCounter("t")
    assert parse(wrap_pb.SSL_WrapperPacket, vision_bytes(), c).detection.balls[0].x == pytest.approx(100)
    assert c.total_dropped == 0


@pytest.mark.parametrize("data,reason", [(b"", "empty"), (b"\x00" * (MAX_PACKET + 1), "oversized"),
                                         (b"\xff\xff\xff\xff", "garbage")])
def test_broken_datagrams(data, reason):
    c = DropCounter("t")
    assert parse(wrap_pb.SSL_WrapperPacket, data, c) is None
    assert c.dropped[reason] == 1


def test_every_truncation_of_a_vision_packet_is_dropped_or_sound():
    data = vision_bytes()
    c = DropCounter("t")
    for n in range(1, len(data)):
        msg = parse(wrap_pb.SSL_WrapperPacket, data[:n], c)
        assert msg is None or msg.IsInitialized()
    assert c.total_dropped >= len(data) // 2


@pytest.mark.parametrize("cls,data", [
    (wrap_pb.SSL_WrapperPacket, robot_control_bytes()),
    (wrap_pb.SSL_WrapperPacket, referee_bytes()),
    (ref_pb.Referee, vision_bytes()),
    (rc_pb.RobotControl, vision_bytes()),
    (ctl_pb.SimulatorCommand, vision_bytes()),
    (wrap_pb.SSL_WrapperPacket, tracked_pb.TrackerWrapperPacket(uuid="abc").SerializeToString()),
])
def test_wrong_message_type_on_a_port_is_dropped(cls, data):
    c = DropCounter("t")
    assert parse(cls, data, c) is None
    assert c.total_dropped == 1 and set(c.dropped) <= {"wrong_type", "missing_required", "garbage"}


def test_status_line_names_reasons():
    c = DropCounter("vision")
    c.accept("detection", 3)
    c.drop("garbage")
    c.drop("garbage")
    assert c.line() == "vision: ok detection 3; dropped garbage 2"
    with pytest.raises(InputError, match="drop reason"):
        c.drop("no-such-reason")
