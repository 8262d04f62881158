"""Shoot scores past a keeper, Receive stops a pass, and the skills' contracts (simulator loop).

Stated figures: every shot from 0.9-1.5 m with a stationary keeper scores within 5 s of
start; every received pass (2 m, arriving at 1 m/s) ends RECEIVED with the ball within 3 cm of
the kicker face and slower than 0.3 m/s; a pass arriving at 1.8 m/s from the side of the goal,
received and then shot with ``PivotShot`` (turning about 150 deg round the ball), scores, the ball
never at rest away from the kicker face (the referee's "held", 3 cm) for the referee's
``STOP_TIME`` in between.
"""

import json
import math

import numpy as np
import pytest

from sslcombo.errors import ConfigError, InputError
from sslcombo.frames import RobotCommand
from sslcombo.runner.outcome import HELD_REACH, STOP_SPEED, STOP_TIME
from sslcombo.stp.skills import (MoveToPose, PassToPoint, Receive, Redirect, RedirectParams, Shoot,
                                 SkillContext)
from sslcombo.stp.skills.pivot_shot import PivotParams, PivotShot


@pytest.mark.parametrize("seed", range(3))
def test_shoot_scores_past_a_stationary_keeper(skill_loop, seed):
    rng = np.random.default_rng(seed)
    ball = np.array([rng.uniform(0.8, 1.4), rng.uniform(-0.6, 0.6)])
    keeper = (2.3, float(rng.uniform(-0.15, 0.15)), math.pi)
    loop = skill_loop.build({0: (ball[0] - 0.4, ball[1] + 0.2, 0.0)}, {0: keeper}, ball=ball, seed=seed)
    skill = Shoot(loop.ctx)
    aim = None
    for _ in range(500):
        out = skill.tick(loop.world, 0)
        if out.status == "kick" and aim is None:
            aim = out.info["shot"]
        loop.step([out.command, RobotCommand("yellow", 0)])
        if any(e.kind in ("goal", "out") for e in loop.events):
            break
    goals = [e for e in loop.events if e.kind == "goal"]
    assert goals and goals[0].team == "blue", [e.kind for e in loop.events]
    assert aim.open and abs(aim.point[1] - keeper[1]) > 0.09  # aimed beside the keeper, into an open interval
    assert aim.interval[0] < math.atan2(aim.point[1] - aim.origin[1], aim.point[0] - aim.origin[0]) < aim.interval[1]


@pytest.mark.parametrize("seed", range(3))
def test_receive_stops_a_pass_at_the_kicker(skill_loop, seed):
    y = 0.1 * seed
    loop = skill_loop.build({0: (-1.3, 0.0, 0.0), 1: (0.8, y, math.pi)}, ball=(-1.0, 0.0), seed=seed)
    passer, receiver = PassToPoint(loop.ctx), Receive(loop.ctx)
    passed = False
    for _ in range(500):
        w = loop.world
        cmd_a = RobotCommand("blue", 0)
        if not passed:
            out_a = passer.tick(w, 0, np.array([0.7, y]), arrival_speed=1.0)
            passed, cmd_a = out_a.done, out_a.command
        out_b = receiver.tick(w, 1)
        loop.step([cmd_a, out_b.command])
        if out_b.done:
            break
    assert out_b.status == "received"
    tr = loop.truths[-1]
    rb = tr.robots[("blue", 1)]
    gap = np.linalg.norm(tr.ball_pos - rb.pos) - loop.ctx.contact_offset
    assert gap < 0.03 and np.hypot(*(tr.ball_vel - rb.vel)) < 0.3


