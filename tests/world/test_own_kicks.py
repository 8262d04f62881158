"""Latency compensation through our own kicks: a ball that vision shows rolling into an armed kicker
of ours is, in the state handed to the AI, already kicked by our redirect law."""

import math

import numpy as np

from sslcombo.frames import KickMode, RobotCommand
from sslcombo.geometry.field import load_field
from sslcombo.kick_model import RedirectModel
from sslcombo.world.ball_model import load_ball
from sslcombo.world.model import WorldModel
from sslcombo.world.own_kicks import ArmedRobot, OwnKickModel, kick_through

from synthetic import BallTruth, frames

BALL = load_ball()
LAW = RedirectModel()
FACE = 0.08 + BALL.radius  # kicker offset + ball radius
HALF = math.sqrt(0.09 ** 2 - 0.08 ** 2)


def robot(theta=math.pi, t_from=0.0, t_to=10.0, speed=3.0, pos=(1.0, 0.0)):
    return ArmedRobot(1, np.array(pos, float), np.zeros(2), theta, 0.0, speed, t_from, t_to, FACE, HALF)


def test_a_ball_rolling_into_an_armed_kicker_is_kicked_by_our_law():
    # ball at x=0.4 moving +x at 2 m/s, the robot at x=1 facing it (-x): contact ~0.3 s later
    k = kick_through(BALL, LAW, (0.4, 0.0), (2.0, 0.0), None, 0.0, 0.4, [robot()])
    assert k is not None and k.robot_id == 1
    p_c, v_c = BALL.predict(np.array([0.4, 0.0]), np.array([2.0, 0.0]), k.t, None)
    assert abs(float(p_c[0]) - (1.0 - FACE)) < 0.015  # at the face
    v_out = LAW.outgoing(3.0, (-1.0, 0.0), v_c)
    assert np.allclose(k.vel / np.linalg.norm(k.vel), v_out / np.linalg.norm(v_out), atol=1e-6)
    assert k.vel[0] < 0 and k.pos[0] < 1.0 - FACE  # on its way back by now


def test_no_kick_when_the_ball_misses_the_face_or_the_kicker_is_not_armed_then():
    assert kick_through(BALL, LAW, (0.4, 0.15), (2.0, 0.0), None, 0.0, 0.4, [robot()]) is None  # passes beside
    assert kick_through(BALL, LAW, (0.4, 0.0), (2.0, 0.0), None, 0.0, 0.4, [robot(t_to=0.1)]) is None  # disarmed
    assert kick_through(BALL, LAW, (0.4, 0.0), (2.0, 0.0), None, 0.0, 0.15, [robot()]) is None  # not there yet
    # a ball at rest at the kicker: when it is kicked depends on the robot, not on a path
    assert kick_through(BALL, LAW, (1.0 - FACE, 0.0), (0.0, 0.0), None, 0.0, 0.3, [robot()]) is None


def test_the_world_model_hands_out_the_kicked_ball_and_keeps_what_vision_showed():
    rng = np.random.default_rng(4)
    field = load_field("f180-2006")
    wm = WorldModel(field, BALL, response=None, own_kicks=OwnKickModel(LAW, 0.08, 0.09))
    truth = BallTruth(BALL, (-0.5, 0.0), 0.0, (2.5, 0.0))
    pose = lambda t: (0.8, 0.0, math.pi)  # noqa: E731
    # vision up to 0.5 s; the ball reaches the face at ~0.65 s
    for f in frames(rng, truth, [("blue", 1, pose)], t0=0.0, t1=0.5, ball_miss=0.0):
        wm.update(f)
    for k in range(70):
        wm.command_sent([RobotCommand("blue", 1, kick_speed=3.0, kick_mode=KickMode.ON_CONTACT)], 0.01 * k)
    early = wm.state(0.55)
    assert not early.ball.kick_predicted and early.ball.vel[0] > 0
    late = wm.state(0.75)
    assert late.ball.predicted_kick_by == 1 and late.ball.vel[0] < 0
    assert 0.6 < late.ball.kicked_at < 0.7
    assert late.ball.seen is not None and late.ball.seen.vel[0] > 0 and not late.ball.seen.kick_predicted
    # without our kick model the world model shows only what vision has shown
    plain = WorldModel(field, BALL)
    for f in frames(np.random.default_rng(4), truth, [("blue", 1, pose)], t0=0.0, t1=0.5, ball_miss=0.0):
        plain.update(f)
    assert not plain.state(0.75).ball.kick_predicted


def test_the_bound_drops_only_robots_the_grid_finds_no_hit_for(monkeypatch):
    # random balls rolling near moving, turning armed robots: the result with the bound is the grid's
    # alone, bit for bit, and every robot the bound drops has no hit on the grid
    import sslcombo.world.own_kicks as ok

    rng = np.random.default_rng(17)
    cases, hits, dropped = [], 0, 0
    for _ in range(300):
        rp, ang = rng.uniform(-0.3, 0.3, 2), rng.uniform(-math.pi, math.pi)  # the ball comes from ang
        r = ArmedRobot(1, rp, rng.uniform(-1.0, 1.0, 2), ang + rng.normal(0.0, 0.5), rng.uniform(-4, 4),
                       rng.uniform(0.5, 6.0), rng.uniform(-0.05, 0.1), rng.uniform(0.1, 0.5), FACE, HALF)
        d = rng.uniform(0.05, 0.8)
        pos = (float(rp[0] + d * math.cos(ang)), float(rp[1] + d * math.sin(ang)))
        sp = rng.uniform(0.0, 6.0)
        vel = (float(-sp * math.cos(ang + rng.normal(0, 0.2))), float(-sp * math.sin(ang + rng.normal(0, 0.2))))
        cases.append((pos, vel, None if rng.random() < 0.5 else sp * 0.6, 0.0, rng.uniform(0.01, 0.5), r))
    got = [kick_through(BALL, LAW, p, v, sw, t0, now, [r]) for p, v, sw, t0, now, r in cases]
    keep = [ok._may_hit(p, v, min(now - t0, ok.HORIZON), now - t0, r) for p, v, sw, t0, now, r in cases]
    monkeypatch.setattr(ok, "_may_hit", lambda *a: True)
    for (p, v, sw, t0, now, r), k, kept in zip(cases, got, keep):
        grid = kick_through(BALL, LAW, p, v, sw, t0, now, [r])
        assert (k is None) == (grid is None)
        if k is not None:
            hits += 1
            assert k.t == grid.t and np.array_equal(k.pos, grid.pos) and np.array_equal(k.vel, grid.vel)
        if not kept:
            dropped += 1
            assert grid is None
    assert hits > 20 and dropped > 40  # the cases test both sides of the bound
