"""Tracking control: replan the bang-bang trajectory every cycle and command its next velocity.

``drive`` plans, from the robot's filtered state, the synchronised bang-bang trajectory to the
target (or to a via point around obstacles, ``motion.avoidance``) and commands the velocity the
trajectory has one control period ``dt`` ahead: a robot whose drive follows velocity commands
within its acceleration limits then moves along the trajectory, and replanning from the measured
state each cycle closes the loop. The heading is driven the same way by a 1D bang-bang profile
on the wrapped angle error (``max_angular_speed``, ``angular_acceleration``). The world-frame
velocity is turned into the robot's frame at the heading it will have half-way through the
period, which cancels most of the drift of translating while turning.

Options:

* ``arrival_time`` [s from now]: lower the speed cap so the trajectory takes that long
  (as ``bangbang.vmax_for_duration``); earlier than possible means as soon as possible.
* ``final_vel`` [m/s, world frame]: pass the target moving at that velocity; planned as a rest
  point beyond the target, ``target + v |v| / (2 brake)``, so the trajectory brakes through the
  target with about that velocity (exact for a straight approach along ``final_vel``).
* ``obstacles``: circles to keep clear of (``avoidance.Obstacle``, ``RobotState``,
  ``BallState`` or ``(centre, radius)``), with the profile's radius plus ``margin`` clearance.

**A robot with a lag.** When the state comes from a world model that knows the robot's response
(``robot.control``, see ``world.response``), the plan starts where and when the command will take
effect -- ``control.lead`` seconds from now, at ``control.pos``/``vel`` -- and the command inverts
the drive's first-order lag: the drive moves the velocity by ``k = 1 - exp(-dt / tau)`` of the way
to the command each period, so to get the trajectory's velocity ``v_d`` from ``v`` the command is
``v + (v_d - v) / k`` (capped at ``max_speed``; the heading rate likewise). The world-frame
velocity is then turned into the robot's frame at the heading it has when the command arrives
(the response model holds the velocity in the world frame). Without ``robot.control``: as above,
commands are assumed to be followed at once.
"""

from __future__ import annotations

import math

import numpy as np

from ..errors import InputError
from ..world.kalman import wrap_angle
from ..world.response import lag_gain
from ..world.state import RobotState
from .avoidance import waypoint
from .bangbang import time_1d, time_to_reach
from ._kernels import state_1d as _state_1d_s, state_2d as _state_2d_s  # compiled: this runs every cycle
from ._kernels import vmax_for_duration as _vmax_for_duration_s

DEFAULT_MARGIN = 0.03  #: [m] clearance kept beyond touching, for obstacle avoidance
HEADROOM_SIGMAS = 3.0  #: braking is planned to leave room for a speed this many drive-error sigmas too high


def _vec(name, v) -> np.ndarray:
    if type(v) is np.ndarray and v.shape == (2,) and v.dtype == np.float64 \
            and math.isfinite(v[0]) and math.isfinite(v[1]):
        return v  # the common case: np.asarray would return it as it is
    try:
        a = np.asarray(v, dtype=float)
    except (TypeError, ValueError) as exc:
        raise InputError(f"drive {name} must be a (2,) vector, got {v!r}") from exc
    if a.shape != (2,) or not (math.isfinite(a[0]) and math.isfinite(a[1])):
        raise InputError(f"drive {name} must be a finite (2,) vector, got {v!r}")
    return a


def heading_rate(theta: float, omega: float, target_theta: float, profile, dt: float) -> float:
    """Angular velocity [rad/s] command that turns from ``theta`` (turning at ``omega``) to ``target_theta``."""
    err = wrap_angle(float(target_theta) - float(theta))
    wmax = float(profile.max_angular_speed)
    alpha = float(profile.angular_acceleration)
    _, w = _state_1d_s(err, min(max(float(omega), -wmax), wmax), wmax, alpha, alpha, float(dt))
    return min(max(w, -wmax), wmax)


