"""The ball-floor contact: MuJoCo figures that make the simulated ball follow a ``TwoPhaseBall``.

MuJoCo (elliptic cone, condim 6, 1 ms steps) gives a ball that slides, then rolls, but its three
figures are not those of textbook Coulomb friction: the rolling friction shares the elliptic
friction cone with the sliding friction while the ball slips (the sliding deceleration comes out
well below ``mu * g``), and a freshly kicked ball hops a little. So the three MuJoCo parameters
(sliding friction, rolling friction and the ball's inertia ratio ``I / (m r^2)``, which sets
the switch ratio) are *calibrated*: ``calibrate`` kicks a ball on a bare floor in MuJoCo,
measures the sliding deceleration, the switch ratio and the rolling deceleration, and corrects
the parameters by fixed-point iteration until they match the ``TwoPhaseBall`` (within
``TOLERANCE``). The result is cached per ball and time step; it takes about 0.1-0.3 s once.
"""

from __future__ import annotations

import functools
from dataclasses import dataclass, replace

import mujoco
import numpy as np

from ..errors import ConfigError
from ..world.ball_model import TwoPhaseBall

G = 9.81  #: [m/s^2]
TORSIONAL = 0.005  #: [m] torsional friction (spin about the vertical); not part of the two-phase model
#: ball-floor contact softness: solref (timeconst [s], damping ratio) and solimp. A near-hard
#: impedance keeps the friction-induced hop of a kicked ball below ~1-3 mm (docs/simulator.md).
FLOOR_SOLREF = (0.02, 1.0)
FLOOR_SOLIMP = (0.99, 0.99, 0.001)
REFERENCE_SPEED = 4.0  #: [m/s] the kick speed the calibration is made at (a typical pass)
TOLERANCE = 0.01  #: relative tolerance of the calibration on each of the three figures
SLIP_FRACTION = 0.01  #: the ball rolls once |v - omega x r| < this fraction of the kick speed


@dataclass(frozen=True, slots=True)
class BallPhysics:
    """MuJoCo parameters of the ball and its floor contact."""

    mu_slide: float  #: [1] sliding friction
    mu_torsion: float  #: [m] torsional friction
    mu_roll: float  #: [m] rolling friction
    inertia_ratio: float  #: [1] I / (m r^2) of the ball (0.4: a solid sphere)
    measured: tuple[float, float, float]  #: (acc_slide [m/s^2], k_switch [1], acc_roll [m/s^2]) at REFERENCE_SPEED

    @property
    def friction(self) -> tuple[float, float, float]:
        return (self.mu_slide, self.mu_torsion, self.mu_roll)


def _floor_xml(ball: TwoPhaseBall, dt: float, mu_s: float, mu_r: float, k: float) -> str:
    inertia = k * ball.mass * ball.radius ** 2
    return (f'<mujoco><option timestep="{dt:.9g}" cone="elliptic"/><worldbody>'
            f'<geom type="plane" size="30 30 .1" condim="6" priority="2" friction="{mu_s:.9g} {TORSIONAL} {mu_r:.9g}" '
            f'solref="{FLOOR_SOLREF[0]} {FLOOR_SOLREF[1]}" solimp="{" ".join(map(str, FLOOR_SOLIMP))}"/>'
            f'<body pos="0 0 {ball.radius:.9g}"><freejoint/>'
            f'<inertial pos="0 0 0" mass="{ball.mass:.9g}" diaginertia="{inertia:.9g} {inertia:.9g} {inertia:.9g}"/>'
            f'<geom type="sphere" size="{ball.radius:.9g}" condim="3"/></body></worldbody></mujoco>')


