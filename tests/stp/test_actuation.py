"""The calibrated actuation: wanted (achieved) kicks and velocities become the commands to send."""

import math

import pytest

from sslcombo.errors import ConfigError
from sslcombo.frames import KickMode, RobotCommand
from sslcombo.stp.actuation import Actuation, RobotActuation


def test_a_weak_kicker_is_commanded_harder_and_a_slow_drive_faster():
    act = Actuation({1: RobotActuation(kick_gain=0.8, kick_offset=0.1, drive_gain=0.9)}, max_kick_speed=4.0,
                    max_speed=1.0)
    c = act.command(RobotCommand("blue", 1, forward=0.45, left=0.0, angular=1.8, kick_speed=2.5,
                                 kick_mode=KickMode.ON_CONTACT))
    assert c.kick_speed == pytest.approx((2.5 - 0.1) / 0.8)
    assert c.forward == pytest.approx(0.5) and c.angular == pytest.approx(2.0)
    assert c.kick_mode is KickMode.ON_CONTACT


def test_the_caps_hold_after_the_compensation():
    act = Actuation({0: RobotActuation(kick_gain=0.5, drive_gain=0.5)}, max_kick_speed=4.0, max_speed=1.0)
    c = act.command(RobotCommand("blue", 0, forward=0.8, left=0.6, kick_speed=3.0, kick_mode=KickMode.IMMEDIATE))
    assert c.kick_speed == 4.0
    assert math.hypot(c.forward, c.left) == pytest.approx(1.0)
    assert c.forward / c.left == pytest.approx(0.8 / 0.6)


def test_no_kick_is_left_alone_and_an_unknown_robot_is_sent_as_meant():
    act = Actuation({0: RobotActuation(kick_gain=0.7, kick_offset=0.3)})
    quiet = RobotCommand("blue", 0, forward=0.2, kick_speed=2.0, kick_mode=KickMode.NONE)
    assert act.command(quiet).kick_speed == 2.0
    other = RobotCommand("blue", 5, forward=0.3, kick_speed=1.0, kick_mode=KickMode.IMMEDIATE)
    assert act.command(other) is other


@pytest.mark.parametrize("kw", [{"kick_gain": 0.0}, {"drive_gain": float("nan")}, {"kick_offset": 5.0}])
def test_bad_figures_are_refused(kw):
    with pytest.raises(ConfigError):
        RobotActuation(**kw)
