"""``sslcombo/Redirect-v0``: robot B meets a pass from A and kicks it on, one touch, to C.

One robot commanded (B); A passes (scripted, ``gym.core``); C stands still facing B, its kicker
off. The episode ends when the ball, after B's kick, crosses C's line (``gym.judge``): within
C's reach is a success (reward 1), outside it a failure; or when the runner's referee ends it
(ball out, stopped, in a goal: failures; the timeout truncates). With ``shaping`` the reward
adds ``core.W_APPROACH`` per metre the ball comes closer to B's kicker before B's kick and,
once, ``core.W_AIM`` x the cosine of B's kick's direction error towards C's kicker.

Observation (``gym.observation``): B's features (target: C's contact point, other: A) and the
global ones, all from our world model.
"""

from __future__ import annotations

from .core import PlayEnv
from . import observation as ob
from .layout import draw_redirect


class RedirectEnv(PlayEnv):
    """B's one-touch redirect towards C, on a plant the AI does not know (see the module docstring)."""

    roles = ("B",)
    default_timeout = 5.0

    def draw_layout(self, fld, rng):
        return draw_redirect(fld, rng, self.ranges)

    def observe(self):
        w, p = self.world, self.profile
        a = self.robot("A")
        target = ob.contact_point(self.robot("C"), self.skill_context.contact_offset)
        return ob.vector([ob.robot_features(w, self.robot("B"), target, None if a is None else a.pos, p.max_speed,
                                            p.max_angular_speed),
                          ob.global_features(w, self._t, self.timeout)])

    def judge(self, truth):
        r, crossed = self.redirect_terms(truth)
        return r + (1.0 if crossed else 0.0), crossed