def plan_goal(robot: RobotState, target, profile, *, final_vel=None) -> np.ndarray:
    """The rest point [m] the trajectory is planned to (``target`` shifted for ``final_vel``).

    The shift uses the braking the trajectory is planned with (``planning_limits`` when
    ``robot.control`` is set, else the profile's)."""
    target = _vec("target", target)
    if final_vel is None:
        return target
    vf = _vec("final_vel", final_vel)
    s = float(np.hypot(vf[0], vf[1]))
    if s > profile.max_speed:
        vf = vf * (profile.max_speed / s)
        s = float(profile.max_speed)
    return target + vf * (s / (2.0 * _plan_braking(robot, profile)))


def _plan_braking(robot: RobotState, profile) -> float:
    return float(profile.braking) if robot.control is None else planning_limits(profile)[1]


def _stop_need(d: float, v: float) -> float:
    """[m/s^2] the deceleration that stops a 1D motion at ``v`` exactly ``d`` ahead (0 if moving away)."""
    if v * d <= 0.0:
        return 0.0
    return v * v / (2.0 * max(abs(d), 1e-6))


def planning_limits(profile) -> tuple[float, float]:
    """[m/s^2] (acceleration, braking) trajectories are planned with when the robot's response is modelled.

    The braking keeps headroom for the drive's unmodelled speed error (``profile.drive_noise``,
    1-sigma relative): a robot ``z`` sigmas too fast at the start of braking needs
    ``(1 + z sigma)^2 ~ 1 + 2 z sigma`` times the planned deceleration to stop on the target
    (``z = HEADROOM_SIGMAS``); vision sees the error only some 50 ms later, and the controller
    uses the headroom then (``drive`` brakes harder, up to the profile's limit, when it must).
    """
    s = float(getattr(profile, "drive_noise", 0.0))
    return float(profile.acceleration), float(profile.braking) / (1.0 + 2.0 * HEADROOM_SIGMAS * s)


def drive(robot: RobotState, target, theta: float, profile, dt: float, *, obstacles=(), final_vel=None,
          arrival_time: float | None = None, margin: float = DEFAULT_MARGIN) -> tuple[float, float, float]:
    """Local-frame command ``(forward [m/s], left [m/s], angular [rad/s])`` towards ``target`` (2,) [m]
    and heading ``theta`` [rad], within ``profile``'s limits, for a control period ``dt`` [s]."""
    if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
        raise InputError(f"drive dt must be a finite number > 0 s, got {dt!r}")
    if not (isinstance(theta, (int, float, np.floating)) and math.isfinite(theta)):
        raise InputError(f"drive theta must be a finite angle in rad, got {theta!r}")
    ctl = robot.control
    pos, vel, goal, lead, vmax, acc, brake = _plan(robot, target, profile, final_vel, arrival_time)
    if ctl is None:
        th0, w0, k = float(robot.theta), float(robot.omega), 1.0
    else:
        th0, w0, k = float(ctl.theta), float(ctl.omega), lag_gain(float(dt), ctl.time_constant)
    if obstacles:
        goal = waypoint(pos, vel, goal, obstacles, float(profile.radius) + margin, vmax, acc, brake, lead=lead)
    _, _, vx, vy = _state_2d_s(float(goal[0] - pos[0]), float(goal[1] - pos[1]), float(vel[0]), float(vel[1]),
                               vmax, acc, brake, float(dt))
    w = heading_rate(th0, w0, theta, profile, dt)
    if ctl is None:
        th = th0 + 0.5 * w * dt
    else:
        # invert the lag: the command that moves the velocity to the trajectory's, less the drift
        vx = float(vel[0]) - float(ctl.drift[0]) + (vx - float(vel[0])) / k
        vy = float(vel[1]) - float(ctl.drift[1]) + (vy - float(vel[1])) / k
        w = w0 + (w - w0) / k
        th = th0
    s = math.hypot(vx, vy)
    if s > profile.max_speed:
        vx, vy = vx * (profile.max_speed / s), vy * (profile.max_speed / s)
    wmax = float(profile.max_angular_speed)
    w = min(max(w, -wmax), wmax)
    c, sn = math.cos(th), math.sin(th)
    return float(c * vx + sn * vy), float(-sn * vx + c * vy), float(w)


