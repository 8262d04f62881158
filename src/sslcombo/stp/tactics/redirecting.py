"""The receivers' tactics: position for a redirect or a one-touch shot, then redirect the ball.

B (and C, whose shot is a direct play at the goal) runs one ``stp.skills.redirect.Redirect``
skill from positioning to the kick: the skill's Step 1 (go to the spot, pre-aimed for the
expected pass) is the *position-for-redirect* / *position-for-shot* tactic, and its Steps 3-5
(meet the ball on time, turned so that the ball leaves towards the target, kick on contact) are
the *redirect* tactic (``ReceiveAndRedirect``; the skill is ``Redirect``). Both tactics share the skill instance (``RedirectCourse``), so the play
can switch tactics between its steps while the robot keeps one continuous behaviour.
*position-for-shot* (C, while the ball is still going to B) only holds the pre-aimed pose.
"""

from __future__ import annotations

import math
from typing import Callable

import numpy as np

from ...world.state import RobotState, WorldState
from ..play import Tactic, TacticOutput, TacticStatus
from ..skills.aim import aim_for_kick
from ..skills.base import SkillContext, heading_vector
from ..skills.move_to_pose import MoveToPose, MoveToPoseParams
from ..skills.redirect import Redirect, RedirectParams, RedirectState

Point = Callable[[WorldState], np.ndarray]  #: a point evaluated every frame

SETTLED_SPEED = 0.15  #: [m/s] a positioned robot moves slower than this
TURNED = 0.1  #: [rad] ... and is turned to within this of its redirect heading
PRE_AIM_REFRESH = 0.05  #: [s] the pre-aimed heading on the spot is recomputed this often


class Every:
    """``fn(world)`` recomputed at most every ``period`` [s] of world time (cached in between).

    For targets that change slowly (the goal aim point, a teammate's pre-aimed contact point):
    the skills re-aim every frame anyway, so a few frames of lag cost nothing and the geometry
    is not recomputed several times per tick.
    """

    def __init__(self, fn: Point, period: float) -> None:
        self.fn = fn
        self.period = period
        self._t = -math.inf
        self._value: np.ndarray | None = None

    def __call__(self, world: WorldState) -> np.ndarray:
        if self._value is None or world.time - self._t >= self.period or world.time < self._t:
            self._value = np.asarray(self.fn(world), dtype=float)
            self._t = world.time
        return self._value


class RedirectCourse:
    """One robot's redirect: the skill, its spot, its target and where the pass comes from.

    ``kick_speed`` [m/s] is added on contact; ``expected_pass_speed`` [m/s] is the speed the pass
    is expected to arrive with, for pre-aiming on the spot; ``face_passer``: face the pass instead
    (a robot that will receive the ball rather than kick it on). ``face_target`` and
    ``geometric_meeting``: the ``paper-2006`` AI's aim and meeting rule (``RedirectParams``).
    """

    def __init__(self, ctx: SkillContext, spot, target: Point, passer: Point, kick_speed: float, mode: str,
                 expected_pass_speed: float, face_passer: bool = False, *, face_target: bool = False,
                 geometric_meeting: bool = False) -> None:
        self.ctx = ctx
        self.spot = np.asarray(spot, dtype=float)
        self.target = target
        self.passer = passer
        self.kick_speed = min(float(kick_speed), ctx.profile.max_kick_speed)
        self.expected_pass_speed = max(float(expected_pass_speed), 0.3)
        self.skill = Redirect(ctx, RedirectParams(mode=mode, kick_speed=float(kick_speed),
                                                  expected_pass_speed=self.expected_pass_speed,
                                                  face_target=face_target, geometric_meeting=geometric_meeting))
        self.face_target = face_target
        self.face_passer = face_passer  #: pre-aim at the passer (to receive) instead of for the redirect
        self.ticked = False  #: the skill has run (before that, only the pre-aim is used)
        self._pre: tuple[float, float] | None = None  # (world time, pre-aim heading) of the last call

    def pre_heading(self, world: WorldState) -> float:
        """[rad] the heading on the spot that redirects the expected pass to the target."""
        if self._pre is not None and 0.0 <= world.time - self._pre[0] < PRE_AIM_REFRESH:
            return self._pre[1]
        src = np.asarray(self.passer(world), dtype=float)
        u = self.spot - src
        n = math.hypot(u[0], u[1])
        if self.face_passer and n > 1e-6:
            heading = math.atan2(-u[1], -u[0])
            self._pre = (world.time, heading)
            return heading
        v_in = u / n * self.expected_pass_speed if n > 1e-6 else np.zeros(2)
        d = np.asarray(self.target(world), dtype=float) - self.spot
        if math.hypot(d[0], d[1]) < 1e-6:
            d = u if n > 1e-6 else np.array([1.0, 0.0])
        if self.face_target:
            heading = math.atan2(d[1], d[0])
        else:
            heading = aim_for_kick(self.ctx.redirect, v_in, d, self.kick_speed).heading
        self._pre = (world.time, heading)
        return heading

    def contact_point(self, world: WorldState | None = None) -> np.ndarray:
        """[m] where the ball meets the kicker when the robot stands on its spot, pre-aimed."""
        aim = self.skill.aim
        if aim is not None:
            heading = aim.heading
        elif world is not None:
            heading = self.pre_heading(world)
        else:
            return self.spot
        return self.spot + self.ctx.contact_offset * heading_vector(heading)

    def tick(self, world: WorldState, robot: RobotState):
        self.ticked = True
        passer = self.passer(world) if self.skill.state in (RedirectState.POSITION, RedirectState.WAIT) else None
        return self.skill.tick(world, robot.robot_id, self.target(world), spot=self.spot, passer=passer)


