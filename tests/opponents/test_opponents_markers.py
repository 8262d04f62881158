"""The man-marker and the pass-line blocker: where they wait, whom they pick, and that they get there."""

from __future__ import annotations

import math

import numpy as np

from sslcombo.geometry.field import load_field
from sslcombo.opponents.team import OpponentTeam
from sslcombo.profiles import load_robot_profile, load_vision_profile
from sslcombo.sim.config import RobotSpec, SimConfig
from sslcombo.sim.simulator import Simulator
from sslcombo.stp.skills.base import SkillContext
from sslcombo.stp.tactics.defending import ManMark, PassBlock, receivers
from sslcombo.world.ball_model import load_ball
from sslcombo.world.model import WorldModel
from sslcombo.world.state import BallState, RobotState, WorldState

FIELD = load_field("div-b")
MODERN = load_robot_profile("modern")
BALL = load_ball()
CTX = SkillContext(MODERN, BALL, "yellow", 0.01)


def world(defender, attackers: dict, ball, ball_vel=(0.0, 0.0)) -> WorldState:
    """The defender's own frame: it is ``ours`` (id 0), the attackers are ``theirs``; it defends -x."""
    mk = lambda i, p, mine: RobotState(i, mine, np.array(p, dtype=float), 0.0, np.zeros(2))  # noqa: E731
    return WorldState(0.0, FIELD, BallState(np.array(ball, dtype=float), np.array(ball_vel, dtype=float), True, 0.0),
                      (mk(0, defender, True),), tuple(mk(i, p, False) for i, p in attackers.items()))


# the ball holder (1) at the ball, receivers 2 (nearer the goal we defend, at -x) and 3
ATTACKERS = {1: (1.5, 0.0), 2: (-1.0, 1.0), 3: (0.5, -1.5)}
BALL_AT = (1.39, 0.0)


def test_receivers_leave_out_the_ball_holder_and_put_the_most_dangerous_first():
    assert [r.robot_id for r in receivers(world((0.0, 0.0), ATTACKERS, BALL_AT))] == [2, 3]


def test_the_man_marker_stands_close_to_its_receiver_on_the_side_of_the_ball_and_the_goal():
    w = world((0.0, 0.0), ATTACKERS, BALL_AT)
    for rank, rid in ((0, 2), (1, 3), (2, 2)):
        m = ManMark(CTX, home=(0.0, 0.0), rank=rank)
        m.tick(w, w.ours[0])
        r = np.array(ATTACKERS[rid])
        assert m.covered == rid and m.mode == "mark"
        assert abs(math.hypot(*(m.spot - r)) - m.mark_distance) < 1e-9
        assert (m.spot - r) @ (np.array(BALL_AT) - r) > 0  # between it and the ball ...
        assert (m.spot - r) @ (FIELD.our_goal - r) > 0  # ... and between it and our goal
    # it follows its receiver
    moved = {**ATTACKERS, 2: (-0.5, 2.0)}
    m = ManMark(CTX, home=(0.0, 0.0))
    w2 = world((0.0, 0.0), moved, BALL_AT)
    m.tick(w2, w2.ours[0])
    assert math.hypot(*(m.spot - np.array(moved[2]))) < m.mark_distance + 1e-9


def test_the_pass_blocker_stands_in_the_passing_lane():
    w = world((0.0, 0.0), ATTACKERS, BALL_AT)
    for rank, rid in ((0, 2), (1, 3)):
        b = PassBlock(CTX, home=(0.0, 0.0), rank=rank)
        b.tick(w, w.ours[0])
        ball, r = np.array(BALL_AT), np.array(ATTACKERS[rid])
        lane = r - ball
        rel = b.spot - ball
        t = rel @ lane / (lane @ lane)
        assert b.covered == rid
        assert abs(lane[0] * rel[1] - lane[1] * rel[0]) / np.hypot(*lane) < 1e-9  # on the line
        assert 0.0 < t < 1.0 and math.hypot(*rel) >= b.ball_gap - 1e-9  # between ball and receiver, off the ball
        assert abs(t - b.lane_share) < 1e-9


def test_both_go_for_a_moving_ball():
    # a pass from the holder towards receiver 3 that runs past the defender
    w = world((1.0, -0.3), ATTACKERS, BALL_AT, ball_vel=(-1.0, -1.6))
    for tactic in (ManMark(CTX, home=(0.0, 0.0)), PassBlock(CTX, home=(0.0, 0.0))):
        tactic.tick(w, w.ours[0])
        assert tactic.mode == "intercept"


def test_on_the_simulator_the_marker_and_the_blocker_reach_their_spots():
    cfg = SimConfig(field=FIELD, vision=load_vision_profile("realistic"), ball=BALL)
    # blue attackers in the world frame (blue attacks +x, the yellow defenders defend +x)
    blue = {0: (1.0, 0.0), 1: (2.5, 1.2), 2: (0.0, -1.5)}
    homes = [(1.5, -1.0), (2.0, 1.5)]
    specs = [RobotSpec("blue", i, MODERN) for i in blue] + [RobotSpec("yellow", i, MODERN) for i in range(2)]
    sim = Simulator(cfg, specs, np.random.default_rng(1))
    arrangement = {("blue", i): (*p, 0.0) for i, p in blue.items()}
    arrangement.update({("yellow", i): (*h, math.pi) for i, h in enumerate(homes)})
    sim.arrange(arrangement, ball=(1.11, 0.0, 0.0, 0.0))
    team = OpponentTeam(FIELD, MODERN, BALL, ["man-marker", "pass-blocker"], homes, team="yellow",
                        world_attacks_positive_x=False)
    wm = WorldModel(FIELD, BALL, our_team="yellow", attack_positive_x=False)
    cmds, obs = [], None
    for _ in range(150):
        obs = sim.step(cmds)
        for f in obs.frames:
            wm.update(f)
        out = team.tick(wm.state(obs.time), obs.time)
        wm.command_sent(out.commands, obs.time)
        cmds = list(out.commands)
    marker, blocker = team.tactics[0], team.tactics[1]
    assert marker.covered == 1 and blocker.covered == 1  # blue 1 is the receiver nearest yellow's goal (+x)
    for i, tactic in ((0, marker), (1, blocker)):
        at = obs.truth.robots[("yellow", i)].pos
        assert math.hypot(*(at - (-tactic.spot))) < 0.1, (i, at, -tactic.spot)  # its spot, in the world frame
