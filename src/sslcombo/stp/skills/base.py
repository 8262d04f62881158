"""What every skill shares: the context it runs in, the output it returns, and small helpers.

A skill (CMDragons' vocabulary) is a one-robot primitive that runs every frame: it reads the
filtered ``WorldState`` and returns a ``SkillOutput`` -- one ``RobotCommand``, the debug shapes
of this frame (``sslcombo.debug``) and whether it is done. Positions are in our team's frame
(we attack +x), SI units.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from ...errors import ConfigError, InputError
from ...frames import TEAMS, KickMode, RobotCommand
from ...kick_model import RedirectModel
from ...profiles import RobotProfile
from ...world.ball_model import TwoPhaseBall
from ...world.state import RobotState, WorldState


@dataclass(frozen=True, slots=True)
class SkillContext:
    """What a skill needs to know about the robot it drives and the world it runs in."""

    profile: RobotProfile  #: our robots' profile (limits, kicker offset, max kick)
    ball: TwoPhaseBall  #: the ball model the AI predicts with
    team: str = "blue"  #: our team's colour, written into every command
    dt: float = 0.01  #: [s] control period: how long a command is applied
    redirect: RedirectModel = field(default_factory=RedirectModel)  #: kick-on-moving-ball model
    corridor: float = 0.35  #: [m] obstacles farther than this from a robot's way are not avoided (2 radii + margin)

    def __post_init__(self) -> None:
        if self.team not in TEAMS:
            raise ConfigError(f"skill context team must be one of {TEAMS}, got {self.team!r}")
        if not (isinstance(self.dt, (int, float)) and math.isfinite(self.dt) and self.dt > 0):
            raise ConfigError(f"skill context dt must be a finite number of seconds > 0, got {self.dt!r}")
        if not (isinstance(self.corridor, (int, float)) and math.isfinite(self.corridor) and self.corridor > 0):
            raise ConfigError(f"skill context corridor must be a finite number of metres > 0, got {self.corridor!r}")

    @property
    def contact_offset(self) -> float:
        """[m] distance from a robot's centre to the ball's centre when the ball touches the kicker."""
        return self.profile.kicker_offset + self.ball.radius

    def loop_time(self, world: WorldState, robot: RobotState) -> float:
        """[s] the perception-action loop of ``robot`` as the AI knows it: how old its vision is
        (``WorldState.vision_age``, the world model's estimate: latency plus frame spacing), plus
        one control period (``dt``: a decision waits for the next tick), plus, with the world
        model's response model (``RobotState.control``: calibrated or nominal), the radio delay
        and the drive's first-order lag. A correction of the plan made now shows in the robot's
        motion, seen by vision, no sooner than this."""
        c = robot.control
        return float(world.vision_age) + self.dt + (c.lead + c.time_constant if c is not None else 0.0)


@dataclass(frozen=True, slots=True)
class SkillOutput:
    """One frame of a skill."""

    command: RobotCommand  #: what the robot does during the next control period
    debug: list  #: ``sslcombo.debug`` shapes (Line, Point, Path, Circle) for this frame
    done: bool  #: the skill has finished (successfully or not: see ``status``)
    status: str = ""  #: the state machine's state name, e.g. "intercept", "kicked", "missed"
    info: dict = field(default_factory=dict)  #: skill-specific results (e.g. "meeting", "aim", "shot")


def require_point(name: str, p) -> np.ndarray:
    """``p`` as a finite float array of shape (2,), or InputError naming it."""
    try:
        a = np.asarray(p, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"{name} must be a point (x, y) in metres, got {p!r}") from exc
    if a.shape != (2,) or not (math.isfinite(a[0]) and math.isfinite(a[1])):
        raise InputError(f"{name} must be a finite point (x, y) in metres, got {p!r}")
    return a


def wrap_angle(a: float) -> float:
    """``a`` [rad] wrapped into [-pi, pi)."""
    return (a + math.pi) % (2.0 * math.pi) - math.pi


def heading_vector(theta: float) -> np.ndarray:
    """Unit vector of heading ``theta`` [rad]."""
    return np.array([math.cos(theta), math.sin(theta)])


def as_tuple(p) -> tuple[float, float]:
    """A point as a plain (x, y) tuple of floats, for debug shapes."""
    return (float(p[0]), float(p[1]))


def command(ctx: SkillContext, robot_id: int, velocity=(0.0, 0.0, 0.0), *, kick_speed: float = 0.0,
            kick_mode: KickMode = KickMode.NONE, dribbler: float = 0.0) -> RobotCommand:
    """A ``RobotCommand`` from local ``velocity`` = (forward [m/s], left [m/s], angular [rad/s])."""
    forward, left, angular = velocity
    return RobotCommand(team=ctx.team, robot_id=int(robot_id), forward=float(forward), left=float(left),
                        angular=float(angular), kick_speed=float(kick_speed), kick_mode=kick_mode,
                        dribbler=float(dribbler))


def stop(ctx: SkillContext, robot_id: int, status: str, debug=(), done: bool = False) -> SkillOutput:
    """Stand still: the output of a skill that cannot act this frame (e.g. its robot is not seen)."""
    return SkillOutput(command(ctx, robot_id), list(debug), done, status)


def find_robot(world: WorldState, robot_id: int) -> RobotState | None:
    """Our robot ``robot_id`` in ``world``, or None when the world model does not track it."""
    if not isinstance(robot_id, (int, np.integer)) or isinstance(robot_id, bool):
        raise InputError(f"robot_id must be an int, got {robot_id!r}")
    return world.our(int(robot_id))


def obstacle_points(world: WorldState, robot_id: int) -> np.ndarray:
    """Positions [m] (M, 2) of every robot but ``robot_id`` of ours: what blocks lines and paths."""
    pts = [r.pos for r in world.theirs] + [r.pos for r in world.ours if r.robot_id != robot_id]
    if not pts:
        return np.zeros((0, 2))
    return np.asarray(pts, dtype=float).reshape(-1, 2)


def segment_distances(points: np.ndarray, a: np.ndarray, b: np.ndarray) -> np.ndarray:
    """Distance [m] of each of ``points`` (M, 2) to each segment a->b; a, b (K, 2) or (2,).

    Returns (K, M) (or (M,) for single segments). Vectorised over segments and points.
    """
    points = np.asarray(points, dtype=float)
    a = np.asarray(a, dtype=float)
    b = np.asarray(b, dtype=float)
    ab = b - a  # (..., 2)
    ap = points[None, :, :] - a[..., None, :] if a.ndim == 2 else points - a
    if a.ndim == 2:
        ab_ = ab[:, None, :]
    else:
        ab_ = ab
    den = np.maximum(np.sum(ab_ * ab_, axis=-1), 1e-18)
    t = np.clip(np.sum(ap * ab_, axis=-1) / den, 0.0, 1.0)
    closest = ap - t[..., None] * ab_
    return np.hypot(closest[..., 0], closest[..., 1])