def _turned(heading: float | None, robot: RobotState) -> bool:
    return heading is None or abs(math.remainder(heading - robot.theta, 2 * math.pi)) < TURNED


class PositionForRedirect(Tactic):
    """Go to the spot turned for the redirect and wait, kicker armed (succeeds once there).

    Runs the redirect skill's Step 1, so the robot reacts to the pass as soon as it comes.
    """

    name = "position-for-redirect"

    def __init__(self, course: RedirectCourse, name: str | None = None) -> None:
        self.course = course
        if name is not None:
            self.name = name

    def tick(self, world: WorldState, robot: RobotState) -> TacticOutput:
        out = self.course.tick(world, robot)
        state = self.course.skill.state
        aim = self.course.skill.aim
        settled = (state is RedirectState.WAIT and math.hypot(*robot.vel) < SETTLED_SPEED
                   and _turned(None if aim is None else aim.heading, robot))
        if state is RedirectState.MISSED:
            return TacticOutput(out.command, TacticStatus.FAILED, tuple(out.debug), "missed")
        return TacticOutput(out.command, TacticStatus.SUCCEEDED if settled else TacticStatus.RUNNING,
                            tuple(out.debug), out.status)


class PositionForShot(Tactic):
    """C's positioning before its pass comes: hold the spot turned for the one-touch shot.

    Drives to the pose only (no ball reaction), so a pass to someone else passing near C does
    not pull C off its spot; the redirect skill takes over in the ``ReceiveAndRedirect`` tactic.
    """

    name = "position-for-shot"

    def __init__(self, course: RedirectCourse) -> None:
        self.course = course
        self.move = MoveToPose(course.ctx, MoveToPoseParams(pos_tolerance=0.03, angle_tolerance=TURNED,
                                                            speed_tolerance=SETTLED_SPEED))

    def tick(self, world: WorldState, robot: RobotState) -> TacticOutput:
        self.course.skill.watch(world)  # the ball's roll before B's kick gives the spin that kick keeps
        heading = self.course.pre_heading(world)
        out = self.move.tick(world, robot.robot_id, self.course.spot, heading)
        return TacticOutput(out.command, TacticStatus.SUCCEEDED if out.done else TacticStatus.RUNNING,
                            tuple(out.debug), out.status)


class ReceiveAndRedirect(Tactic):
    """Meet the pass and kick it on to the target (succeeds on the kick, fails on a miss).

    Shown as "redirect" (or the name given, "shoot" for C's one-touch shot)."""

    name = "redirect"

    def __init__(self, course: RedirectCourse, name: str | None = None) -> None:
        self.course = course
        if name is not None:
            self.name = name

    def tick(self, world: WorldState, robot: RobotState) -> TacticOutput:
        out = self.course.tick(world, robot)
        state = self.course.skill.state
        if state is RedirectState.KICKED:
            return TacticOutput(out.command, TacticStatus.SUCCEEDED, tuple(out.debug), "kicked")
        if state is RedirectState.MISSED:
            return TacticOutput(out.command, TacticStatus.FAILED, tuple(out.debug), "missed")
        return TacticOutput(out.command, TacticStatus.RUNNING, tuple(out.debug), out.status)
