"""The simulator's fast records are the records: built by their slots, equal to the constructors'."""

import copy
import dataclasses
import math
import pickle

import mujoco
import numpy as np

from simkit import make_sim
from sslcombo.frames import BallDetection, RobotDetection, VisionFrame
from sslcombo.sim import Observation, TruthState
from sslcombo.sim.records import ball_detection, observation, robot_detection, vision_frame


def test_builders_make_the_same_records_as_the_constructors():
    r = robot_detection(3, 0.5, -1.25, 2.0)
    assert type(r) is RobotDetection and r == RobotDetection(3, 0.5, -1.25, 2.0)
    b = ball_detection(0.1, 0.2)
    assert type(b) is BallDetection and b == BallDetection(0.1, 0.2)
    f = vision_frame(7, 0.1, 0.14, 0, (b,), (r,), ())
    assert type(f) is VisionFrame and f == VisionFrame(7, 0.1, 0.14, 0, (b,), (r,), ())
    o = observation(0.01, (f,), None, {}, ())
    assert type(o) is Observation and o == Observation(0.01, (f,), None, {}, ())


def test_truth_spin_is_the_balls_world_angular_velocity_and_the_record_behaves():
    sim = make_sim(blue=1, vision="realistic")
    sim.arrange({("blue", 0): (0.0, 0.0, 0.0)}, ball=(-1.0, 0.3, 2.5, -0.7))
    for _ in range(40):  # the ball rolls: its quaternion turns away from the identity
        sim.step()
    t = sim.truth()
    want = np.zeros(3)
    mujoco.mju_rotVecQuat(want, sim.data.qvel[3:6], sim.data.qpos[3:7])
    assert isinstance(t, TruthState) and np.allclose(t.ball_spin, want, rtol=0, atol=1e-12)
    assert np.linalg.norm(want) > 1.0 and t.ball_spin is t.ball_spin  # computed once
    plain = TruthState(t.time, t.ball_pos, t.ball_vel, dict(t.robots), t.ball_height, t.ball_spin)
    assert np.array_equal(t.ball_slip, plain.ball_slip)
    moved = dataclasses.replace(t, time=1.0)
    assert moved.time == 1.0 and np.array_equal(moved.ball_spin, t.ball_spin)
    for c in (pickle.loads(pickle.dumps(t)), copy.deepcopy(t)):
        assert c.time == t.time and np.array_equal(c.ball_spin, t.ball_spin) and math.isclose(c.ball_height,
                                                                                              t.ball_height)
