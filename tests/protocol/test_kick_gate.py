"""At most one kick command per robot per vision frame on the wire (grSim kicks on every packet
that arrives while the ball touches the kicker): real UDP on 127.0.0.1, real protobuf."""

from dataclasses import dataclass, field

import pytest

from sslcombo.frames import BallDetection, KickMode, RobotCommand, RobotDetection, VisionFrame
from sslcombo.protocol import convert
from sslcombo.protocol.ports import Endpoint, SimulatorPorts
from sslcombo.protocol.proto import grSim_Packet_pb2 as grsim_pb
from sslcombo.protocol.proto import ssl_simulation_robot_control_pb2 as robot_pb
from sslcombo.protocol.proto import ssl_vision_wrapper_pb2 as wrapper_pb
from sslcombo.protocol.team_io import KickGate
from sslcombo.protocol.team_process import AiConfig, TeamProcess
from sslcombo.protocol.transport import UdpReceiver, UdpSender, wait_readable

LO = "127.0.0.1"


@dataclass
class Out:
    commands: list
    play: str = "kick"
    roles: dict = field(default_factory=dict)


class AlwaysKick:
    """Robots 0 and 1 ask for a kick on every tick (as a skill does while it closes on the ball)."""

    def tick(self, world):
        return Out([RobotCommand("blue", i, forward=0.2, kick_speed=3.0, kick_mode=KickMode.ON_CONTACT) for i in (0, 1)])


def packet(frame_number, t, camera):
    f = VisionFrame(frame_number, t, t, camera, (BallDetection(0.1, 0.0),),
                    (RobotDetection(0, 0.0, 0.0, 0.0), RobotDetection(1, 0.5, 0.5, 0.0)), ())
    return wrapper_pb.SSL_WrapperPacket(detection=convert.frame_to_detection(f)).SerializeToString()


def kicks_on_the_wire(protocol):
    """Per vision packet sent (two cameras per frame, one tick each): the robots the command packet kicks."""
    sim = UdpReceiver(Endpoint(LO, 0))  # the simulator's command port
    ports = SimulatorPorts(LO, 0, sim.port, 0, sim.port)
    cfg = AiConfig(team="blue", protocol=protocol, vision=Endpoint(LO, 0), field_name="div-b", simulator=ports,
                   status_every=0, warm_up=False, geometry_wait=0.0)
    proc = TeamProcess(cfg, lambda fld, beliefs: AlwaysKick())
    vision = UdpSender()
    sent = []
    try:
        proc.setup()
        for n, t in enumerate((0.0, 0.0, 1 / 60, 1 / 60, 2 / 60)):  # cameras 0 and 1 share a frame's capture time
            vision.send(packet(n // 2, t, n % 2), Endpoint(LO, proc.vision_port))
            frames = proc.input.poll(2.0)
            assert len(frames) == 1, "one camera packet per tick"
            proc.tick(frames)
            assert wait_readable([sim], 2.0), "the command packet must arrive"
            (data, _), = sim.drain()
            if protocol == "grsim":
                msg = grsim_pb.grSim_Packet.FromString(data)
                sent.append({c.id for c in msg.commands.robot_commands if c.kickspeedx > 0})
                assert all(c.veltangent == pytest.approx(0.2) for c in msg.commands.robot_commands)
            else:
                msg = robot_pb.RobotControl.FromString(data)
                sent.append({c.id for c in msg.robot_commands if c.kick_speed > 0})
                assert all(c.move_command.local_velocity.forward == pytest.approx(0.2) for c in msg.robot_commands)
    finally:
        proc.close()
        vision.close()
        sim.close()
    return sent, proc.kicks.stripped


@pytest.mark.parametrize("protocol", ["grsim", "simulation"])
def test_one_kick_command_per_robot_per_vision_frame(protocol):
    sent, held = kicks_on_the_wire(protocol)
    # frame 0: camera 0 kicks, camera 1 does not; frame 1 likewise; frame 2 kicks again
    assert sent == [{0, 1}, set(), {0, 1}, set(), {0, 1}]
    assert held == 4


def test_the_gate_keeps_motion_and_other_robots():
    gate = KickGate()
    kick = RobotCommand("blue", 3, forward=1.0, kick_speed=2.0, kick_mode=KickMode.IMMEDIATE)
    still = RobotCommand("blue", 4, left=0.5)
    assert gate.filter([kick, still], 0.5) == [kick, still]
    again = gate.filter([kick, still], 0.5)
    assert again[0].kick_mode is KickMode.NONE and again[0].kick_speed == 0.0 and again[0].forward == 1.0
    assert again[1] == still
    assert gate.filter([kick], 0.4)[0].kick_mode is KickMode.NONE  # an older frame (reordered) kicks no more
    assert gate.filter([kick], 0.6) == [kick]
