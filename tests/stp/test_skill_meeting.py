"""Where the redirecting robot meets the ball: the rules of the two control modes."""

import math

import numpy as np
import pytest

from sslcombo.motion.bangbang import time_to_reach
from sslcombo.profiles import load_robot_profile
from sslcombo.stp.skills.ball_path import ball_path
from sslcombo.stp.skills.meeting import ControlMode, along_line_meeting, perpendicular_meeting
from sslcombo.world.ball_model import load_ball
from sslcombo.world.state import BallState

BALL = load_ball()
PROF = load_robot_profile("cmrd2006")


def _path(pos=(0.0, 0.0), vel=(2.0, 0.0), now=10.0):
    v = np.array(vel, float)
    b = BallState(np.array(pos, float), v, True, now, switch_speed=BALL.k_switch * float(np.hypot(*v)))  # just kicked
    return ball_path(b, BALL, now)


def test_ball_path_clock_matches_the_model():
    p = _path(vel=(1.2, 1.6))
    assert p.speed == pytest.approx(2.0)
    assert p.time_at(1.0) - p.t0 == pytest.approx(float(BALL.time_to_distance(2.0, 1.0)))
    assert np.allclose(p.point(1.0), [0.6, 0.8])
    assert ball_path(BallState(np.zeros(2), np.zeros(2), True, 0.0), BALL, 0.0) is None


@pytest.mark.parametrize("v_angle", [30.0, 60.0])
def test_perpendicular_meets_on_the_line_across_the_kick_line(v_angle):
    """V angle = angle at B between the way back to the passer and the kick line."""
    path = _path()
    spot = np.array([2.0, 0.12])  # the pass misses the spot by 12 cm
    back = math.pi  # direction from B back to the passer
    k = np.array([math.cos(back - math.radians(v_angle)), math.sin(back - math.radians(v_angle))])
    # exact crossing of the path (y = 0) with M: spot + t * (-k_y, k_x)
    t = -spot[1] / k[0]
    cross = spot + t * np.array([-k[1], k[0]])
    strict = perpendicular_meeting(path, spot, k, line_weight=1e9)
    assert np.linalg.norm(strict.ball_point - cross) < 1e-6
    assert abs(float((strict.ball_point - spot) @ k)) < 1e-6  # keeps its distance along the kick line
    m = perpendicular_meeting(path, spot, k)  # default weight w: off M by at most |slide| |d.m| / (w (d.k)^2)
    w, dk, dm = 100.0, float(path.direction @ k), float(path.direction @ np.array([-k[1], k[0]]))
    assert np.linalg.norm(m.ball_point - cross) <= abs(t) * abs(dm) / (w * dk * dk) + 1e-9
    assert m.t == pytest.approx(float(path.time_at(m.s)))


def test_perpendicular_parallel_case_takes_the_nearest_point():
    """At a 90 degree redirect M is parallel to the pass: the point of the path nearest the spot."""
    m = perpendicular_meeting(_path(), np.array([2.0, 0.05]), np.array([0.0, 1.0]))
    assert np.allclose(m.ball_point, [2.0, 0.0], atol=1e-9)


def test_along_pass_line_is_the_earliest_reachable_point():
    path = _path()
    robot, vel, margin = np.array([2.0, 0.3]), np.zeros(2), 0.05
    m = along_line_meeting(path, robot, vel, np.zeros(2), PROF, margin=margin, samples=200, tolerance=0.0)
    assert m.s < 2.0  # it runs towards the ball along the line instead of waiting at its projection
    t_r = float(time_to_reach(robot, vel, m.ball_point[None], PROF.max_speed, PROF.acceleration, PROF.braking)[0])
    assert t_r + margin == pytest.approx(m.t - path.t0, abs=0.01)
    earlier = path.point(m.s - 0.05)
    t_e = float(time_to_reach(robot, vel, earlier[None], PROF.max_speed, PROF.acceleration, PROF.braking)[0])
    assert t_e + margin > float(path.time_at(m.s - 0.05)) - path.t0
    assert m.reachable


def test_along_pass_line_does_not_look_past_the_robot():
    """The ball cannot pass through B: a robot on the line, too late to step forward, stays."""
    path = _path(pos=(1.7, 0.0))  # 0.2 m before B's kicker: no time to move to meet it earlier
    offset = np.array([-0.1015, 0.0])  # B faces the ball
    m = along_line_meeting(path, np.array([2.0, 0.0]), np.zeros(2), offset, PROF)
    assert m.ball_point[0] <= 2.0 - 0.1015 + 0.5 + 1e-9  # never beyond back_reach behind B
    assert abs(m.ball_point[0] - (2.0 - 0.1015)) < 0.03  # where the ball meets the kicker of B standing still