def _plan(robot: RobotState, target, profile, final_vel, arrival_time):
    """Where ``drive``'s trajectory starts and what it is planned to: (pos, vel, goal, lead, vmax, acc, brake)."""
    ctl = robot.control
    if ctl is None:
        pos, vel, lead = _vec("robot.pos", robot.pos), _vec("robot.vel", robot.vel), 0.0
    else:
        pos, vel, lead = _vec("robot.control.pos", ctl.pos), _vec("robot.control.vel", ctl.vel), float(ctl.lead)
    vmax, acc, brake = float(profile.max_speed), float(profile.acceleration), float(profile.braking)
    goal = plan_goal(robot, target, profile, final_vel=final_vel)
    if ctl is not None:
        acc, brake = planning_limits(profile)
        # behind the plan (faster than it can stop with the planning limit): use the headroom
        need = math.hypot(_stop_need(float(goal[0] - pos[0]), float(vel[0])),
                          _stop_need(float(goal[1] - pos[1]), float(vel[1])))
        if need > brake:
            brake = min(need, float(profile.braking))
    if arrival_time is not None:
        if not (isinstance(arrival_time, (int, float, np.floating)) and math.isfinite(arrival_time)):
            raise InputError(f"drive arrival_time must be a finite time in s from now, got {arrival_time!r}")
        if arrival_time - lead > 0:
            vmax = _vmax_for_duration_s(float(goal[0] - pos[0]), float(goal[1] - pos[1]), float(vel[0]),
                                        float(vel[1]), vmax, acc, brake, float(arrival_time - lead))
    return pos, vel, goal, lead, vmax, acc, brake


def planned_state(robot: RobotState, target, profile, t: float, *, final_vel=None,
                  arrival_time: float | None = None) -> tuple[np.ndarray, np.ndarray]:
    """(pos [m] (2,), vel [m/s] (2,)) ``t`` [s] from now on the trajectory ``drive`` follows now.

    The same plan as ``drive`` with these arguments (without obstacles): from ``robot.control``
    (reached ``control.lead`` from now; before that the robot moves on at its velocity), with the
    planning limits; without ``robot.control``, from the robot's state with the profile's. What a
    skill should use to predict where its own ``drive`` takes the robot (e.g. at a contact).
    """
    if not (isinstance(t, (int, float, np.floating)) and math.isfinite(t)):
        raise InputError(f"planned_state t must be a finite time in s from now, got {t!r}")
    pos, vel, goal, lead, vmax, acc, brake = _plan(robot, target, profile, final_vel, arrival_time)
    t = max(float(t), 0.0)
    if t < lead:
        p0 = _vec("robot.pos", robot.pos)
        return p0 + (pos - p0) * (t / lead), vel.copy()
    tt = t - lead
    x, y, vx, vy = _state_2d_s(float(goal[0] - pos[0]), float(goal[1] - pos[1]), float(vel[0]), float(vel[1]),
                               vmax, acc, brake, tt)
    return np.array([pos[0] + x, pos[1] + y]), np.array([vx, vy])


def predicted_arrival(robot: RobotState, target, profile, *, theta: float | None = None, final_vel=None) -> float:
    """[s] when ``drive`` expects to be at ``target`` (and at heading ``theta`` if given).

    With ``robot.control`` the trajectory starts from there, ``control.lead`` from now, and is
    planned with ``planning_limits``. The trajectory's duration (to the rest point for ``final_vel``, minus the braking through the
    target); with ``theta``, the longer of that and the heading profile's duration.
    """
    ctl = robot.control
    src = robot if ctl is None else ctl
    acc, brake = (float(profile.acceleration), float(profile.braking)) if ctl is None else planning_limits(profile)
    goal = plan_goal(robot, target, profile, final_vel=final_vel)
    t = float(time_to_reach(src.pos, src.vel, goal[None, :], profile.max_speed, acc, brake)[0])
    if final_vel is not None:
        s = min(float(np.hypot(*_vec("final_vel", final_vel))), float(profile.max_speed))
        t -= s / brake
    if theta is not None:
        wmax, alpha = float(profile.max_angular_speed), float(profile.angular_acceleration)
        err = wrap_angle(float(theta) - float(src.theta))
        t = max(t, float(time_1d(err, min(max(float(src.omega), -wmax), wmax), wmax, alpha, alpha)))
    return max(t, 0.0) + (0.0 if ctl is None else float(ctl.lead))
