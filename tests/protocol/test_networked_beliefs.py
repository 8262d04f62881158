"""``sslcombo ai`` believes what the embedded runner believes: the robot response model and a
calibration in its world model and AI; the geometry packet's ball model also with a field preset."""

import math

import pytest

from sslcombo.calibration import save_calibration
from sslcombo.calibration.model import (BallFit, Calibration, KickerFit, Measured, ModelScore, RedirectFit,
                                        ResponseFit, VisionFit)
from sslcombo.geometry.field import load_field
from sslcombo.kick_model import RedirectModel
from sslcombo.protocol import convert
from sslcombo.protocol.ports import Endpoint, SimulatorPorts
from sslcombo.protocol.proto import ssl_vision_wrapper_pb2 as wrapper_pb
from sslcombo.protocol.team_process import AiConfig, TeamProcess, team_ai_factory, team_beliefs
from sslcombo.protocol.transport import UdpSender
from sslcombo.scenario import load_scenario
from sslcombo.world.ball_model import TwoPhaseBall, load_ball
from sslcombo.world.response import RobotResponse

LO = "127.0.0.1"
PACKET_BALL = TwoPhaseBall(name="packet", acc_slide=4.4, acc_roll=0.52, k_switch=0.61)


def calibration(ids=(0, 1, 2)) -> Calibration:
    measured = Measured("mujoco", "varied", 3, "f180-2006", "cmrd2006", "2026-01-01T00:00:00+00:00", "0.1.0", 5,
                        300.0, 1800.0, 6.1, 130.0, True)
    ball = BallFit(TwoPhaseBall(name="calibrated", acc_slide=3.9, acc_roll=0.41, k_switch=0.66), 12, 1.4, 4.1, 0.9,
                   0.002, 0.0015, False)
    redirect = RedirectFit(RedirectModel(-0.3, 1.2, 0.96, settled=True), "settled",
                           RedirectModel(0.2, 0.7, spin_kept=0.9), 0.45, 0.8, 30, 5, 4, 10.0, 70.0, 18.0, 115.0, 0.9,
                           2.5, 0.25, 14.0, (ModelScore("settled", 1.8, 3.0, 4.0, 0.04),))
    return Calibration(measured, VisionFit(60.0, 0.035, 0.1, 0.05, 0.0014, 0.0013), ball,
                       tuple(KickerFit("blue", i, 0.8 + 0.1 * i, 0.05, 0.08, 4) for i in ids), redirect,
                       tuple(ResponseFit("blue", i, 0.02 + 0.01 * i, 0.035, 0.05 + 0.01 * i, 0.9, 0.003, 8)
                             for i in ids))


def process(beliefs=None, field_name="f180-2006", scenario=None):
    cfg = AiConfig(team="blue", vision=Endpoint(LO, 0), field_name=field_name, simulator=SimulatorPorts(LO, 9, 9, 9, 9),
                   status_every=0, warm_up=False, geometry_wait=2.0)
    return TeamProcess(cfg, team_ai_factory("blue", scenario=scenario), beliefs)


def send_geometry(proc, fld, ball):
    sender = UdpSender()
    try:
        pkt = wrapper_pb.SSL_WrapperPacket(geometry=convert.field_to_geometry(fld, ball))
        sender.send(pkt.SerializeToString(), Endpoint(LO, proc.vision_port))
    finally:
        sender.close()