def measure(ball: TwoPhaseBall, dt: float, mu_s: float, mu_r: float, k: float,
            speed: float = REFERENCE_SPEED) -> tuple[float, float, float]:
    """(acc_slide, k_switch, acc_roll) of a ball kicked (no spin) at ``speed`` [m/s] in MuJoCo."""
    m = mujoco.MjModel.from_xml_string(_floor_xml(ball, dt, mu_s, mu_r, k))
    d = mujoco.MjData(m)
    mujoco.mj_step(m, d, int(0.2 / dt))  # settle on the floor
    d.qvel[:] = 0.0
    d.qvel[0] = speed
    r = ball.radius
    t = 0.0
    t_switch = v_switch = None
    samples_t, samples_v = [], []
    for _ in range(int(30.0 / dt)):
        mujoco.mj_step(m, d)
        t += dt
        v = float(d.qvel[0])
        if t_switch is None:
            if abs(v - float(d.qvel[4]) * r) < SLIP_FRACTION * speed:
                t_switch, v_switch = t, v
        elif v < 0.15 * v_switch:
            break
        else:
            samples_t.append(t)
            samples_v.append(v)
    if t_switch is None or len(samples_t) < 10:
        raise ConfigError(f"ball calibration failed: with friction ({mu_s:.4g}, {mu_r:.4g}) and inertia ratio "
                          f"{k:.4g} the ball did not slide then roll")
    ts, vs = np.array(samples_t), np.array(samples_v)
    keep = vs < 0.9 * v_switch
    a_roll = -float(np.polyfit(ts[keep], vs[keep], 1)[0])
    return (speed - v_switch) / t_switch, v_switch / speed, a_roll


def _solve(ball: TwoPhaseBall, dt: float, mu_s: float, k: float, iterations: int, relax: float):
    """Fixed-point iteration on (mu_s, k, rolling scale) from a start point; ``relax`` in (0, 1]
    damps each correction. Returns (BallPhysics or None, the best point seen as (err, mu_s, k, scale))."""
    roll_scale = 1.0
    best = None
    for _ in range(iterations):
        mu_r = roll_scale * ball.acc_roll * ball.radius * (1.0 + k) / G
        a_s, k_sw, a_r = measure(ball, dt, mu_s, mu_r, k)
        errs = (a_s / ball.acc_slide - 1.0, k_sw / ball.k_switch - 1.0, a_r / ball.acc_roll - 1.0)
        worst = max(abs(e) for e in errs)
        if best is None or worst < best[0]:
            best = (worst, mu_s, k, roll_scale, (a_s, k_sw, a_r))
        if worst < TOLERANCE:
            return BallPhysics(mu_s, TORSIONAL, mu_r, k, (a_s, k_sw, a_r)), best
        mu_s *= (ball.acc_slide / a_s) ** relax
        k = max(0.05, k + relax * (1.0 / ball.k_switch - 1.0 / k_sw))
        if abs(errs[2]) >= TOLERANCE:
            roll_scale *= ball.acc_roll / a_r
    return None, best


def calibrate(ball: TwoPhaseBall, dt: float = 0.001) -> BallPhysics:
    """Calibrated MuJoCo ball parameters for ``ball`` at physics step ``dt`` [s] (cached on the
    ball's figures, not its name: the plants of a profile that fixes the ball share one).

    The plain fixed-point iteration converges for most balls in a few steps; where the sliding
    and the switch pull against each other (strong rolling friction beside weak sliding) it
    oscillates, and a damped iteration from its best point takes over."""
    return _calibrated(replace(ball, name=""), float(dt))


@functools.lru_cache(maxsize=64)
def _calibrated(ball: TwoPhaseBall, dt: float) -> BallPhysics:
    k0 = max(1.0 / ball.k_switch - 1.0, 0.05)
    found, best = _solve(ball, dt, 1.3 * ball.acc_slide / G, k0, 12, 1.0)
    for relax in (0.5, 0.25):
        if found is not None:
            return found
        found, best2 = _solve(ball, dt, best[1], best[2], 30, relax)
        best = min(best, best2, key=lambda b: b[0])
    if found is not None:
        return found
    a_s, k_sw, a_r = best[4]
    raise ConfigError(f"ball calibration did not converge for {ball}: closest measured acc_slide {a_s:.3f} m/s^2, "
                      f"k_switch {k_sw:.3f}, acc_roll {a_r:.3f} m/s^2; are the figures physically consistent?")


def floor_friction(ball: TwoPhaseBall, dt: float = 0.001) -> tuple[float, float, float]:
    """(sliding [1], torsional [m], rolling [m]) friction of the floor for ``ball``."""
    return calibrate(ball, dt).friction
