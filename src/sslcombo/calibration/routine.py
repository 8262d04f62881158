"""The calibration routine: drive a test bed through its stages, fit the models, return a ``Calibration``.

Stages, each a few seconds of the bed's time per trial (``Plan`` sets how many):

1. **response** -- every robot runs step commands (forward, back, left, right at two speeds) in
   its own lane while the ball lies still in the run-off; its detections give its radio delay,
   drive lag and drive gain (``fit_response``), and the still ball and robots give the camera's
   noise, rate, delay and dropped frames.
2. **kicks** -- each robot kicks a ball at rest from a corner of the field towards the opposite
   one at several speeds; the tracks give the two-phase ball and each kicker (``fit_ball``).
3. **redirects** -- one robot passes to another, which kicks the moving ball on contact; a grid
   of redirect angles, incoming speeds and kick speeds, laid out with the fitted ball and kicker
   (``layout``), each fitted alone and then the candidate models across all (``fit_redirect``).

The routine sees only the bed (``bed.TestBed``): vision frames and the robots' feedback. It is
deterministic for a seed as long as the budget (wall time ``budget_s``, bed time
``sim_time_cap``) does not cut it short; a cut ends the stage at a trial boundary and the file
says so (``Measured.complete``) with the counts.
"""

from __future__ import annotations

import math
import time
from dataclasses import dataclass
from datetime import datetime, timezone
from typing import Callable

import numpy as np

from .. import __version__
from ..errors import ConfigError
from ..frames import KickMode, RobotCommand
from ..kick_model import RedirectModel
from ..profiles import RobotProfile
from ..world.ball_model import TwoPhaseBall
from ..world.response import RobotResponse
from . import fit_redirect
from .bed import TestBed
from .fit_ball import KickData, fit_ball, fit_kicker
from .fit_response import StepData, fit_response
from .layout import Area, area_of, ball_at_kicker, kick_lane, parked, redirect_layout, step_cells
from .model import (EARLY_DROP, BallFit, Calibration, KickerFit, Measured, ModelScore, RedirectFit, ResponseFit,
                    VisionFit)
from .tracks import VisionLog, until_slow

Progress = Callable[[str, int, int], None]
BALL_RADIUS = TwoPhaseBall().radius  #: [m] the league's ball (a team knows it)
STILL = 1.0  #: [s] robots and ball lie still this long before the first step command (the camera's noise)
REST = 0.35  #: [s] the ball and robots lie still this long after a placement (plus the vision delay)
MAX_INCIDENCE = math.radians(75.0)  #: [rad] redirects planned to meet the face more obliquely are skipped
KICK_TRIES = 4  #: an IMMEDIATE kick is re-sent this often when no feedback says it fired (lost packets)


@dataclass(frozen=True, slots=True)
class Plan:
    """How much the routine measures. Speeds [m/s], times [s], angles [deg]."""

    step_speeds: tuple[float, ...] = (0.25, 0.5, 0.75)  #: step command amplitudes (capped at the profile's max speed)
    step_on: float = 0.7  #: [s] each step command lasts this long ...
    step_off: float = 0.6  #: [s] ... then the robot is told to stop for this long
    kick_speeds: tuple[float, ...] = (1.5, 2.5, 3.25, 4.0)  #: straight kicks (capped at the max kick)
    kick_repeats: int = 2  #: per robot and speed
    slow_cut: float = 0.9  #: [m/s] ball tracks end where the ball falls below this (see docs)
    redirect_angles: tuple[float, ...] = (20.0, 35.0, 50.0, 65.0, 80.0, 95.0, 110.0)
    redirect_in_speeds: tuple[float, ...] = (1.0, 1.75, 2.5)  #: incoming speed at the contact
    redirect_kicks: tuple[float, ...] = (2.0, 3.0)  #: the redirecting robot's commanded kick
    redirect_repeats: int = 1
    pass_distance: float = 1.4  #: [m] from the ball's start to the contact (jittered by +-0.2 m)
    folds: int = 5  #: k of the k-fold hold-out

    def __post_init__(self) -> None:
        for name in ("kick_repeats", "redirect_repeats", "folds"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, int) or v < 1:
                raise ConfigError(f"plan {name} must be an integer >= 1, got {v!r}")
        for name in ("step_speeds", "kick_speeds", "redirect_in_speeds", "redirect_kicks", "redirect_angles"):
            vals = getattr(self, name)
            if not vals or not all(isinstance(v, (int, float)) and math.isfinite(v) and v > 0 for v in vals):
                raise ConfigError(f"plan {name} must be positive numbers, got {vals!r}")
        if not all(5.0 <= a <= 150.0 for a in self.redirect_angles):
            raise ConfigError(f"plan redirect_angles must be in [5, 150] deg, got {self.redirect_angles!r}")

    @property
    def redirects(self) -> int:
        return len(self.redirect_angles) * len(self.redirect_in_speeds) * len(self.redirect_kicks) * self.redirect_repeats