def test_the_calibration_is_in_the_networked_world_model_and_ai(tmp_path):
    from sslcombo.calibration.file import load_calibration
    from sslcombo.runner.episode import build

    s = load_scenario("experiment-3")
    cal = load_calibration(save_calibration(calibration(), tmp_path / "cal.toml"))  # as --calibration FILE loads it
    proc = process(team_beliefs("blue", scenario=s, calibration=cal, dt=1 / 60), scenario=s)
    try:
        send_geometry(proc, s.field, PACKET_BALL)
        proc.wait_geometry()
        proc.setup()
        wm, ai = proc.world, proc.brain
        assert wm.ball_model == cal.ball.model, "a measured ball is kept over the geometry packet's"
        assert set(wm.response) == {0, 1, 2}
        r2 = wm.response[2]
        assert (r2.command_delay, r2.time_constant, r2.period) == (pytest.approx(0.04), pytest.approx(0.07), 1 / 60)
        assert ai.actuation.robots[1].kick_gain == pytest.approx(0.9) and ai.actuation.robots[1].drive_gain == 0.9
        assert ai.ctx.skill.redirect.spin_kept == 0.9  # the spin law (the scenario's redirect_aim)
    finally:
        proc.close()
    # the embedded runner builds the same beliefs from the same calibration (at its own period)
    emb = build(s.with_(calibration=str(tmp_path / "cal.toml")), 1)
    assert emb.blue_wm.ball_model == wm.ball_model
    assert {i: r.command_delay for i, r in emb.blue_wm.response.items()} == \
        {i: r.command_delay for i, r in wm.response.items()}
    assert emb.team.actuation.robots == ai.actuation.robots
    assert emb.team.ctx.skill.redirect == ai.ctx.skill.redirect


def test_without_a_calibration_the_world_model_has_the_nominal_response():
    s = load_scenario("experiment-3")
    proc = process(team_beliefs("blue", scenario=s, dt=1 / 60), scenario=s)
    try:
        proc.setup()
        r = proc.world.response
        assert isinstance(r, RobotResponse) and r.time_constant > 0 and r.command_delay > 0 and r.period == 1 / 60
        assert proc.brain.actuation is None
    finally:
        proc.close()


def test_a_calibration_without_our_robots_is_refused():
    from sslcombo.errors import ConfigError

    with pytest.raises(ConfigError, match="no yellow robots"):
        team_beliefs("yellow", calibration=calibration())


def test_the_geometry_ball_model_is_taken_with_a_field_preset():
    proc = process(field_name="f180-2006")
    try:
        assert proc.ball == load_ball()
        send_geometry(proc, load_field("f180-2006"), PACKET_BALL)
        proc.wait_geometry()
        proc.setup()
        assert proc.input.geometry is not None
        got = proc.world.ball_model
        assert (got.acc_slide, got.acc_roll, got.k_switch) == pytest.approx((4.4, 0.52, 0.61))
        assert proc.brain.ctx.skill.ball == got
        assert proc.field.name == "f180-2006"
    finally:
        proc.close()


def test_a_geometry_packet_after_setup_rebuilds_the_world_model():
    from sslcombo.frames import BallDetection, VisionFrame

    proc = process(field_name="f180-2006")
    try:
        proc.setup()  # no geometry yet: the preset and the nominal ball
        first = proc.world
        assert first.ball_model == load_ball()
        send_geometry(proc, load_field("div-b"), PACKET_BALL)
        proc.wait_geometry()
        proc.tick([VisionFrame(0, 1.0, 1.0, 0, (BallDetection(0.0, 0.0),), (), ())])
        assert proc.world is not first
        assert proc.field.name == "div-b", "the packet's field is played on, the preset was a fallback"
        assert proc.world.ball_model.acc_roll == pytest.approx(0.52)
        assert math.isfinite(proc.world_time)
    finally:
        proc.close()


def test_sslcombo_ai_refuses_a_bad_calibration_file_clearly(tmp_path):
    from click.testing import CliRunner

    from sslcombo.protocol.cli import ai

    args = ["--no-referee", "--vision", f"{LO}:0", "--start-timeout", "0.1", "--status-every", "0"]
    missing = CliRunner().invoke(ai, args + ["--calibration", str(tmp_path / "none.toml")])
    assert missing.exit_code == 1 and "none.toml does not exist" in missing.output
    path = save_calibration(calibration(), tmp_path / "cal.toml")
    other_team = CliRunner().invoke(ai, args + ["--team", "yellow", "--calibration", str(path)])
    assert other_team.exit_code == 1 and "no yellow robots" in other_team.output
