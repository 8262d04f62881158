"""``sslcombo/OneTwoThree-v0``: the whole 1-2-3 shoot, A scripted, B and C the agent's, against a keeper.

Two robots commanded (B, then C: six action entries); A passes (scripted, ``gym.core``); the
keeper is the opponents' stationary or active goalkeeper (``keeper="stationary"`` or
``"active"``). The runner's referee ends the episode: a goal from C's kick is a success
(reward 1); a goal from anyone else, an interception, a save, the ball out or stopped are
failures; the timeout truncates. With ``shaping`` the reward adds B's terms of
``sslcombo/Redirect-v0``, ``W_REACH`` once when B's redirect crosses C's line within C's reach,
and, once, ``core.W_AIM`` x the cosine of C's kick's direction error towards the goal centre.

Observation (``gym.observation``): B's features (target: C's contact point, other: A), C's
(target: the centre of the goal we attack, other: the keeper) and the global ones, all from our
world model.
"""

from __future__ import annotations

import numpy as np

from ..errors import ConfigError
from . import observation as ob
from .core import PlayEnv
from .layout import draw_123

KEEPERS = ("stationary", "active")
W_REACH = 0.3  #: shaping: B's redirect crossed C's line within C's reach


class OneTwoThreeEnv(PlayEnv):
    """The 1-2-3 shoot with B and C learned (see the module docstring)."""

    roles = ("B", "C")
    default_timeout = 6.0

    def __init__(self, *, keeper: str = "stationary", **options) -> None:
        if keeper not in KEEPERS:
            raise ConfigError(f"keeper must be one of {list(KEEPERS)}, got {keeper!r}")
        self.keeper_kind = keeper
        super().__init__(**options)

    def opponents(self, fld):
        return (self.keeper(fld, f"{self.keeper_kind}-goalie"),)

    def draw_layout(self, fld, rng):
        return draw_123(fld, rng, self.ranges)

    def begin(self) -> None:
        self._reached = False
        self._c_kick_at = None

    def observe(self):
        w, p = self.world, self.profile
        a = self.robot("A")
        keeper = w.theirs[0].pos if w.theirs else None
        b = ob.robot_features(w, self.robot("B"), ob.contact_point(self.robot("C"), self.skill_context.contact_offset),
                              None if a is None else a.pos, p.max_speed, p.max_angular_speed)
        c = ob.robot_features(w, self.robot("C"), w.field.their_goal, keeper, p.max_speed, p.max_angular_speed)
        return ob.vector([b, c, ob.global_features(w, self._t, self.timeout)])

    def judge(self, truth):
        r, crossed = self.redirect_terms(truth)
        if crossed and not self._reached:
            self._reached = True
            r += W_REACH if self.shaping else 0.0
        if self._c_kick_at is None and self.kick_of("C") is not None:
            self._c_kick_at = np.asarray(truth.ball_pos, dtype=float).copy()
        if self._c_kick_at is not None:
            r += self.aim_term("C", self._c_kick_at, self.scenario.field.their_goal)
        v = self.referee.verdict
        if v is not None and v.failure is None:
            r += 1.0
        return r, None

