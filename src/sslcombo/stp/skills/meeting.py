"""Steps 3-4 of the direct play: where on the ball's path the redirecting robot meets the ball.

The two control modes of robot B in the paper (sec. 5.3) are two rules for that point:

``along-pass-line`` (the paper's first implementation): B moves back and forth on the pass
line. The meeting point is the *earliest* point of the predicted path that B's kicker can
reach in time (bang-bang arrival time plus ``margin`` no later than the ball; the search stops
a little beyond B itself, since the ball cannot pass through B), so B runs along the line to
meet the ball when Step 3 says it will be there -- forth when it can meet it earlier, back
when the ball comes faster than thought.

``nearest_meeting`` is the ``along-pass-line`` rule of the ``paper-2006`` AI (``meeting_rule =
"geometric"``): the point of the predicted path nearest B's kicker as it stands, with no model of
how fast B gets anywhere (B moves back and forth on the pass line as the prediction moves).

``perpendicular`` (the improvement, Fig. 10): B moves left and right on the line M through its
spot perpendicular to its kick line to the target, keeping its distance along the kick line.
The meeting point is where the path crosses M. Where the path runs (nearly) parallel to M --
a 90 degree redirect -- the crossing is ill-defined, so the point minimises
``w * (offset along the kick line)^2 + (offset along M)^2`` over the path, which is the
crossing when one exists and otherwise the point of the path nearest the spot, moving off M
only as much as the ball's path forces.
"""

from __future__ import annotations

import enum
import math
from dataclasses import dataclass

import numpy as np

from ...errors import ConfigError
from ...motion.bangbang import time_to_reach
from ...profiles import RobotProfile
from .ball_path import BallPath
from .meeting_kernel import meeting_crossing, meeting_goals


class ControlMode(enum.Enum):
    """How robot B moves to meet the ball (paper sec. 5.3)."""

    ALONG_PASS_LINE = "along-pass-line"
    PERPENDICULAR = "perpendicular"

    @classmethod
    def parse(cls, value: "ControlMode | str") -> "ControlMode":
        if isinstance(value, cls):
            return value
        for m in cls:
            if m.value == value:
                return m
        raise ConfigError(f"redirect control mode must be one of {[m.value for m in cls]}, got {value!r}")


@dataclass(frozen=True, slots=True)
class Meeting:
    """Where and when the ball is met."""

    s: float  #: [m] arc length along the ball path from the ball now
    ball_point: np.ndarray  #: [m] (2,) ball centre at contact
    t: float  #: [s] absolute time the ball gets there
    ball_vel: np.ndarray  #: [m/s] (2,) ball velocity there
    t_robot: float  #: [s] bang-bang time the robot needs from now (nan when not computed)

    @property
    def reachable(self) -> bool | None:
        """Whether the robot can be there in time (None when ``t_robot`` was not computed)."""
        return None if math.isnan(self.t_robot) else bool(self.t_robot <= self.t)


def _meeting(path: BallPath, s: float, t_robot: float = math.nan) -> Meeting:
    s = float(min(max(s, 0.0), path.length))
    speed = float(path.speed_at(s))
    return Meeting(s, path.point(s), float(path.time_at(s)), path.direction * speed, t_robot)


def perpendicular_meeting(path: BallPath, spot_contact, kick_dir, line_weight: float = 100.0) -> Meeting:
    """The meeting point of the ``perpendicular`` mode.

    ``spot_contact`` [m] (2,) is where the ball centre is at contact when B stands on its spot;
    ``kick_dir`` the unit kick line from there to the target; M is the line through
    ``spot_contact`` perpendicular to ``kick_dir``. ``line_weight`` [1] is ``w`` above.
    """
    h = np.asarray(spot_contact, dtype=float)
    k = np.asarray(kick_dir, dtype=float)
    m = np.array([-k[1], k[0]])
    r = path.origin - h
    d = path.direction
    rk, dk = float(r @ k), float(d @ k)
    rm, dm = float(r @ m), float(d @ m)
    s = -(line_weight * rk * dk + rm * dm) / (line_weight * dk * dk + dm * dm)
    return _meeting(path, s)


def nearest_meeting(path: BallPath, contact) -> Meeting:
    """The point of ``path`` nearest ``contact`` [m] (2,) (the ball's centre at B's kicker as B
    stands now), and when the ball gets there."""
    return _meeting(path, path.along(np.asarray(contact, dtype=float)))


def along_line_meeting(path: BallPath, robot_pos, robot_vel, centre_offset, profile: RobotProfile,
                       margin: float = 0.05, samples: int = 40, back_reach: float = 0.5,
                       tolerance: float = 0.02) -> Meeting:
    """The meeting point of the ``along-pass-line`` mode: the earliest reachable point of the path.

    The robot's centre must be at ``point - centre_offset`` (``centre_offset`` [m] (2,): from the
    centre to the ball at contact, along the planned heading). Reachable: bang-bang time
    (``motion.bangbang.time_to_reach``) to within ``tolerance`` [m] of it, plus ``margin`` [s],
    no later than the ball. The ball cannot pass through the robot, so only the path up to
    ``back_reach`` [m] beyond the point where the ball would meet the kicker of a robot that
    stays put is searched. The crossing is interpolated between ``samples`` points; if none is
    reachable, the least late point of that stretch. Compiled (``meeting_kernel``): the path is
    ``BallPath``'s straight two-phase line.
    """
    if samples < 2:
        raise ConfigError(f"along-pass-line samples must be >= 2, got {samples!r}")
    pos = np.asarray(robot_pos, dtype=float)
    off = np.asarray(centre_offset, dtype=float)
    s_stay = path.along(pos + off)
    s_end = min(path.length, max(s_stay + back_reach, 0.0))
    o, d = path.origin, path.direction
    s, goals, dist = meeting_goals(float(o[0]), float(o[1]), float(d[0]), float(d[1]), float(pos[0]), float(pos[1]),
                                   float(off[0]), float(off[1]), float(s_end), int(samples), float(tolerance))
    t_robot = time_to_reach(pos, robot_vel, goals, profile.max_speed, profile.acceleration, profile.braking)
    m = path.model
    sw = path.switch_speed
    s_x, tr = meeting_crossing(s, t_robot, dist, float(tolerance), float(margin), float(path.speed),
                               0.0 if sw is None else float(sw), sw is not None, float(m.k_switch),
                               float(m.acc_slide), float(m.acc_roll), float(path.t0))
    return _meeting(path, float(s_x), path.t0 + float(tr))