def test_receive_then_pivot_shot_scores_holding_the_ball(skill_loop):
    loop = skill_loop.build({0: (0.3, 1.2, 0.0), 1: (1.2, 0.2, 2.0)}, {0: (2.3, 0.0, math.pi)}, ball=(0.5, 1.1),
                            seed=4)
    passer, receiver, shot = PassToPoint(loop.ctx), Receive(loop.ctx), PivotShot(loop.ctx, 4.0)
    passed, received, away, alone_since = False, False, None, None
    for k in range(900):
        w = loop.world
        cmd_a = RobotCommand("blue", 0)
        if not passed:
            out_a = passer.tick(w, 0, np.array([1.15, 0.28]), arrival_speed=1.8)
            passed, cmd_a = out_a.done, out_a.command
        out_b = shot.tick(w, 1) if received else receiver.tick(w, 1)
        received = received or out_b.status == "received"
        loop.step([cmd_a, out_b.command, RobotCommand("yellow", 0)])
        tr = loop.truths[-1]
        rb = tr.robots[("blue", 1)]
        if received and away is None:
            rest = np.asarray(rb.pos) + (loop.ctx.contact_offset) * np.array([math.cos(rb.theta), math.sin(rb.theta)])
            alone = np.hypot(*tr.ball_vel) < STOP_SPEED and np.hypot(*(tr.ball_pos - rest)) >= HELD_REACH
            alone_since = (alone_since if alone_since is not None else tr.time) if alone else None
            assert alone_since is None or tr.time - alone_since < STOP_TIME, f"ball left alone at {tr.time:.2f} s"
        if shot.state.value == "kicked":
            away = k
        if any(e.kind in ("goal", "out") for e in loop.events):
            break
    assert received and away is not None
    goals = [e for e in loop.events if e.kind == "goal"]
    assert goals and goals[0].team == "blue", [e.kind for e in loop.events]
    with pytest.raises(ConfigError, match="gap"):
        PivotParams(gap=0.0)


def test_debug_shapes_are_data_and_unseen_robots_stand_still(skill_loop):
    loop = skill_loop.build({0: (-1.0, 0.3, 0.0), 1: (0.5, 0.0, math.pi)}, ball=(-0.6, 0.3), seed=3)
    w = loop.world
    outs = [PassToPoint(loop.ctx).tick(w, 0, np.array([0.4, 0.0]), arrival_speed=1.0),
            Redirect(loop.ctx).tick(w, 1, loop.sim.field.their_goal),
            Shoot(loop.ctx).tick(w, 0), Receive(loop.ctx).tick(w, 1),
            MoveToPose(loop.ctx).tick(w, 1, np.array([0.0, 0.0]), 0.0)]
    for out in outs:
        assert out.debug or out.status in ("wait", "moving", "reached")
        json.dumps([s.to_dict() for s in out.debug])  # plain data for the viewer and recordings
    gone = MoveToPose(loop.ctx).tick(w, 7, np.array([0.0, 0.0]), 0.0)  # robot 7 is not tracked
    assert not gone.done and gone.status == "robot not seen"
    assert (gone.command.forward, gone.command.left, gone.command.angular) == (0.0, 0.0, 0.0)


def test_bad_parameters_and_inputs_are_named(skill_loop):
    with pytest.raises(ConfigError, match="not both"):
        RedirectParams(kick_speed=2.0, arrival_speed=1.0)
    with pytest.raises(ConfigError, match="control mode"):
        RedirectParams(mode="sideways")
    with pytest.raises(ConfigError, match="team"):
        SkillContext(None, None, team="red")  # type: ignore[arg-type]
    loop = skill_loop.build({0: (-1.0, 0.3, 0.0)}, ball=(-0.6, 0.3), seed=0)
    with pytest.raises(InputError, match="pass target"):
        PassToPoint(loop.ctx).tick(loop.world, 0, np.array([math.nan, 0.0]), arrival_speed=1.0)
    with pytest.raises(InputError, match="where the ball is"):
        PassToPoint(loop.ctx).tick(loop.world, 0, loop.world.ball.pos.copy(), arrival_speed=1.0)
    with pytest.raises(InputError, match="theta"):
        MoveToPose(loop.ctx).tick(loop.world, 0, np.zeros(2), math.inf)


def test_same_seed_same_commands(skill_loop):
    def run():
        loop = skill_loop.build({0: (-1.3, 0.0, 0.0)}, ball=(-1.0, 0.0), seed=11)
        skill, cmds = PassToPoint(loop.ctx), []
        for _ in range(120):
            out = skill.tick(loop.world, 0, np.array([0.5, 0.4]), arrival_speed=1.0)
            cmds.append(out.command)
            loop.step([out.command])
        return cmds, loop.truths[-1].ball_pos.copy()

    (a, pa), (b, pb) = run(), run()
    assert a == b and np.array_equal(pa, pb)
