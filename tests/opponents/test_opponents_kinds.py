"""The opponents' behaviours on the simulator, seen through their own (yellow) world model."""

from __future__ import annotations

import math

import numpy as np
import pytest

from sslcombo.errors import ConfigError
from sslcombo.geometry.field import load_field
from sslcombo.opponents.team import KINDS, OpponentTeam
from sslcombo.profiles import load_robot_profile, load_vision_profile
from sslcombo.scenario import OPPONENT_KINDS
from sslcombo.sim.config import RobotSpec, SimConfig
from sslcombo.sim.simulator import Simulator
from sslcombo.world.ball_model import load_ball
from sslcombo.world.model import WorldModel

FIELD = load_field("f180-2006")
PROFILE = load_robot_profile("cmrd2006")
BALL = load_ball()


def loop(kinds, homes, ball, ball_vel=(0.0, 0.0), seconds=1.5, seed=0):
    """Run yellow opponents (attacking -x in the world) against a free ball; returns
    (final truth, events, team)."""
    cfg = SimConfig(field=FIELD, vision=load_vision_profile("realistic"), ball=BALL)
    specs = [RobotSpec("yellow", i, PROFILE) for i in range(len(kinds))]
    sim = Simulator(cfg, specs, np.random.default_rng(seed))
    sim.arrange({("yellow", i): (h[0], h[1], math.pi) for i, h in enumerate(homes)}, ball=(*ball, *ball_vel))
    team = OpponentTeam(FIELD, PROFILE, BALL, kinds, homes, team="yellow", world_attacks_positive_x=False)
    wm = WorldModel(FIELD, BALL, our_team="yellow", attack_positive_x=False)
    cmds, events, obs = [], [], None
    for _ in range(int(seconds / cfg.control_dt)):
        obs = sim.step(cmds)
        events.extend(obs.events)
        for f in obs.frames:
            wm.update(f)
        out = team.tick(wm.state(obs.time) if team.needs_world else None, obs.time)
        wm.command_sent(out.commands, obs.time)
        cmds = list(out.commands)
    return obs.truth, events, team


def test_kinds_match_the_scenario_format_and_bad_kinds_are_refused():
    assert set(KINDS) == set(OPPONENT_KINDS)
    with pytest.raises(ConfigError, match="unknown opponent kind"):
        OpponentTeam(FIELD, PROFILE, BALL, ["ghost"], [(0.0, 0.0)])
    with pytest.raises(ConfigError, match="start spots"):
        OpponentTeam(FIELD, PROFILE, BALL, ["stationary"], [])


def test_stationary_opponents_stand_still_without_a_world():
    team = OpponentTeam(FIELD, PROFILE, BALL, ["stationary-goalie", "stationary"], [(2.33, 0.0), (1.0, 0.5)])
    assert not team.needs_world
    out = team.tick(None)
    assert [(c.team, c.robot_id, c.forward, c.left, c.angular) for c in out.commands] == [
        ("yellow", 0, 0.0, 0.0, 0.0), ("yellow", 1, 0.0, 0.0, 0.0)]
    truth, _, _ = loop(["stationary-goalie"], [(2.33, 0.0)], ball=(1.0, 0.6))
    assert np.hypot(*(truth.robots[("yellow", 0)].pos - [2.33, 0.0])) < 0.005


@pytest.mark.parametrize("side", [1.0, -1.0])
def test_the_active_goalie_stays_between_the_ball_and_its_goal(side):
    truth, _, team = loop(["active-goalie"], [(2.30, 0.0)], ball=(1.2, 0.8 * side))
    g = truth.robots[("yellow", 0)].pos
    ball = truth.ball_pos
    goal = np.array([FIELD.half_length, 0.0])
    assert side * g[1] > 0.03 and abs(g[1]) <= FIELD.goal_width / 2  # moved towards the ball, inside the mouth
    assert FIELD.half_length - 0.2 < g[0] < FIELD.half_length  # on its line in front of the goal
    to_ball = ball - goal
    off = abs(to_ball[0] * (g - goal)[1] - to_ball[1] * (g - goal)[0]) / np.hypot(*to_ball)
    assert off < 0.03  # on the line from the goal centre to the ball
    assert team.tick(None).tactics == {0: "unseen"}


def test_the_interceptor_cuts_a_pass_that_a_stationary_robot_lets_through():
    pass_ = dict(ball=(-1.2, 0.0), ball_vel=(2.2, 0.0), seconds=1.6)
    home = [(0.2, 0.45)]  # 0.45 m off the ball's line
    _, events, _ = loop(["interceptor"], home, **pass_)
    assert any(e.kind in ("touch", "kick") and e.team == "yellow" for e in events)
    _, events, _ = loop(["stationary"], home, **pass_)
    assert not any(e.kind in ("touch", "kick") and e.team == "yellow" for e in events)
