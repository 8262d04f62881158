"""Policies for the gym environments that are not learned: our hand-made skills, and two floors.

``HandMadePolicy`` is the 1-2-3 shoot's own B and C (``stp.tactics.redirecting``): B runs the
redirect skill (``RedirectCourse``: go to the spot pre-aimed, meet the pass, turn so the kick
sends it to C, kick on contact) towards C's contact point; in ``sslcombo/OneTwoThree-v0`` C holds
its spot pre-aimed for the shot (``PositionForShot``) until B has kicked, then runs the same skill
at the goal (``ReceiveAndRedirect`` as "shoot"), as ``stp.plays.attack.OneTwoThreePlay`` builds
them. It is called with the observation and the environment's ``view()`` (``core.AgentView``: our
world model's state, which the observation is made of, and what our AI believes; never the
simulator), and turns each command into the action that asks for it. Every policy here is
called ``policy(observation, view)``. ``StillPolicy`` stands still (the kicker stays armed: what a
pass that hits B's kicker does by itself); ``RandomPolicy`` samples the action space.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from ..frames import RobotCommand
from ..stp.evaluation import POST_MARGIN
from ..stp.plays.attack import AIM_REFRESH
from ..stp.skills.redirect import RedirectState
from ..stp.skills.shot_target import best_shot
from ..stp.tactics.redirecting import Every, PositionForShot, RedirectCourse
from . import observation as ob

POLICIES = ("hand-made", "still", "random")  #: names ``make_policy`` knows


class HandMadePolicy:
    """Our redirect skill as a policy of a gym environment (see the module docstring)."""

    def __init__(self, env) -> None:
        p = env.unwrapped.profile
        self.limits = (p.max_speed, p.max_angular_speed)  #: [m/s], [rad/s]: an action's 1
        self._episode = None

    def _begin(self, v) -> None:
        ctx, params = v.skill, v.params
        ball = ctx.ball
        b_spot, c_spot = np.array(v.layout.b), np.array(v.layout.c)
        arrive_b = float(ball.speed_after_distance(params.pass_speed, float(np.hypot(*(b_spot - np.array(v.ball_start))))))
        self.c = None
        if "C" in v.roles:
            r = ctx.profile.radius + ball.radius

            def goal(w):
                obs = np.asarray([o.pos for o in w.theirs], dtype=float).reshape(-1, 2)
                return best_shot(w.field, c_spot, obs, r, POST_MARGIN).point

            self.c = RedirectCourse(ctx, c_spot, Every(goal, AIM_REFRESH), lambda w: b_spot, params.shot_speed,
                                    params.c_control, max(params.redirect_speed, 0.5))
            self.c_hold = PositionForShot(self.c)
            target = Every(self.c.contact_point, AIM_REFRESH)
        else:
            offset, c_id = ctx.contact_offset, v.ids["C"]

            def target(w):  # C stands still, facing B: its kicker as our world model sees it
                p = ob.contact_point(w.our(c_id), offset)
                return c_spot if p is None else p
        self.b = RedirectCourse(ctx, b_spot, target, lambda w: np.asarray(w.ball.pos, dtype=float),
                                params.redirect_speed, params.b_control, arrive_b)
        self._episode = v.episode

    def _action(self, c: RobotCommand) -> list[float]:
        v, w = self.limits
        return [c.forward / v, c.left / v, c.angular / w]

    def __call__(self, observation, view) -> np.ndarray:
        if self._episode != view.episode:
            self._begin(view)
        w = view.world
        out = []
        for role in view.roles:
            robot = w.our(view.ids[role])
            if robot is None:
                out += [0.0, 0.0, 0.0]
                continue
            if role == "B":
                cmd = self.b.tick(w, robot).command
            elif self.b.skill.state in (RedirectState.KICKED, RedirectState.MISSED):
                cmd = self.c.tick(w, robot).command
            else:
                cmd = self.c_hold.tick(w, robot).command
            out += self._action(cmd)
        return np.clip(np.asarray(out, dtype=np.float32), -1.0, 1.0)


class StillPolicy:
    """Every commanded robot stands still, kicker armed."""

    def __init__(self, env) -> None:
        self.shape = env.action_space.shape

    def __call__(self, observation, view=None) -> np.ndarray:
        return np.zeros(self.shape, dtype=np.float32)


class RandomPolicy:
    """Uniform random actions from the environment's action space (seeded with it)."""

    def __init__(self, env) -> None:
        self.space = env.action_space

    def __call__(self, observation, view=None) -> np.ndarray:
        return self.space.sample()


def make_policy(name: str, env):
    """The policy ``name`` (one of ``POLICIES``) for ``env``."""
    table = {"hand-made": HandMadePolicy, "still": StillPolicy, "random": RandomPolicy}
    if name not in table:
        raise ConfigError(f"unknown policy {name!r}; expected one of {list(POLICIES)} or a trained model's .zip")
    return table[name](env)
