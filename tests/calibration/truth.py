"""Ground truth for the calibration tests: a second engine on the same plant, read directly.

The routine never sees any of this. The tests (and ``survey.py``) compare what the routine fitted
from vision with the plant's drawn numbers and with the true ball of a fresh engine on that plant.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

from sslcombo.calibration.bed import EngineBed
from sslcombo.calibration.embedded import embedded_bed
from sslcombo.calibration.fit_redirect import spin_from_direction
from sslcombo.calibration.layout import area_of, ball_at_kicker, kick_lane, parked, redirect_layout
from sslcombo.calibration.routine import Plan, calibrate
from sslcombo.frames import KickMode, RobotCommand
from sslcombo.geometry.field import load_field
from sslcombo.kick_model import RedirectModel
from sslcombo.profiles import load_robot_profile
from sslcombo.runner.episode import CONTROL_DT, PHYSICS_DT
from sslcombo.sim import SimConfig, Simulator

FIELD, PROFILE = "f180-2006", "cmrd2006"
#: a plan for the tests: every stage, fewer redirects than the default (about 3 s of wall time less)
TEST_PLAN = Plan(redirect_in_speeds=(1.25, 2.25))


@dataclass(frozen=True)
class Calibrated:
    """One plant, its calibration, and a truth engine on the same plant."""

    plant: object
    cal: object
    sim: Simulator


class TruthTouched(AssertionError):
    """The routine or the adapter reached for something a team cannot see."""


class TruthlessObservation:
    """An engine observation that gives its frames and feedback and raises on everything else."""

    __slots__ = ("time", "frames", "feedback")

    def __init__(self, obs) -> None:
        self.time, self.frames, self.feedback = obs.time, obs.frames, obs.feedback

    def __getattr__(self, name):
        raise TruthTouched(f"the calibration read observation.{name}")


class TruthlessEngine:
    """A tripwire around an engine: only ``arrange``, ``step`` and ``time``; anything else raises."""

    __slots__ = ("_sim",)

    def __init__(self, sim) -> None:
        object.__setattr__(self, "_sim", sim)

    def arrange(self, robots, ball=None):
        return object.__getattribute__(self, "_sim").arrange(robots, ball=ball)

    def step(self, commands=()):
        return TruthlessObservation(object.__getattribute__(self, "_sim").step(commands))

    @property
    def time(self):
        return object.__getattribute__(self, "_sim").time

    def __getattr__(self, name):
        raise TruthTouched(f"the calibration read engine.{name}")


def engine_on(drawn, seed: int) -> Simulator:
    """A MuJoCo engine on plant ``drawn``, built as ``embedded_bed`` builds it."""
    cfg = SimConfig(field=load_field(FIELD), vision=drawn.vision, ball=drawn.ball, physics_dt=PHYSICS_DT,
                    control_dt=CONTROL_DT, redirect=drawn.redirect, kick_keeps_spin=drawn.kick_keeps_spin)
    return Simulator(cfg, drawn.specs(), np.random.default_rng(seed))


def calibrated(plant: str, plant_seed: int, seed: int | None = None, plan: Plan = TEST_PLAN) -> Calibrated:
    """Calibrate plant ``plant_seed`` of ``plant`` through a tripwire engine (the routine cannot
    read truth, config or events without failing), and build a truth engine on the same plant.
    ``seed`` (default: the plant seed) seeds the engine's noise and the routine."""
    seed = plant_seed if seed is None else seed
    _, drawn = embedded_bed(plant=plant, plant_seed=plant_seed, field=FIELD, profile=PROFILE, robots=3,
                            rng=np.random.default_rng(0))
    bed = EngineBed(TruthlessEngine(engine_on(drawn, seed)), name="mujoco", field=load_field(FIELD),
                    robots=[k for k, _ in drawn.robots], control_dt=CONTROL_DT)
    cal = calibrate(bed, load_robot_profile(PROFILE), np.random.default_rng(seed), plan=plan,
                    info={"plant": plant, "plant_seed": plant_seed, "seed": seed})
    return Calibrated(drawn, cal, engine_on(drawn, seed + 1000))


