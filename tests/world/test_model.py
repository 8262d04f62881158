"""World model on synthetic frames (seeded noise): ball filter, kicks, coasting, robots, bad input."""

import math

import numpy as np
import pytest
from hypothesis import given, settings, strategies as st

from synthetic import BallTruth, frames
from sslcombo.frames import BallDetection, RobotCommand, RobotDetection, VisionFrame
from sslcombo.geometry.field import load_field
from sslcombo.world.ball_model import TwoPhaseBall
from sslcombo.world.model import WorldModel
from sslcombo.world.response import RobotResponse

FIELD = load_field("div-b")
BALL = TwoPhaseBall()
DELAY = 0.035


def run(wm, it, delay=DELAY):
    """Feed frames; yield (frame, state predicted to capture + delay)."""
    for fr in it:
        wm.update(fr)
        yield fr, wm.state(fr.t_capture + delay)


def test_ball_at_rest():
    wm = WorldModel(FIELD, BALL)
    for fr, s in run(wm, frames(np.random.default_rng(0), BallTruth(BALL, (1.0, -0.5)), t1=1.0)):
        pass
    assert np.linalg.norm(s.ball.pos - [1.0, -0.5]) < 0.002  # [m], 1.4 mm noise
    assert s.ball.speed < 0.03  # [m/s]
    assert s.ball.status == "tracking" and s.ball.visible
    assert s.vision_age == pytest.approx(DELAY)  # every state asked for DELAY after its newest frame
    assert WorldModel(FIELD, BALL).state(0.0).vision_age == 0.0  # no frame yet


def test_kick_detected_speed_and_latency_compensation():
    # kick at t = 0.5 s with 3.16 m/s; 1.4 mm noise, 5 % missed detections, 35 ms delay
    truth = BallTruth(BALL, (0.0, 0.0), t_kick=0.5, v_kick=(3.0, 1.0))
    wm = WorldModel(FIELD, BALL)
    vel_err, pos_err = [], []
    for fr, s in run(wm, frames(np.random.default_rng(1), truth, t1=2.5)):
        if fr.t_capture > 0.65:  # 150 ms after the kick
            p, v = truth.at(fr.t_capture + DELAY)
            vel_err.append(np.linalg.norm(s.ball.vel - v))
            pos_err.append(np.linalg.norm(s.ball.pos - p))
    assert s.ball.kicked_at == pytest.approx(0.5, abs=1 / 60)
    kick_speed = math.hypot(3.0, 1.0)
    assert s.ball.switch_speed == pytest.approx(BALL.k_switch * kick_speed, rel=0.05)
    assert np.percentile(vel_err, 95) < 0.05 and max(vel_err) < 0.1  # [m/s]
    assert np.percentile(pos_err, 95) < 0.004  # [m], predicted 35 ms ahead


def test_single_outlier_is_rejected_without_reset():
    wm = WorldModel(FIELD, BALL)
    rng = np.random.default_rng(2)
    fs = list(frames(rng, BallTruth(BALL, (0.0, 0.0)), t1=1.0, ball_miss=0.0))
    fs[30] = VisionFrame(30, fs[30].t_capture, fs[30].t_sent, 0, (BallDetection(1.0, 1.0),), (), ())
    for fr, s in run(wm, fs):
        if fr.t_capture > 0.1:  # after the acquisition transient
            assert np.linalg.norm(s.ball.pos) < 0.01
    assert s.ball.kicked_at is None
    assert any("outlier" in n for n in wm.state(fs[32].t_capture).notes)


def test_false_second_ball_does_not_steal_the_track():
    truth = BallTruth(BALL, (0.0, 0.0), t_kick=0.3, v_kick=(2.0, 0.0))
    wm = WorldModel(FIELD, BALL)
    for fr in frames(np.random.default_rng(3), truth, t1=1.5, ball_miss=0.0):
        fr = VisionFrame(fr.frame_number, fr.t_capture, fr.t_sent, 0, fr.balls + (BallDetection(-2.0, 1.0),), (), ())
        wm.update(fr)
        p, v = truth.at(fr.t_capture)
        s = wm.state(fr.t_capture)
        if fr.t_capture > 0.45:
            assert np.linalg.norm(s.ball.pos - p) < 0.01
    assert s.ball.kicked_at == pytest.approx(0.3, abs=1 / 60)