class OutOfBudget(Exception):
    """The wall-time or bed-time budget is spent."""


class Driver:
    """Steps the bed, logs what it delivers, and watches the budget."""

    def __init__(self, bed: TestBed, budget_s: float, sim_time_cap: float) -> None:
        self.bed = bed
        self.log = VisionLog()
        self.wall0 = time.monotonic()
        self.sim0 = bed.time
        self.budget_s = budget_s
        self.sim_time_cap = sim_time_cap
        self.delay = 0.15  #: [s] vision delay to wait for (measured after the first stage)

    def check(self) -> None:
        if time.monotonic() - self.wall0 > self.budget_s or self.bed.time - self.sim0 > self.sim_time_cap:
            raise OutOfBudget

    def step(self, commands=()):
        obs = self.bed.step(commands)
        self.log.add(obs)
        return obs

    def wait(self, seconds: float, commands=()) -> None:
        for _ in range(max(1, int(round(seconds / self.bed.control_dt)))):
            self.step(commands)

    def late_steps(self) -> int:
        """Control steps a bed's ``kicked`` may come after the kick (0 on an engine)."""
        return int(math.ceil(self.bed.feedback_delay / self.bed.control_dt))

    def kick_window(self, obs, key) -> tuple[float, float] | None:
        """(t0, t1) [s] of the kick ``obs`` reports for robot ``key`` (its step, unless the bed knows better), or None."""
        fb = obs.feedback.get(key)
        if fb is None or not fb.kicked:
            return None
        return fb.kick_window or (obs.time - self.bed.control_dt, obs.time)

    def kick_now(self, key, speed: float, hold=()) -> tuple[float, float] | None:
        """Send an IMMEDIATE kick (re-sent while no feedback says it fired); when it fired [s] or None."""
        cmd = RobotCommand(key[0], key[1], kick_speed=speed, kick_mode=KickMode.IMMEDIATE)
        for _ in range(KICK_TRIES):
            obs = self.step([cmd, *hold])
            for _ in range(4 + self.late_steps()):
                if (w := self.kick_window(obs, key)) is not None:
                    return w
                obs = self.step(list(hold))
            if (w := self.kick_window(obs, key)) is not None:
                return w
        return None

    def watch_ball(self, since: float, area: Area, limit: float, slow: float | None, hold=()) -> float:
        """Step until the ball (its latest detection after ``since``) leaves ``area``, is slow, or ``limit`` [s] passes.

        Returns the capture time [s] up to which the track is usable; steps on until its frames are in.
        """
        end = since + limit
        t_end = end
        while self.bed.time < end + self.delay:
            self.step(list(hold))
            latest = self.log.latest_ball()
            if latest is None or latest[0] <= since + 0.05:
                continue
            t, p = latest
            if not area.inside(p):
                t_end = t
                break
            if slow is not None and t > since + 0.5:
                past = self.log.ball(t - 0.3, t)
                if len(past) >= 4 and np.linalg.norm(past.xy[-1] - past.xy[0]) < slow * 0.8 * (past.t[-1] - past.t[0]):
                    t_end = t
                    break
        self.wait(self.delay + 0.03, hold)
        return min(t_end, self.bed.time)


