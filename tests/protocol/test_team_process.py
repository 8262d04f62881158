"""The AI's network path: SimServer -> vision -> TeamProcess (world model, a simple brain) -> commands."""

import math
from dataclasses import dataclass, field

import numpy as np
import pytest

from sslcombo.frames import RobotCommand
from sslcombo.protocol.ports import Endpoint, SimulatorPorts
from sslcombo.protocol.server import ServerConfig, SimServer
from sslcombo.protocol.team_process import AiConfig, TeamProcess
from sslcombo.sim import SimConfig, Simulator, robot_specs

LO = "127.0.0.1"


@dataclass
class Out:
    commands: list
    play: str = "test"
    roles: dict = field(default_factory=dict)


class DriveForward:
    """Every robot of ours drives forward at 0.5 m/s; records the worlds it saw."""

    def __init__(self, team):
        self.team = team
        self.worlds = []

    def tick(self, world):
        self.worlds.append(world)
        return Out([RobotCommand(self.team, r.robot_id, forward=0.5) for r in world.ours],
                   roles={"A": 0})


def rig(team, protocol="simulation", n=1, adapt=None):
    sim = Simulator(SimConfig.from_names("div-b", "ideal"), robot_specs("modern", blue=n, yellow=n),
                    np.random.default_rng(1))
    sim.arrange({("blue", 0): (-1.0, 0.5, 0.0), ("yellow", 0): (1.0, -0.5, math.pi)})
    server = SimServer(sim, ServerConfig(ports=SimulatorPorts(LO, 0, 0, 0, 0), vision_targets=(), speed=math.inf,
                                         status_every=0))
    brains = []
    reports = []
    cfg = AiConfig(team=team, protocol=protocol, vision=Endpoint(LO, 0),
                   simulator=SimulatorPorts(LO, server.port("control"), server.port("blue"), server.port("yellow"),
                                            server.port("grsim")), status_every=0, warm_up=False)

    def factory(fld, ball):
        brains.append(DriveForward(team))
        return brains[-1]

    proc = TeamProcess(cfg, factory, on_report=reports.append, adapt=adapt)
    server.vision_targets.append(Endpoint(LO, proc.vision_port))
    return sim, server, proc, brains, reports


def run_lockstep(server, proc, steps):
    for _ in range(steps):
        published = server._published
        server.step()
        if server._published > published:
            frames = proc.input.poll(1.0)
            assert frames, "a published frame must arrive"
            proc.tick(frames)
            assert server.poll(1.0) >= 1, "the AI's command must arrive"


@pytest.mark.parametrize("protocol", ["simulation", "grsim"])
def test_blue_ai_drives_its_robot_through_the_network(protocol):
    sim, server, proc, brains, reports = rig("blue", protocol)
    try:
        server.publish_geometry()
        proc.wait_geometry()
        assert proc.input.geometry is not None
        run_lockstep(server, proc, 60)
        assert proc.field.name == "div-b"
        x = sim.truth().robots[("blue", 0)].pos[0]
        assert x > -1.0 + 0.1  # faced +x, drove forward
        w = brains[0].worlds[-1]
        assert w.our(0) is not None and w.our(0).pos[0] == pytest.approx(x, abs=0.05)
        assert reports == [{"t": pytest.approx(brains[0].worlds[0].time), "play": "test", "roles": {"A": 0}}]
        if protocol == "simulation":
            proc.output.read_replies()
            assert proc.output.counter.accepted["response"] >= 1
        assert server.counter.total_dropped == 0 and proc.input.counter.total_dropped == 0
    finally:
        proc.close()
        server.close()


def test_yellow_ai_sees_the_field_flipped():
    sim, server, proc, brains, reports = rig("yellow")
    try:
        run_lockstep(server, proc, 60)
        w = brains[0].worlds[-1]
        me = w.our(0)
        t = sim.truth().robots[("yellow", 0)]
        # yellow attacks -x in the simulator: its own frame is turned by half a turn
        assert me.pos == pytest.approx(-t.pos, abs=0.05)
        assert abs(math.remainder(me.theta - (t.theta + math.pi), 2 * math.pi)) < 0.05
        assert t.pos[0] < 1.0 - 0.1  # drove forward, i.e. towards -x of the simulator
        assert w.their(0).pos == pytest.approx(-sim.truth().robots[("blue", 0)].pos, abs=0.05)
    finally:
        proc.close()
        server.close()


def test_referee_halt_stops_our_robots():
    from sslcombo.protocol.inbound import RefereeView

    sim, server, proc, brains, reports = rig("blue")
    try:
        proc.input.referee = RefereeView("HALT", "NORMAL_FIRST_HALF", None, 0, 0, 0.0)
        run_lockstep(server, proc, 40)
        assert sim.truth().robots[("blue", 0)].pos[0] == pytest.approx(-1.0, abs=0.01)
        assert brains[0].worlds == []  # the AI was not asked
    finally:
        proc.close()
        server.close()


def test_an_adapting_ai_ends_its_episode_when_play_stops_and_is_rebuilt_when_it_resumes(tmp_path):
    """``sslcombo ai --adapt``: the referee stopping play ends the episode (the state is saved),
    resuming starts the next one on what was learnt (the AI is built again)."""
    from sslcombo.adapt import store
    from sslcombo.protocol.inbound import RefereeView
    from sslcombo.protocol.team_adapt import TeamAdaptation

    path = tmp_path / "adapt.json"
    learner = TeamAdaptation(str(path), "test-bed", (0,), 0.1, 6.5, 3.0)
    sim, server, proc, brains, reports = rig("blue", adapt=learner)
    try:
        run_lockstep(server, proc, 20)
        assert len(brains) == 1 and learner.episodes == 1 and not path.exists()
        proc.input.referee = RefereeView("STOP", "NORMAL_FIRST_HALF", None, 0, 0, 0.0)
        run_lockstep(server, proc, 10)
        assert path.exists() and list(store.load(path)) == ["test-bed"]  # the episode's end saved it
        proc.input.referee = RefereeView("NORMAL_START", "NORMAL_FIRST_HALF", None, 0, 0, 0.0)
        run_lockstep(server, proc, 10)
        assert len(brains) == 2 and learner.episodes == 2 and learner.loaded is None  # rebuilt, same memory
        assert proc.adapt.summary()["episodes"] == 2
    finally:
        proc.close()
        server.close()
