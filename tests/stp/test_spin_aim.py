"""Aiming with the kept spin: the predicted path of a spun ball, checked against MuJoCo, and an
aim whose predicted path passes through the target."""

import dataclasses
import math

import numpy as np
import pytest

from sslcombo.frames import KickMode, RobotCommand
from sslcombo.geometry.field import load_field
from sslcombo.kick_model import RedirectModel
from sslcombo.profiles import load_robot_profile, load_vision_profile
from sslcombo.sim import RobotSpec, SimConfig, Simulator
from sslcombo.stp.skills.aim import aim_for_kick
from sslcombo.stp.skills.spin_aim import aim_with_spin, spun_path_point
from sslcombo.world.ball_model import TwoPhaseBall, load_ball


def test_without_spin_the_path_is_the_two_phase_ball():
    ball = load_ball()
    v0 = np.array([3.0, 0.0])
    for dist in (0.2, 0.8, 2.0):
        p = spun_path_point(ball, v0, np.zeros(2), dist)
        assert p == pytest.approx([dist, 0.0], abs=1e-9)
    stop = float(ball.stop_distance(3.0))
    assert spun_path_point(ball, v0, np.zeros(2), 50.0)[0] == pytest.approx(stop, rel=1e-9)


def test_a_spun_ball_bends_towards_its_spin_and_ends_parallel_to_the_settled_velocity():
    ball = load_ball()
    v0, spin = np.array([0.0, 3.0]), np.array([2.0, 0.0])
    near, far = spun_path_point(ball, v0, spin, 0.3), spun_path_point(ball, v0, spin, 1.5)
    assert near[0] > 0 and far[0] / far[1] > near[0] / near[1]  # it keeps turning towards +x
    k = ball.k_switch
    settled = k * v0 + (1 - k) * spin  # the rolling velocity: a linear mix of kick and spin
    late = spun_path_point(ball, v0, spin, 1.6) - spun_path_point(ball, v0, spin, 1.4)
    assert math.atan2(late[1], late[0]) == pytest.approx(math.atan2(settled[1], settled[0]), abs=1e-3)


def _spun_kick(incoming_deg: float, steps: int = 80):
    """A rolling ball coming at the face ``incoming_deg`` off its normal (90: along the face),
    redirected along the normal in MuJoCo with kick_keeps_spin (ideal robot, no noise): the
    ball model, the kick event and the true track after it ((n,) times [s], (n, 2) positions)."""
    prof = dataclasses.replace(load_robot_profile("cmrd2006"), kick_speed_sigma=0.0, kick_angle_sigma=0.0,
                               kick_delay=0.0, drive_time_constant=0.0, drive_noise=0.0)
    ball = load_ball()
    sim = Simulator(SimConfig(field=load_field("div-b"), vision=load_vision_profile("ideal"), ball=ball,
                              kick_keeps_spin=True), [RobotSpec("blue", 0, prof)], np.random.default_rng(0))
    a = math.radians(incoming_deg)
    d = np.array([math.sin(a), -math.cos(a)])  # the robot faces +y: the ball moves sideways and into the face
    face = np.array([0.0, 0.08 + ball.radius])
    sim.arrange({("blue", 0): (0.0, 0.0, math.pi / 2)}, ball=(*(face - 1.2 * d), *(2.5 * d)))
    armed = RobotCommand("blue", 0, kick_speed=3.0, kick_mode=KickMode.ON_CONTACT)
    kick = None
    for _ in range(200):
        obs = sim.step([armed])
        kick = next((e for e in obs.events if e.kind == "kick"), None)
        if kick:
            break
    assert kick is not None
    times, track = [], []
    for _ in range(steps):
        obs = sim.step([RobotCommand("blue", 0)])
        times.append(obs.time)
        track.append(obs.truth.ball_pos.copy())
    return ball, kick, np.array(times), np.array(track)


@pytest.mark.parametrize("incoming_deg", [90.0, 60.0])
def test_the_predicted_path_matches_mujoco_with_the_spin_kept(incoming_deg):
    """The model's path at 0.3-1.0 m from the kick point is within 3.5 cm of the simulated one,
    where the plain two-phase ball (no spin) is off by more than 8 cm at 1 m."""
    ball, kick, _, track = _spun_kick(incoming_deg)
    origin, v_in, v0 = (np.array(kick.detail[k]) for k in ("pos", "v_in", "v_out"))
    for dist in (0.3, 0.6, 1.0):
        i = int(np.argmin(abs(np.hypot(*(track - origin).T) - dist)))
        predicted = spun_path_point(ball, v0, v_in, dist)
        assert np.hypot(*(track[i] - origin - predicted)) < 0.035, (dist, track[i] - origin, predicted)
    straight = spun_path_point(ball, v0, np.zeros(2), 1.0)
    i = int(np.argmin(abs(np.hypot(*(track - origin).T) - 1.0)))
    assert np.hypot(*(track[i] - origin - straight)) > 0.08