def calibrate(bed: TestBed, profile: RobotProfile, rng: np.random.Generator, *, plan: Plan = Plan(),
              budget_s: float = 300.0, sim_time_cap: float = 1800.0, progress: Progress | None = None,
              info: dict | None = None) -> Calibration:
    """Calibrate ``bed``'s robots (nominal ``profile``: limits and geometry) and its ball.

    ``info``: provenance for the file (``plant``, ``plant_seed``, ``field``, ``robot_profile``,
    ``seed``); ``progress(stage, done, total)`` is called after every trial.
    """
    if not isinstance(rng, np.random.Generator):
        raise ConfigError(f"rng must be a numpy.random.Generator, got {type(rng).__name__}")
    for name, v in (("budget_s", budget_s), ("sim_time_cap", sim_time_cap)):
        if not (isinstance(v, (int, float)) and math.isfinite(v) and v > 0):
            raise ConfigError(f"{name} must be a finite number > 0 s, got {v!r}")
    info = dict(info or {})
    report = progress or (lambda stage, done, total: None)
    drv = Driver(bed, budget_s, sim_time_cap)
    area = area_of(bed.field, profile.radius, BALL_RADIUS)
    complete = True
    try:
        steps = run_steps(drv, area, profile, plan, report)
    except OutOfBudget as exc:
        raise ConfigError(f"the budget ({budget_s:g} s wall, {sim_time_cap:g} s bed time) ran out during the "
                          f"step responses; expected room for at least the first stage") from exc
    vision = vision_fit(drv.log, steps["rest"], bed.robots)
    drv.delay = vision.delay + bed.control_dt
    responses = tuple(_response(key, data, profile, bed.control_dt, vision.delay) for key, data in steps["data"].items())
    kicks, complete = _stage(run_kicks, drv, area, profile, plan, report, complete)
    if len(kicks) < 2 * len(bed.robots):
        raise ConfigError(f"only {len(kicks)} straight kicks were measured (budget or lost kicks); expected at least "
                          f"two per robot ({2 * len(bed.robots)})")
    report("fit ball", 0, 1)
    ball_res = fit_ball(kicks)
    ball = ball_res.ball
    kickers = {}
    for key in bed.robots:
        pairs = [(k.commanded, f.speed) for k, f in zip(kicks, ball_res.kicks) if k.robot == key]
        r = fit_kicker([c for c, _ in pairs], [v for _, v in pairs])
        kickers[key] = KickerFit(key[0], key[1], r.gain, r.offset, r.rms, r.kicks)
    report("fit ball", 1, 1)
    redirects, missed, complete = _redirect_stage(drv, area, profile, plan, report, complete, ball, kickers, rng)
    report("fit redirects", 0, 1)
    samples = []
    for d in redirects:
        try:
            samples.append(fit_redirect.measure(ball, d))
        except ConfigError as exc:
            missed.append(f"not measured: {exc}")
    if len(samples) < 8:
        raise ConfigError(f"only {len(samples)} redirects could be measured; expected at least 8 (raise the budget)")
    skipped = sum(1 for m in missed if m in ("infeasible", "no layout"))
    redirect = redirect_fit(samples, ball, plan, len(missed) - skipped, skipped, rng)
    report("fit redirects", 1, 1)
    speeds = [f.speed for f in ball_res.kicks]
    ball_fit = BallFit(ball, len(kicks), float(min(speeds)), float(max(speeds)), plan.slow_cut, ball_res.rms,
                       ball_res.median_abs, ball.acc_slide > EARLY_DROP)
    measured = Measured(target=bed.name, plant=str(info.get("plant", "")), plant_seed=info.get("plant_seed"),
                        field=str(info.get("field", bed.field.name)), robot_profile=str(info.get("robot_profile", profile.name)),
                        date=datetime.now(timezone.utc).replace(microsecond=0).isoformat(),
                        sslcombo_version=__version__, seed=int(info.get("seed", 0)), budget_s=float(budget_s),
                        sim_time_cap_s=float(sim_time_cap), wall_time_s=round(time.monotonic() - drv.wall0, 3),
                        sim_time_s=round(bed.time - drv.sim0, 3), complete=complete)
    return Calibration(measured, vision, ball_fit, tuple(kickers[k] for k in bed.robots), redirect, responses)


def _stage(fn, drv, area, profile, plan, report, complete):
    out: list = []
    try:
        fn(drv, area, profile, plan, report, out)
    except OutOfBudget:
        complete = False
    return out, complete