def test_missed_detections_coast_then_lost_then_reacquired():
    truth = BallTruth(BALL, (0.0, 0.0), t_kick=0.2, v_kick=(1.5, 0.0))
    wm = WorldModel(FIELD, BALL)
    for fr, s in run(wm, frames(np.random.default_rng(4), truth, t1=0.6)):
        pass
    t_last = fr.t_capture
    p_true, _ = truth.at(t_last + 0.08)
    s = wm.state(t_last + 0.08)
    assert s.ball.status == "tracking"
    assert np.linalg.norm(s.ball.pos - p_true) < 0.01  # coasting on the model
    s = wm.state(t_last + 0.3)
    assert s.ball.status == "coasting" and not s.ball.visible and "ball coasting" in s.notes
    assert np.linalg.norm(s.ball.pos - truth.at(t_last + 0.3)[0]) < 0.03
    assert wm.state(t_last + 1.5).ball.status == "lost"
    wm.update(VisionFrame(999, t_last + 1.6, t_last + 1.63, 0, (BallDetection(2.0, 2.0),), (), ()))
    s = wm.state(t_last + 1.6)
    assert s.ball.visible and np.allclose(s.ball.pos, [2.0, 2.0])
    assert any("re-acquired" in n for n in s.notes)


def test_ball_moved_by_hand_resets_the_filter():
    wm = WorldModel(FIELD, BALL)
    rng = np.random.default_rng(5)
    for fr, s in run(wm, frames(rng, BallTruth(BALL, (0.0, 0.0)), t1=0.5)):
        pass
    for fr, s in run(wm, frames(rng, BallTruth(BALL, (1.5, -1.0)), t0=0.52, t1=0.8)):
        pass
    assert np.linalg.norm(s.ball.pos - [1.5, -1.0]) < 0.003 and s.ball.speed < 0.05
    assert s.ball.kicked_at is None  # a jump, not a kick
    assert any("jumped" in n for n in s.notes)


def test_no_ball_at_all():
    wm = WorldModel(FIELD, BALL)
    for fr, s in run(wm, frames(np.random.default_rng(6), None, t1=0.2)):
        pass
    assert s.ball.status == "lost" and not s.ball.visible and s.ball.t_seen == -math.inf
    assert np.all(np.isfinite(s.ball.pos)) and np.all(np.isfinite(s.ball.vel))


def circling(t):
    # 1 m radius circle at 1.5 rad/s, spinning at 4 rad/s (heading wraps through +-pi often)
    return (math.cos(1.5 * t), math.sin(1.5 * t), math.remainder(4.0 * t, 2 * math.pi))


def test_robot_pose_velocity_and_angle_wrap():
    wm = WorldModel(FIELD, BALL)
    errs = []
    for fr, s in run(wm, frames(np.random.default_rng(7), None, robots=[("blue", 3, circling)], t1=3.0), delay=0.0):
        if fr.t_capture > 0.5:
            r = s.our(3)
            t = fr.t_capture
            v_true = 1.5 * np.array([-math.sin(1.5 * t), math.cos(1.5 * t)])
            errs.append((np.linalg.norm(r.pos - circling(t)[:2]), np.linalg.norm(r.vel - v_true),
                         abs(math.remainder(r.theta - circling(t)[2], 2 * math.pi)), abs(r.omega - 4.0)))
    e = np.array(errs)
    assert np.percentile(e[:, 0], 95) < 0.003  # [m]
    assert np.percentile(e[:, 1], 95) < 0.12  # [m/s] (the circle's 2.25 m/s^2 is unmodelled)
    assert np.percentile(e[:, 2], 95) < 0.02  # [rad], no wrap glitch
    assert np.percentile(e[:, 3], 95) < 0.8  # [rad/s]
    assert -math.pi < r.theta <= math.pi