def rolling_deceleration(c: Calibrated, key=("blue", 1), speed: float = 3.5) -> float:
    """[m/s^2] the true engine's rolling deceleration between 2.5 and 1.0 m/s (a line through the true speeds)."""
    sim, prof = c.sim, load_robot_profile(PROFILE)
    area = area_of(sim.field, prof.radius, 0.0215)
    pose, ball, _ = kick_lane(area, 0, prof.kicker_offset, 0.0215)
    sim.arrange({key: pose, **parked(area, [k for k in sim.index if k != key])}, ball=ball)
    ts, vs = [], []
    for i in range(400):
        obs = sim.step([RobotCommand(*key, kick_speed=speed, kick_mode=KickMode.IMMEDIATE)] if i < 3 else [])
        v = float(np.linalg.norm(obs.truth.ball_vel))
        if 1.0 <= v <= 2.5 and np.linalg.norm(obs.truth.ball_slip) < 0.03:
            ts.append(obs.time)
            vs.append(v)
        if ts and v < 1.0:
            break
    return float(-np.polyfit(ts, vs, 1)[0])


def robot_truth(plant, key):
    return dict(plant.robots)[key]


def _kick_event(obs, key):
    return next((e for e in obs.events if e.kind == "kick" and (e.team, e.robot_id) == key), None)


def ball_prediction_errors(c: Calibrated, key=("blue", 0), speeds=(2.0, 3.0, 4.0), times=(0.25, 0.5, 1.0, 1.5)):
    """[m] per speed: the largest distance between the calibrated model's ball (launched at the
    kicker's ``achieved`` speed) and the true ball at ``times`` after the kick; and the same for
    the nominal ball with the commanded speed (what the AI had before). Both carry the kick's own
    random error, so the distance is the models' error alone."""
    from sslcombo.world.ball_model import load_ball

    sim, prof = c.sim, load_robot_profile(PROFILE)
    area = area_of(sim.field, prof.radius, 0.0215)
    cal_err, nominal_err = [], []
    for i, speed in enumerate(speeds):
        pose, ball, _ = kick_lane(area, i, prof.kicker_offset, 0.0215)
        sim.arrange({key: pose, **parked(area, [k for k in sim.index if k != key])}, ball=ball)
        for _ in range(5):
            sim.step()
        ev = None
        for _ in range(10):  # re-sent while the radio loses it
            obs = sim.step([RobotCommand(*key, kick_speed=speed, kick_mode=KickMode.IMMEDIATE)])
            ev = _kick_event(obs, key) or _kick_event(obs := sim.step(), key)
            if ev is not None:
                break
        p0, t0 = np.array(ev.detail["pos"]), ev.t
        u = np.array([math.cos(ev.detail["direction"]), math.sin(ev.detail["direction"])])
        true = {}
        while obs.time < t0 + max(times) + 0.02:
            obs = sim.step()
            for t in times:
                if t not in true and obs.time >= t0 + t:
                    true[t] = (obs.time - t0, obs.truth.ball_pos.copy())
        # this kick's own random error (kick_speed_sigma, a few per cent) is no model's to know: both
        # predictions get it, as the factor between the true kick and the plant's mean kick
        noise = ev.detail["speed"] / (speed * robot_truth(c.plant, key).kick_gain)
        launch = c.cal.kicker_of(*key).achieved(speed) * noise
        speed = speed * noise
        worst = max(np.linalg.norm(p0 + u * float(c.cal.ball.model.travel(launch, tau)[0]) - p) for tau, p in true.values())
        worst_nom = max(np.linalg.norm(p0 + u * float(load_ball().travel(speed, tau)[0]) - p) for tau, p in true.values())
        cal_err.append(float(worst))
        nominal_err.append(float(worst_nom))
    return cal_err, nominal_err