def _response(key, data: StepData, profile: RobotProfile, period: float, vision_delay: float) -> ResponseFit:
    limits = RobotResponse.of(profile, period=period)
    r = fit_response(data, limits)
    return ResponseFit(key[0], key[1], r.command_delay, vision_delay, r.time_constant, r.gain, r.rms, data.steps)


# -- stage 1: step responses ----------------------------------------------------------------------
def run_steps(drv: Driver, area: Area, profile: RobotProfile, plan: Plan, report: Progress) -> dict:
    """Every robot's step commands in its own lane; returns {"data": {key: StepData}, "rest": (t0, t1)}."""
    bed = drv.bed
    speeds = [min(s, profile.max_speed) for s in plan.step_speeds]
    reach = max(speeds) * plan.step_on + 0.1
    cells = step_cells(area, len(bed.robots), reach)
    dirs = ((1.0, 0.0), (-1.0, 0.0), (0.0, 1.0), (0.0, -1.0))
    segments = [(s * f, s * l) for s in speeds for f, l in dirs]
    n_on, n_off = int(round(plan.step_on / bed.control_dt)), int(round(plan.step_off / bed.control_dt))
    schedule = [(0.0, 0.0)] * int(round(STILL / bed.control_dt))
    for seg in segments:
        schedule += [seg] * n_on + [(0.0, 0.0)] * n_off
    batches = [bed.robots[i:i + len(cells)] for i in range(0, len(bed.robots), len(cells))]
    data, rest = {}, None
    for b, batch in enumerate(batches):
        poses = {k: (cells[i][0], cells[i][1], 0.0) for i, k in enumerate(batch)}
        others = [k for k in bed.robots if k not in batch]
        poses.update(parked(area, others, busy=[c for c in cells]))
        bed.place(poses, ball=area.ball_park)
        t0 = bed.time
        sends = []
        for j, (f, l) in enumerate(schedule):
            drv.check()
            sends.append(bed.time)
            drv.step([RobotCommand(k[0], k[1], forward=f, left=l) for k in batch])
            if j % 50 == 0:
                report("response", b * len(schedule) + j, len(batches) * len(schedule))
        drv.wait(drv.delay + 0.05)
        if rest is None:
            rest = (t0 + 0.05, t0 + STILL)
        arr = np.array(sends)
        for k in batch:
            data[k] = StepData(k, arr, np.array(schedule), drv.log.robot(k, t0 + 0.02, bed.time), len(segments))
    report("response", 1, 1)
    return {"data": data, "rest": rest}


def vision_fit(log: VisionLog, rest: tuple[float, float], robots) -> VisionFit:
    """The camera's rate, delay, dropped frames and ball misses (all frames), and its noise (everything still in ``rest``)."""
    fr = log.frames()
    if len(fr) < 20:
        raise ConfigError(f"only {len(fr)} vision frames were delivered; expected a camera at >= 20 Hz")
    dt = np.diff(fr[:, 1])
    per = float(np.median(dt[dt > 0]))
    gaps = np.diff(fr[:, 0])
    drop = float(np.sum(np.maximum(gaps - 1, 0)) / max(float(fr[-1, 0] - fr[0, 0]), 1.0))
    miss = float(np.mean(fr[:, 4] == 0))  # the ball is in view on the whole field
    ball = log.ball(*rest)
    sig_b = _robust_sigma(ball.xy) if len(ball) >= 5 else 0.0
    sig_r = [_robust_sigma(log.robot(k, *rest).xy) for k in robots if len(log.robot(k, *rest)) >= 5]
    return VisionFit(1.0 / per, float(np.median(fr[:, 2] - fr[:, 1])), drop, miss, sig_b,
                     float(np.median(sig_r)) if sig_r else 0.0)


def _robust_sigma(xy: np.ndarray) -> float:
    dev = xy - np.median(xy, axis=0)
    return float(1.4826 * np.median(np.abs(dev)))