def test_our_frame_when_attacking_minus_x_and_yellow():
    wm = WorldModel(FIELD, BALL, our_team="yellow", attack_positive_x=False)
    fr = VisionFrame(1, 0.0, 0.035, 0, (BallDetection(1.0, 0.5),),
                     (RobotDetection(1, 2.0, 1.0, 0.0),), (RobotDetection(2, -1.0, -2.0, 0.5),))
    wm.update(fr)
    s = wm.state(0.0)
    assert np.allclose(s.ball.pos, [-1.0, -0.5])
    assert [r.robot_id for r in s.ours] == [2] and [r.robot_id for r in s.theirs] == [1]
    assert np.allclose(s.our(2).pos, [1.0, 2.0]) and s.our(2).theta == pytest.approx(0.5 - math.pi)
    assert np.allclose(s.their(1).pos, [-2.0, -1.0]) and abs(s.their(1).theta) == pytest.approx(math.pi)


def _frame(n, t, balls=(), blue=(), yellow=(), cam=0):
    return VisionFrame(n, t, t + 0.035, cam, tuple(balls), tuple(blue), tuple(yellow))


def test_bad_input_is_dropped_and_noted():
    wm = WorldModel(FIELD, BALL)
    wm.update(_frame(1, 0.0, [BallDetection(0.0, 0.0)], [RobotDetection(1, 1.0, 1.0, 0.0)]))
    wm.update(_frame(2, 1 / 60, [BallDetection(float("nan"), 0.0)], [RobotDetection(1, float("inf"), 1.0, 0.0)]))
    wm.update(_frame(3, float("nan")))
    wm.update(_frame(4, 2 / 60, [], [RobotDetection(1, 1.0, 1.0, 0.0), RobotDetection(1, -3.0, 2.0, 1.0)]))
    wm.update(_frame(4, 2 / 60))  # duplicate
    wm.update(_frame(5, 0.5 / 60, [BallDetection(0.5, 0.5)], [RobotDetection(1, 1.0, 1.0, 0.0)]))  # out of order
    wm.update(_frame(6, 3 / 60, [], [RobotDetection(17, 0.0, 0.0, 0.0), RobotDetection("x", 0.0, 0.0, 0.0)]))
    wm.update("not a frame")
    wm.update(None)
    s = wm.state(4 / 60)
    text = "\n".join(s.notes)
    for needle in ("ball detection (nan", "blue 1 detection (inf", "capture time nan", "2 detections of blue 1",
                   "duplicate", "stale", "not in 0..15", "malformed"):
        assert needle in text, needle
    assert np.allclose(s.our(1).pos, [1.0, 1.0], atol=0.01)
    assert np.allclose(s.ball.pos, [0.0, 0.0], atol=0.01)


def test_clock_restart_clears_the_tracks():
    wm = WorldModel(FIELD, BALL)
    wm.update(_frame(1, 100.0, [BallDetection(1.0, 0.0)], [RobotDetection(1, 1.0, 1.0, 0.0)]))
    wm.update(_frame(2, 0.0, [BallDetection(-1.0, 0.0)], [RobotDetection(2, 0.0, 1.0, 0.0)]))
    s = wm.state(0.0)
    assert np.allclose(s.ball.pos, [-1.0, 0.0])
    assert [r.robot_id for r in s.ours] == [2]
    assert any("clock restart" in n for n in s.notes)


def test_robot_teleport_and_lone_stray_detection():
    wm = WorldModel(FIELD, BALL)
    t = 0.0
    for k in range(20):
        wm.update(_frame(k, t, [], [RobotDetection(0, 0.0, 0.0, 0.0)]))
        t += 1 / 60
    wm.update(_frame(20, t, [], [RobotDetection(0, 2.0, 2.0, 0.0)]))  # stray: rejected
    t += 1 / 60
    wm.update(_frame(21, t, [], [RobotDetection(0, 0.0, 0.0, 0.0)]))
    assert np.linalg.norm(wm.state(t).our(0).pos) < 0.01
    for k in range(22, 26):  # teleport: confirmed by the second detection
        t += 1 / 60
        wm.update(_frame(k, t, [], [RobotDetection(0, -2.0, 1.0, 1.0)]))
    s = wm.state(t)
    assert np.allclose(s.our(0).pos, [-2.0, 1.0], atol=0.01) and np.linalg.norm(s.our(0).vel) < 0.5
    assert any("jumped" in n for n in s.notes) and any("off the track rejected" in n for n in s.notes)


