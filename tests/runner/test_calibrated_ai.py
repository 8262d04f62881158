"""An episode whose AI believes a calibration: its ball, redirect law, robot responses, kickers
and drives come from the file, the plant stays hidden, and the kicks it sends are compensated."""

import pytest

from sslcombo.calibration import save_calibration
from sslcombo.calibration.model import (BallFit, Calibration, KickerFit, Measured, ModelScore, RedirectFit,
                                        ResponseFit, VisionFit)
from sslcombo.errors import ConfigError
from sslcombo.kick_model import RedirectModel
from sslcombo.runner.episode import build, run_episode
from sslcombo.scenario import load_scenario
from sslcombo.world.ball_model import TwoPhaseBall, load_ball

KICK_GAIN = {0: 0.83, 1: 0.91, 2: 1.07}


def calibration() -> Calibration:
    measured = Measured("mujoco", "varied", 3, "f180-2006", "cmrd2006", "2026-01-01T00:00:00+00:00", "0.1.0", 5,
                        300.0, 1800.0, 6.1, 130.0, True)
    vision = VisionFit(60.0, 0.05, 0.1, 0.05, 0.0014, 0.0013)
    ball = BallFit(TwoPhaseBall(name="calibrated", acc_slide=3.9, acc_roll=0.41, k_switch=0.66), 12, 1.4, 4.1, 0.9,
                   0.002, 0.0015, False)
    kicker = tuple(KickerFit("blue", i, g, 0.0, 0.05, 6) for i, g in KICK_GAIN.items())
    redirect = RedirectFit(RedirectModel(-0.3, 1.2, 0.96, settled=True), "settled",
                           RedirectModel(0.25, 0.8, spin_kept=0.9), 0.45, 0.8, 30, 5, 4, 10.0, 70.0, 18.0, 115.0,
                           0.9, 2.5, 0.25, 14.0, (ModelScore("settled", 1.8, 3.0, 4.0, 0.04),))
    response = tuple(ResponseFit("blue", i, 0.02, 0.05, 0.03 + 0.01 * i, 0.95, 0.0027, 8) for i in range(3))
    return Calibration(measured, vision, ball, kicker, redirect, response)


@pytest.fixture()
def cal_file(tmp_path):
    return str(save_calibration(calibration(), tmp_path / "cal.toml"))


@pytest.mark.parametrize("aim,expected", [("settled", RedirectModel(-0.3, 1.2, 0.96, settled=True)),
                                          ("spin", RedirectModel(0.25, 0.8, spin_kept=0.9))])
def test_the_ai_is_built_from_the_calibration(cal_file, aim, expected):
    s = load_scenario("experiment-3").with_(plant="varied", calibration=cal_file, redirect_aim=aim)
    st = build(s, 4, 99)
    cal = calibration()
    assert st.team.ctx.skill.ball == cal.ball.model and st.blue_wm.ball_model == cal.ball.model
    assert st.team.ctx.skill.redirect == expected
    for i in range(3):
        r = st.blue_wm.response_of(i)
        assert r.time_constant == pytest.approx(0.03 + 0.01 * i) and r.command_delay == pytest.approx(0.02)
        a = st.team.actuation.robots[i]
        assert a.kick_gain == KICK_GAIN[i] and a.drive_gain == 0.95
    assert st.sim.config.ball is st.plant.ball  # the engine still runs on the hidden plant
    assert st.opponents.ctx.ball == load_ball()  # the opponents' AI keeps its own, nominal models


def test_the_kicks_sent_are_the_wanted_launches_over_the_kicker_gain(cal_file):
    s = load_scenario("experiment-3").with_(calibration=cal_file, timeout=1.5)
    res = run_episode(s, 3)
    kicks = [e for e in res.events if e["kind"] == "kick" and e["team"] == "blue"]
    assert kicks, "A passed"
    a = kicks[0]
    assert a["id"] == 0 and a["detail"]["commanded_speed"] == pytest.approx(min(s.speeds.pass_ / KICK_GAIN[0], 4.0))


def test_a_missing_calibration_file_is_a_clear_error(tmp_path):
    s = load_scenario("experiment-3").with_(calibration=str(tmp_path / "nope.toml"))
    with pytest.raises(ConfigError, match="nope.toml"):
        build(s, 1)