# -- stage 2: straight kicks ----------------------------------------------------------------------
def run_kicks(drv: Driver, area: Area, profile: RobotProfile, plan: Plan, report: Progress, out: list) -> None:
    """Straight kicks from rest, corner to corner, every robot at every speed; appends ``KickData``."""
    bed = drv.bed
    speeds = sorted({min(s, profile.max_kick_speed) for s in plan.kick_speeds})
    trials = [(key, s) for _ in range(plan.kick_repeats) for s in speeds for key in bed.robots]
    for i, (key, speed) in enumerate(trials):
        drv.check()
        pose, ball, _ = kick_lane(area, i, profile.kicker_offset, BALL_RADIUS)
        poses = {key: pose, **parked(area, [k for k in bed.robots if k != key])}
        bed.place(poses, ball=ball)
        t_place = bed.time
        drv.wait(REST + drv.delay)
        t_send = bed.time
        fired = drv.kick_now(key, speed)
        if fired is not None:
            t_fb = fired[1]
            t_end = drv.watch_ball(t_fb, area, 4.0, plan.slow_cut)
            rest = drv.log.ball(t_place + 0.05, t_send)
            track = drv.log.ball(t_place + 0.05, t_end)
            if len(rest) >= 3:
                out.append(KickData(key, speed, np.median(rest.xy, axis=0), (fired[0] - 0.001, t_fb + 0.001),
                                    pose[2], until_slow(track, t_fb, plan.slow_cut)))
        report("kicks", i + 1, len(trials))


# -- stage 3: redirects ---------------------------------------------------------------------------
def _redirect_stage(drv, area, profile, plan, report, complete, ball, kickers, rng):
    out: list = []
    missed: list = []
    try:
        run_redirects(drv, area, profile, plan, report, out, ball, kickers, rng, missed)
    except OutOfBudget:
        complete = False
    return out, missed, complete


def run_redirects(drv: Driver, area: Area, profile: RobotProfile, plan: Plan, report: Progress, out: list,
                  ball: TwoPhaseBall, kickers: dict, rng: np.random.Generator, missed: list) -> None:
    """Passes kicked on by a robot armed on contact, over the plan's grid; appends ``RedirectData``
    (and to ``missed`` why a trial gave none)."""
    bed = drv.bed
    nominal = RedirectModel()
    grid = [(a, s, c) for _ in range(plan.redirect_repeats) for a in plan.redirect_angles
            for s in plan.redirect_in_speeds for c in plan.redirect_kicks]
    order = rng.permutation(len(grid))
    robots = bed.robots
    face = profile.kicker_offset + BALL_RADIUS
    geometry = (profile.radius, profile.kicker_offset, BALL_RADIUS)
    for i, g in enumerate(order):
        drv.check()
        angle, s_in, c_r = grid[int(g)]
        angle = math.radians(angle + rng.uniform(-3.0, 3.0))
        robot, passer = robots[i % len(robots)], robots[(i + 1) % len(robots)]
        kick = kickers[robot].achieved(min(c_r, profile.max_kick_speed))
        back = np.array([math.cos(angle), math.sin(angle)])
        heading = nominal.heading_for(kick, -s_in * back, (1.0, 0.0))
        incidence = math.inf if heading is None else abs(angle - heading)
        if incidence > MAX_INCIDENCE:
            missed.append("infeasible")  # the ball would come from behind the kicker face
            report("redirects", i + 1, len(order))
            continue
        # a glancing ball needs an accurate pass to meet the face: shorter passes there
        short = min(1.0, max(0.6, math.cos(incidence) / math.cos(math.radians(45.0))))
        distance = (plan.pass_distance + rng.uniform(-0.2, 0.2)) * short
        launch = float(ball.kick_speed_for(distance, s_in))
        c_p = min(kickers[passer].command_for(launch), profile.max_kick_speed)
        n = np.array([math.cos(heading), math.sin(heading)])
        v_out = float(np.linalg.norm(nominal.outgoing(kick, n, -s_in * back)))
        settle = min(1.2, (v_out + s_in) * (1.0 - ball.k_switch) / ball.acc_slide)
        watch = settle + 0.7
        length = float(ball.travel(v_out, watch)[0]) + 0.1
        lay = redirect_layout(area, angle, heading, distance, length, geometry, rng)
        if lay is None:
            missed.append("no layout")
            report("redirects", i + 1, len(order))
            continue
        poses = {passer: lay.passer, robot: lay.robot}
        poses.update(parked(area, [k for k in robots if k not in poses], busy=[lay.passer[:2], lay.robot[:2]]))
        bed.place(poses, ball=lay.ball)
        t_place = bed.time
        arm = RobotCommand(robot[0], robot[1], kick_speed=min(c_r, profile.max_kick_speed), kick_mode=KickMode.ON_CONTACT)
        drv.wait(REST + drv.delay, [arm])
        t_send = bed.time
        passed = drv.kick_now(passer, c_p, hold=[arm])
        kicked = None
        if passed is not None:
            kicked = _await_kick(drv, robot, arm, passed[1] + float(ball.time_to_distance(launch, distance + 0.5)) + 0.5)
        if kicked is None:
            missed.append("no pass" if passed is None else "no kick")
            report("redirects", i + 1, len(order))
            continue
        t_end = drv.watch_ball(kicked[1], area, watch, None)
        pose_track = drv.log.robot(robot, t_place + 0.05, kicked[1] - 0.1)
        rest = drv.log.ball(t_place + 0.05, t_send)
        if len(pose_track) < 3 or len(rest) < 3:
            missed.append("not seen")
            continue
        th = math.atan2(float(np.mean(np.sin(pose_track.theta))), float(np.mean(np.cos(pose_track.theta))))
        xy = np.median(pose_track.xy, axis=0)
        pass_kick = KickData(passer, c_p, np.median(rest.xy, axis=0), (passed[0] - 0.001, passed[1] + 0.001),
                             lay.passer[2], drv.log.ball(t_place + 0.05, kicked[0] - 0.01))
        out.append(fit_redirect.RedirectData(passer, robot, c_r, kick, (float(xy[0]), float(xy[1]), th), kicked,
                                             pass_kick, drv.log.ball(kicked[0] - 0.01, t_end), face))
        report("redirects", i + 1, len(order))


