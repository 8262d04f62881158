"""What happens to the ball, as the simulator reports it: touches, goals, outs, and robot feedback.

``BallEvents`` keeps who touches the ball (per robot: touching now, the ball sensor felt it this
step; and the last robot that touched it, which an out or a goal names), records touch events,
asks the ``Referee`` (goal and out lines) at the end of a step, and builds the step's
``RobotFeedback``. Kicks are the kicker's (``sim.kicker``); it reports them here as the last touch.
"""

from __future__ import annotations

import numpy as np

from ..geometry.field import Field
from .observation import RobotFeedback, SimEvent
from .referee import Referee


class BallEvents:
    """The ball's contacts and lines of one simulator."""

    def __init__(self, keys: list[tuple[str, int]], field: Field, ball_radius: float) -> None:
        n = self.n = len(keys)
        self.keys = keys  #: robot index -> (team, robot_id)
        self.referee = Referee(field, ball_radius)
        self.touching = np.zeros(n, dtype=bool)  #: robot i touches the ball now
        self.face_seen = np.zeros(n, dtype=bool)  #: robot i's ball sensor felt the ball during this step
        self.face_dirty = False  #: face_seen has a True in it
        self.last_touch: tuple[str, int] | None = None  #: the last robot that touched or kicked the ball
        self.no_feedback = {k: RobotFeedback(False, False) for k in keys}
        self._inside_x = field.half_length  # inside these the referee has nothing to say (fast path)
        self._inside_y = field.half_width

    def ball_placed(self) -> None:
        """The ball was teleported: nothing touches it, the lines re-arm."""
        self.referee.reset()
        self.touching[:] = False
        self.last_touch = None

    def touch(self, t: float, i: int, detail: dict, events: list) -> None:
        """Robot i starts touching the ball at ``t`` [s] (``detail``: see docs/simulator.md)."""
        key = self.keys[i]
        events.append(SimEvent(t, "touch", key[0], key[1], detail))
        self.last_touch = key

    def end_step(self, cand: np.ndarray, t: float, x: float, y: float, events: list, kicked: set) -> dict:
        """The end of a step at ``t`` [s] with the ball at (x, y) [m]: only the robots the stepping
        watched (``cand``) can still be touching it; a goal or an out if one happens now; and the
        step's feedback ((team, robot_id) -> RobotFeedback; ``kicked``: robot indices whose kicker
        fired). The ball sensors start afresh for the next step."""
        touching = self.touching
        k = len(cand)
        if not k:
            touching[:] = False
        elif k < self.n:
            keep = np.zeros(self.n, dtype=bool)
            keep[cand] = True
            touching &= keep
        ref = self.referee
        if ref.status != "in" or abs(x) > self._inside_x or abs(y) > self._inside_y:
            ev = ref.check(float(x), float(y))
            if ev is not None:
                kind, detail = ev
                lt = self.last_touch
                detail["last_touch"] = list(lt) if lt else None
                if kind == "goal":
                    events.append(SimEvent(t, "goal", detail["scoring_team"], None, detail))
                else:
                    events.append(SimEvent(t, "out", lt[0] if lt else None, lt[1] if lt else None, detail))
        if not (kicked or self.face_dirty):
            return self.no_feedback
        feedback = dict(self.no_feedback)
        face_seen = self.face_seen
        for i in kicked | set(np.flatnonzero(face_seen).tolist()):
            feedback[self.keys[i]] = RobotFeedback(ball_contact=bool(face_seen[i]), kicked=i in kicked)
        if self.face_dirty:
            face_seen[:] = False
            self.face_dirty = False
        return feedback