def redirect_truth_errors(c: Calibrated, n: int = 10, seed: int = 7, shares: list | None = None):
    """[deg] per held-out redirect (fresh, on the truth engine): the calibrated model's predicted
    settled direction minus the true one, and the same for the nominal physical model
    ``RedirectModel()``. Inputs as the AI would have them: the robot's heading, the true incoming
    velocity at the contact, the kicker calibration's launch speed for the commanded kick.
    ``shares``: a list that gets each redirect's true kept-spin share in the AI's terms (the one
    that turns the true velocity just after the kick into the true settled direction with the
    calibrated ball, ``fit_redirect.spin_from_direction``; None when that cannot be told)."""
    sim, prof, rng = c.sim, load_robot_profile(PROFILE), np.random.default_rng(seed)
    area = area_of(sim.field, prof.radius, 0.0215)
    model, ball = c.cal.redirect.model, c.cal.ball.model
    keys = list(sim.index)
    errs, nominal = [], []
    tries = 0
    while len(errs) < n and tries < 4 * n:
        tries += 1
        angle = math.radians(rng.uniform(25.0, 100.0))
        s_in, kick_cmd = rng.uniform(1.0, 2.5), rng.choice([2.0, 2.5, 3.0])
        robot, passer = keys[tries % 3], keys[(tries + 1) % 3]
        kick = c.cal.kicker_of(*robot).achieved(kick_cmd)
        back = np.array([math.cos(angle), math.sin(angle)])
        heading = RedirectModel().heading_for(kick, -s_in * back, (1.0, 0.0))
        if heading is None or abs(angle - heading) > math.radians(55.0):
            continue
        lay = redirect_layout(area, angle, heading, 1.2, 2.0, (prof.radius, prof.kicker_offset, 0.0215), rng)
        if lay is None:
            continue
        poses = {passer: lay.passer, robot: lay.robot}
        poses.update(parked(area, [k for k in keys if k not in poses], busy=[lay.passer[:2], lay.robot[:2]]))
        sim.arrange(poses, ball=lay.ball)
        arm = RobotCommand(*robot, kick_speed=float(kick_cmd), kick_mode=KickMode.ON_CONTACT)
        for _ in range(5):
            sim.step([arm])
        c_p = c.cal.kicker_of(*passer).command_for(float(ball.kick_speed_for(1.2, s_in)))
        obs = sim.step([arm, RobotCommand(*passer, kick_speed=min(c_p, prof.max_kick_speed), kick_mode=KickMode.IMMEDIATE)])
        ev = None
        for _ in range(300):
            ev = _kick_event(obs, robot)
            if ev is not None or any(e.kind == "touch" and (e.team, e.robot_id) == robot for e in obs.events):
                break
            obs = sim.step([arm])
        if ev is None:
            continue
        v_in = np.array(ev.detail["v_in"])
        n_vec = np.array([math.cos(lay.robot[2]), math.sin(lay.robot[2])])
        rolled, disturbed = 0, False
        for _ in range(150):  # until the ball rolls (its contact point slips < 3 cm/s: MuJoCo's soft friction) for 50 ms
            obs = sim.step()
            disturbed = disturbed or any(e.kind in ("touch", "kick", "out", "goal") for e in obs.events)
            rolled = rolled + 1 if np.linalg.norm(obs.truth.ball_slip) < 0.03 else 0
            if rolled >= 5 or disturbed:
                break
        if rolled < 5 or disturbed or not area.inside(obs.truth.ball_pos):
            continue  # the ball met something before it settled: not a redirect to score
        v = obs.truth.ball_vel
        true = math.atan2(v[1], v[0])

        def err(m):
            out = m.outgoing(kick, n_vec, v_in)
            return math.degrees(math.remainder(math.atan2(out[1], out[0]) - true, 2 * math.pi))

        errs.append(err(model))
        nominal.append(err(RedirectModel()))
        if shares is not None:
            shares.append(spin_from_direction(ball.k_switch, np.array(ev.detail["v_out"]), v_in, true))
    return np.array(errs), np.array(nominal)