def _await_kick(drv: Driver, robot, arm, deadline: float) -> tuple[float, float] | None:
    """Hold ``robot`` armed until its kicker fires (when [s]) or it touches the ball without kicking."""
    while drv.bed.time < deadline:
        obs = drv.step([arm])
        if (w := drv.kick_window(obs, robot)) is not None:
            return w
        fb = obs.feedback.get(robot)
        if fb is not None and fb.ball_contact:
            for _ in range(2 + drv.late_steps()):  # a delayed kicker fires a few ms after the sensor
                obs = drv.step([])
                if (w := drv.kick_window(obs, robot)) is not None:
                    return w
            return None
    return None


def redirect_fit(samples, ball: TwoPhaseBall, plan: Plan, missed: int, skipped: int,
                 rng: np.random.Generator) -> RedirectFit:
    """Every candidate's held-out score; the best expressible one refitted on all redirects."""
    order = rng.permutation(len(samples))
    scores = [fit_redirect.cross_validate(name, samples, ball.k_switch, plan.folds, order)
              for name in fit_redirect.MODELS]
    usable = [s for s in scores if s.name != "settled+table"]
    chosen = min(usable, key=lambda s: s.rms_deg)
    fitted = fit_redirect.fit_model(chosen.name, samples, ball.k_switch)
    model = fitted.model if fitted.model.settled else RedirectModel(
        fitted.model.normal_damping, fitted.model.tangential_keep, fitted.model.kick_gain, settled=True)
    spun = fit_redirect.fit_model("physical+spin", samples, ball.k_switch)
    immediate, bend = spun.physical, spun.bend
    deg = np.degrees
    inc = deg([s.incidence for s in samples])
    ang = deg([s.redirect_angle for s in samples])
    spd = [float(np.linalg.norm(s.v_in)) for s in samples]
    bends = [abs(fit_redirect.signed_angle(s.v_out, s.v_settled)) for s in samples]
    return RedirectFit(model, chosen.name, immediate, bend, float(np.median([s.spin for s in samples])), len(samples),
                       missed, skipped, float(inc.min()), float(inc.max()), float(ang.min()), float(ang.max()), min(spd),
                       max(spd), float(np.median([s.settle_time for s in samples])), float(deg(np.median(bends))),
                       tuple(ModelScore(s.name, s.rms_deg, s.p95_deg, s.max_deg, s.speed_rms) for s in scores))