def test_a_receiver_fits_the_spun_path_to_the_detections_since_the_kick():
    """A MuJoCo ball that kept its spin, seen through 60 Hz-like detections with 1.5 mm noise, and
    handed to ``ball_path`` with a filtered velocity that lags the bend by 8 degrees (as the world
    model's straight filter does while the ball slides): the receiver's settled line, fitted to the
    detections since the kick (``BallState.since_kick``), passes within 10 cm of where the ball
    rolls 0.5-1.2 s after the kick while the ball still slides (5-8 cm over 20 noise draws: the
    Coulomb slide with spin describes MuJoCo's spun ball no better; from the true velocity 5-6 cm),
    within 1.5 cm once its straight roll has been seen (0.5-1.2 cm); from the lagging velocity the
    line is more than 12 cm off (13-17 cm)."""
    from sslcombo.stp.skills.ball_path import ball_path
    from sslcombo.world.state import BallState

    ball, kick, times, track = _spun_kick(90.0, steps=130)
    rng = np.random.default_rng(3)
    t_k, v_in = kick.t, np.array(kick.detail["v_in"])
    late = track[(times > t_k + 0.5) & (times < t_k + 1.2)]
    assert len(late) > 10
    c, s = math.cos(math.radians(8.0)), math.sin(math.radians(8.0))
    for window, fitted_within in ((0.15, 0.10), (0.42, 0.015)):
        seen = (times > t_k + 0.01) & (times <= t_k + window)
        det = tuple((float(t), *(p + rng.normal(0.0, 0.0015, 2))) for t, p in zip(times[seen], track[seen]))
        i = int(np.nonzero(seen)[0][-1])
        now = float(times[i])
        v_true = (track[i + 1] - track[i - 1]) / (times[i + 1] - times[i - 1])
        lagging = np.array([c * v_true[0] - s * v_true[1], s * v_true[0] + c * v_true[1]])
        state = BallState(track[i].copy(), lagging, True, now, kicked_at=t_k, since_kick=det)
        fitted = ball_path(state, ball, now, spin=(v_in, t_k))
        filtered = ball_path(dataclasses.replace(state, since_kick=()), ball, now, spin=(v_in, t_k))
        assert max(abs(fitted.lateral(p)) for p in late) < fitted_within, window
        assert max(abs(filtered.lateral(p)) for p in late) > 0.12, window


def test_aim_with_spin_puts_the_predicted_path_through_the_target():
    ball = TwoPhaseBall(acc_slide=4.0, acc_roll=0.5, k_switch=0.62)
    model = RedirectModel(0.3, 0.8, spin_kept=1.0)
    v_in = np.array([1.5, 0.2])
    point, target = np.zeros(2), np.array([0.3, 1.4])
    plain = aim_for_kick(model, v_in, target - point, 2.5)
    a = aim_with_spin(model, ball, lambda d: aim_for_kick(model, v_in, d, 2.5), v_in, None, point, target, v_in)
    for aim, expect_hit in ((plain, False), (a, True)):
        n = np.array([math.cos(aim.heading), math.sin(aim.heading)])
        p = spun_path_point(ball, model.outgoing(aim.kick_speed, n, v_in), v_in, math.hypot(*target))
        miss = abs(math.atan2(p[0] * target[1] - p[1] * target[0], p @ target))
        assert (miss < 1e-3) is expect_hit, math.degrees(miss)


def test_a_receiver_sees_the_settled_line_of_a_ball_that_kept_its_spin():
    from sslcombo.stp.skills.ball_path import ball_path
    from sslcombo.world.state import BallState

    ball = load_ball()
    v0, spin = np.array([0.0, 3.0]), np.array([2.0, 0.0])
    state = BallState(np.zeros(2), v0, True, 1.0)
    plain = ball_path(state, ball, 1.0)
    bent = ball_path(state, ball, 1.0, spin=(spin, 1.0))
    k = ball.k_switch
    settled = k * v0 + (1 - k) * spin
    assert plain.direction == pytest.approx([0.0, 1.0])
    assert bent.direction == pytest.approx(settled / np.linalg.norm(settled))
    assert bent.speed == pytest.approx(np.linalg.norm(settled))
    # the line starts where the slide ends, on the spun path, and later on the clock
    assert bent.origin == pytest.approx(spun_path_point(ball, v0, spin, float(np.linalg.norm(bent.origin))), abs=1e-6)
    assert bent.t0 > 1.0
    # once the slip is used up the ball rolls and its plain path is the path
    late = ball_path(BallState(np.zeros(2), settled, True, 3.0), ball, 3.0, spin=(spin, 1.0))
    assert late.direction == pytest.approx(settled / np.linalg.norm(settled)) and late.t0 == 3.0
