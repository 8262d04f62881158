"""Referee essentials: a goal (ball fully over the goal line between the posts) and the ball leaving the field.

Each is reported once, when it happens; the referee re-arms when the ball is back inside the
field lines or is placed. Blue attacks +x: a ball in the goal at x = +length/2 is a goal for blue.
"""

from __future__ import annotations

from ..geometry.field import Field


class Referee:
    """Watches the ball; returns (kind, detail) when a goal or an out happens."""

    def __init__(self, field: Field, ball_radius: float) -> None:
        self.field = field
        self.r = ball_radius
        self.status = "in"  #: "in", "goal" or "out"
        # the lines, read once: ``check`` runs every step while the ball is outside them
        self._hl, self._hw, self._half_goal = field.half_length, field.half_width, field.goal_width / 2

    def reset(self) -> None:
        self.status = "in"

    def check(self, x: float, y: float) -> tuple[str, dict] | None:
        """The event the ball at (x, y) [m] causes now, or None."""
        r = self.r
        hl, hw = self._hl, self._hw
        if self.status != "in":
            if abs(x) <= hl and abs(y) <= hw:
                self.status = "in"
            return None
        if abs(x) > hl + r and abs(y) < self._half_goal:
            self.status = "goal"
            side = "+x" if x > 0 else "-x"
            return "goal", {"side": side, "scoring_team": "blue" if x > 0 else "yellow", "pos": [x, y]}
        if abs(x) > hl + r or abs(y) > hw + r:
            self.status = "out"
            line = "goal line" if abs(x) > hl + r else "touch line"
            return "out", {"line": line, "pos": [x, y]}
        return None