def test_robot_dropped_after_lost_time():
    wm = WorldModel(FIELD, BALL)
    wm.update(_frame(1, 0.0, [], [], [RobotDetection(4, 1.0, 1.0, 0.0)]))
    assert wm.state(0.5).their(4) is not None and not wm.state(0.5).their(4).visible
    s = wm.state(1.5)
    assert s.their(4) is None and any("lost" in n for n in s.notes)


def test_commands_compensate_latency():
    # the robot does exactly what it is told; vision arrives 35 ms late
    def pose(t):  # accelerating at 3 m/s^2 along x from t = 0.2 s
        tt = max(t - 0.2, 0.0)
        return (1.5 * tt * tt, 0.0, 0.0)

    with_cmd, without = WorldModel(FIELD, BALL), WorldModel(FIELD, BALL)
    rng = np.random.default_rng(8)
    pending = list(frames(rng, None, robots=[("blue", 0, pose)], t1=1.0, rate=100.0))
    e_cmd, e_cv = [], []
    for k, now in enumerate(np.arange(0.0, 0.95, 0.01)):
        for fr in [f for f in pending if f.t_capture + DELAY <= now + 1e-9]:
            with_cmd.update(fr)
            without.update(fr)
            pending.remove(fr)
        v = 3.0 * max(now + 0.01 - 0.2, 0.0)  # the velocity at the end of this period
        with_cmd.command_sent([RobotCommand("blue", 0, forward=v)], now)
        if now > 0.4:
            x_true = pose(now)[0]
            e_cmd.append(abs(with_cmd.state(now).our(0).pos[0] - x_true))
            e_cv.append(abs(without.state(now).our(0).pos[0] - x_true))
    assert np.mean(e_cmd) < 0.004 and np.mean(e_cmd) < 0.5 * np.mean(e_cv)


finite = st.floats(-10, 10, allow_nan=False)
anyf = st.one_of(finite, st.just(float("nan")), st.just(float("inf")), st.just(-float("inf")))
ball_st = st.builds(BallDetection, anyf, anyf, st.one_of(st.just(1.0), anyf))
robot_st = st.builds(RobotDetection, st.one_of(st.integers(-2, 18), st.just(1)), anyf, anyf, anyf)
frame_st = st.builds(VisionFrame, st.integers(0, 5), st.one_of(st.floats(0, 5), anyf), st.floats(0, 5),
                     st.integers(0, 2), st.lists(ball_st, max_size=3).map(tuple),
                     st.lists(robot_st, max_size=4).map(tuple), st.lists(robot_st, max_size=3).map(tuple))


@settings(max_examples=60, deadline=None)
@given(st.lists(frame_st, min_size=1, max_size=25), st.floats(0, 6))
def test_garbage_frames_never_crash(fs, now):
    for wm in (WorldModel(FIELD, BALL), WorldModel(FIELD, BALL, response=RobotResponse(time_constant=0.05,
                                                                                       command_delay=0.01))):
        for f in fs:
            wm.update(f)
            t = f.t_capture if isinstance(f.t_capture, float) else 0.0
            wm.command_sent([RobotCommand("blue", 1, forward=0.5, angular=1.0)], t)
        s = wm.state(now)
        assert np.all(np.isfinite(s.ball.pos)) and np.all(np.isfinite(s.ball.vel))
        for r in s.ours + s.theirs:
            assert np.all(np.isfinite(r.pos)) and np.all(np.isfinite(r.vel)) and math.isfinite(r.theta)
            if r.control is not None:
                assert np.all(np.isfinite(r.control.pos)) and np.all(np.isfinite(r.control.vel))
