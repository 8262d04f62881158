"""The environments' referee for the redirect: did B's kick send the ball within C's reach?

Judged on the simulator's truth, as ``runner.outcome.EpisodeReferee`` judges an episode: the
reward is the environment's, never part of what the agent observes. After B's kick, the ball
*crosses C's line* when its centre passes the line through C's contact point (the ball's centre
touching the middle of C's kicker face) perpendicular to the direction from where B kicked the
ball to that point, or when it touches C first (its side, say). The crossing is *within C's reach* when its distance along that line from the
contact point is at most ``reach(t)``: half of C's kicker face, plus how far C gets from rest (its
acceleration and speed limit) in the ball's flight time ``t`` from B's kick less a reaction time.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from ..profiles import RobotProfile

REACTION = 0.1  #: [s] C sees B's kick this late (vision delay and filtering) before it can move


def reach(profile: RobotProfile, flight: float) -> float:
    """[m] how far off its contact point C still meets a ball that flew ``flight`` [s] from B's kick."""
    half_face = math.sqrt(max(profile.radius ** 2 - profile.kicker_offset ** 2, 0.0))
    t = max(float(flight) - REACTION, 0.0)
    a, v = profile.acceleration, profile.max_speed
    t_top = v / a
    moved = 0.5 * a * t * t if t <= t_top else v * t - 0.5 * v * t_top
    return half_face + moved


@dataclass(slots=True)
class Crossing:
    """Watches the ball after B's kick until it crosses C's line; ``result`` is then set."""

    kick_t: float  #: [s] B's kick
    kick_pos: np.ndarray  #: [m] the ball where B kicked it
    profile: RobotProfile  #: C's (the nominal profile: what C's reach is judged with)
    result: bool | None = None  #: True: within C's reach; False: outside it
    offset: float | None = None  #: [m] the crossing's distance from C's contact point
    _prev: float | None = None  #: the ball's signed distance to the line at the last step [m]
    _prev_pos: np.ndarray | None = None

    def observe(self, t: float, ball: np.ndarray, contact: np.ndarray, touched: bool = False) -> bool | None:
        """The ball at ``t`` [s], C's contact point now, and whether the ball touched C this step;
        the verdict once the ball crossed."""
        if self.result is not None:
            return self.result
        u = np.asarray(contact, dtype=float) - self.kick_pos
        n = float(np.hypot(*u))
        if n < 1e-6:
            return None
        u = u / n
        ball = np.asarray(ball, dtype=float)
        s = float((ball - contact) @ u)
        crossed = self._prev is not None and self._prev < 0.0 <= s
        if crossed or touched:
            p = ball
            if crossed:
                f = self._prev / (self._prev - s)  # where between the two steps it crossed
                p = self._prev_pos + f * (ball - self._prev_pos)
            self.offset = abs(float((p - contact) @ np.array([-u[1], u[0]])))
            self.result = self.offset <= reach(self.profile, t - self.kick_t)
        self._prev, self._prev_pos = s, ball.copy()
        return self.result


def cos_to(v, frm, to) -> float:
    """cos of the angle between velocity ``v`` and the direction ``frm`` -> ``to`` (0 when either is nil)."""
    v = np.asarray(v, dtype=float)
    d = np.asarray(to, dtype=float) - np.asarray(frm, dtype=float)
    nv, nd = float(np.hypot(*v)), float(np.hypot(*d))
    if nv < 1e-9 or nd < 1e-9:
        return 0.0
    return float(v @ d) / (nv * nd)