def test_mode_names():
    assert ControlMode.parse("perpendicular") is ControlMode.PERPENDICULAR
    assert ControlMode.parse("along-pass-line") is ControlMode.ALONG_PASS_LINE
    with pytest.raises(ValueError, match="perpendicular"):
        ControlMode.parse("sideways")


def _along_line_numpy(path, robot_pos, robot_vel, centre_offset, profile, margin=0.05, samples=40, back_reach=0.5,
                      tolerance=0.02):
    """The numpy search ``along_line_meeting`` had before it was compiled (``meeting_kernel``)."""
    pos = np.asarray(robot_pos, dtype=float)
    off = np.asarray(centre_offset, dtype=float)
    s_end = min(path.length, max(path.along(pos + off) + back_reach, 0.0))
    s = np.linspace(0.0, s_end, samples)
    centres = path.point(s) - off
    gap = centres - pos
    dist = np.hypot(gap[:, 0], gap[:, 1])
    goals = centres - gap * (np.minimum(dist, tolerance) / np.maximum(dist, 1e-12))[:, None]
    t_robot = time_to_reach(pos, robot_vel, goals, profile.max_speed, profile.acceleration, profile.braking)
    t_robot = np.where(dist <= tolerance, 0.0, t_robot)
    slack = path.time_at(s) - path.t0 - (t_robot + margin)
    ok = np.nonzero(slack >= 0.0)[0]
    if ok.size == 0:
        i = int(np.argmax(slack))
        return float(s[i]), path.t0 + float(t_robot[i])
    i = int(ok[0])
    if i == 0:
        return 0.0, path.t0 + float(t_robot[0])
    f = slack[i - 1] / (slack[i - 1] - slack[i])
    return float(s[i - 1] + f * (s[i] - s[i - 1])), path.t0 + float(t_robot[i - 1] + f * (t_robot[i] - t_robot[i - 1]))


def test_the_compiled_along_line_search_gives_the_numpy_search_s_numbers():
    rng = np.random.default_rng(6)
    kinds = set()
    for _ in range(300):
        ang = rng.uniform(-math.pi, math.pi)
        path = _path(pos=tuple(rng.uniform(-2, 2, 2)), vel=tuple(rng.uniform(0.3, 6.0) * np.array([math.cos(ang), math.sin(ang)])),
                     now=float(rng.uniform(0, 20)))
        if rng.random() < 0.3:  # a ball rolling already (switch above the speed)
            path = type(path)(path.origin, path.direction, path.speed, path.speed * rng.uniform(1.0, 1.5), path.t0,
                              path.model)
        robot = path.origin + path.direction * rng.uniform(-0.5, 3.0) + rng.normal(0, 0.3, 2)
        off = 0.1 * np.array([math.cos(ang + math.pi), math.sin(ang + math.pi)])
        vel = rng.normal(0, 1.0, 2)
        kw = dict(margin=float(rng.uniform(0, 0.1)), samples=int(rng.integers(2, 60)), back_reach=float(rng.uniform(0, 1)))
        if rng.random() < 0.1:  # the robot is there already
            robot, kw["margin"] = path.origin - off + rng.normal(0, 0.005, 2), 0.0
        m = along_line_meeting(path, robot, vel, off, PROF, **kw)
        s_ref, t_ref = _along_line_numpy(path, robot, vel, off, PROF, **kw)
        s_ref = min(max(s_ref, 0.0), path.length)
        assert (m.s, m.t, m.t_robot) == (s_ref, float(path.time_at(s_ref)), t_ref)
        assert np.array_equal(m.ball_point, path.point(s_ref))
        kinds.add("late" if m.t_robot > m.t else ("at once" if m.s == 0.0 else "crossing"))
    assert kinds == {"late", "at once", "crossing"}  # every branch of the search was compared

def test_loop_time_adds_vision_age_control_period_radio_and_lag():
    """The margin of the along-pass-line meeting (``RedirectParams.along_margin`` None): one
    perception-action loop as the AI knows it; without a response model only vision and the tick."""
    from sslcombo.geometry.field import load_field
    from sslcombo.stp.skills.base import SkillContext
    from sslcombo.world.state import ControlState, RobotState, WorldState

    ctx = SkillContext(PROF, BALL, dt=0.01)
    ball = BallState(np.zeros(2), np.zeros(2), True, 0.0)
    plain = RobotState(2, True, np.zeros(2), 0.0, np.zeros(2))
    ctl = ControlState(0.02, np.zeros(2), 0.0, np.zeros(2), 0.0, 0.07)
    world = WorldState(1.0, load_field("div-b"), ball, (plain,), (), vision_age=0.05)
    assert ctx.loop_time(world, plain) == pytest.approx(0.06)
    assert ctx.loop_time(world, RobotState(2, True, np.zeros(2), 0.0, np.zeros(2), control=ctl)) == pytest.approx(0.15)
