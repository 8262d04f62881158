"""Figures of the protocol path: cost of the network round trip against the embedded simulator.

    python -m sslcombo.protocol.bench [--steps 600]

Prints, measured in the same run: embedded simulator steps per second (the baseline), the same
simulation stepped by ``SimServer`` in lockstep with a ``TeamProcess`` over UDP on loopback (a
trivial AI, so what is measured is the protocol path), and vision packets encoded and decoded
per second. Timings are noisy on a shared machine; the ratios are what to compare.
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from ..frames import RobotCommand
from ..sim import SimConfig, Simulator, robot_specs
from . import convert, inbound
from .packets import DropCounter
from .ports import LOOPBACK, Endpoint, SimulatorPorts
from .proto import ssl_vision_wrapper_pb2 as wrapper_pb
from .server import ServerConfig, SimServer
from .team_process import AiConfig, TeamProcess


class _Still:
    """A trivial AI: every robot of ours stands still."""

    def __init__(self, team):
        self.team = team

    def tick(self, world):
        class Out:
            commands = [RobotCommand(self.team, r.robot_id) for r in world.ours]
            play, roles = "still", {}

        return Out()


def _sim() -> Simulator:
    sim = Simulator(SimConfig.from_names("div-b", "realistic"), robot_specs("modern", blue=3, yellow=2),
                    np.random.default_rng(0))
    sim.arrange({("blue", 0): (-1.0, 0.0, 0.0), ("blue", 1): (0.0, 1.0, 0.0), ("blue", 2): (1.0, -1.0, 0.0),
                 ("yellow", 0): (2.0, 0.0, math.pi), ("yellow", 1): (3.5, 0.0, math.pi)}, ball=(-0.88, 0.0))
    return sim


def embedded(steps: int) -> float:
    sim = _sim()
    t = time.perf_counter()
    for _ in range(steps):
        sim.step([RobotCommand("blue", i) for i in range(3)])
    return steps / (time.perf_counter() - t)


def over_udp(steps: int) -> tuple[float, int]:
    sim = _sim()
    server = SimServer(sim, ServerConfig(ports=SimulatorPorts(LOOPBACK, 0, 0, 0, 0), vision_targets=(),
                                         speed=math.inf, status_every=0))
    cfg = AiConfig(team="blue", vision=Endpoint(LOOPBACK, 0), field_name="div-b", status_every=0, warm_up=False,
                   simulator=SimulatorPorts(LOOPBACK, 0, server.port("blue"), server.port("yellow"), 0))
    proc = TeamProcess(cfg, lambda f, b: _Still("blue"))
    server.vision_targets.append(Endpoint(LOOPBACK, proc.vision_port))
    try:
        t = time.perf_counter()
        for _ in range(steps):
            published = server.published
            server.step()
            if server.published > published:
                frames = proc.input.poll(1.0)
                if frames:
                    proc.tick(frames)
                server.poll(1.0)
        rate = steps / (time.perf_counter() - t)
        return rate, proc.ticks
    finally:
        proc.close()
        server.close()


def codec(n: int) -> tuple[float, float, int]:
    """(packets encoded per s, packets decoded per s, bytes per packet) of a 11-vs-11 detection frame."""
    from ..frames import BallDetection, RobotDetection, VisionFrame

    frame = VisionFrame(1, 1.0, 1.0, 0, (BallDetection(0.1, 0.2),),
                        tuple(RobotDetection(i, 0.3 * i, 0.1, 0.2) for i in range(11)),
                        tuple(RobotDetection(i, -0.3 * i, 0.1, 0.2) for i in range(11)))
    t = time.perf_counter()
    for _ in range(n):
        w = wrapper_pb.SSL_WrapperPacket()
        w.detection.CopyFrom(convert.frame_to_detection(frame))
        data = w.SerializeToString()
    enc = n / (time.perf_counter() - t)
    counter = DropCounter("bench")
    side = convert.Side("blue")
    t = time.perf_counter()
    for _ in range(n):
        inbound.read_vision(data, side, counter)
    dec = n / (time.perf_counter() - t)
    return enc, dec, len(data)


def main(argv=None) -> None:
    p = argparse.ArgumentParser(prog="python -m sslcombo.protocol.bench", description=__doc__.splitlines()[0])
    p.add_argument("--steps", type=int, default=600, help="control steps (10 ms each) per measurement")
    a = p.parse_args(argv)
    embedded(20)  # warm up (imports, first compile)
    base = embedded(a.steps)
    net, ticks = over_udp(a.steps)
    enc, dec, size = codec(2000)
    print(f"embedded simulator:          {base:8.0f} steps/s  (baseline)")
    print(f"lockstep over UDP, trivial AI: {net:6.0f} steps/s  ratio {net / base:.2f} of the baseline "
          f"({ticks} AI ticks for {a.steps} steps)")
    print(f"vision packet, 1 ball + 22 robots, {size} bytes: encode {enc:.0f}/s, decode+check {dec:.0f}/s "
          f"(one packet per 1/60 s needs 60/s)")


if __name__ == "__main__":
    main()
