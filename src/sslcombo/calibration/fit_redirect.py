"""Redirects seen by vision: each one's incoming and outgoing ball, and the models fitted to them.

**One redirect.** The pass is fitted as a straight kick with the calibrated ball (``fit_launch``);
the contact is where that line meets the plane a ball radius in front of the redirecting robot's
kicker face, which gives the incoming velocity ``v_in``. The outgoing ball is fitted from the
contact on with the two-phase ball *with spin*: the kick sets the velocity ``v_out``; the ball
still spins as if rolling at ``spin * v_in`` (0: the kick zeroes the spin, 1: it keeps a rolling
ball's spin, as grSim and rSim do), so its contact point slips at ``v_out - spin * v_in`` and
friction pulls the ball along minus that slip at ``acc_slide`` until it rolls, after
``(1 - k_switch) |slip| / acc_slide``, at ``k v_out + (1 - k) spin v_in``: the *settled*
velocity, bent towards the incoming direction; then it rolls straight at ``acc_roll``. The
*launch-equivalent* velocity ``settled / k_switch`` is the fresh kick that the AI's two-phase
model would turn into the same rolling ball. The tail of the track after the slide also gives a
model-free settled direction, which the hold-out tests use; the spin share is the one that turns
``v_out`` (fitted to the early slide) into that direction (``fit_outgoing`` says why).

**The models.** ``MODELS`` are the candidates (``immediate``: the physical law fitted to the
velocity just after the kick, no bend; ``settled``: the linear law fitted straight to the
launch-equivalent velocity, factors free; ``physical+spin``: the physical law plus the spin kept,
i.e. a bend ``b v_in`` with ``b = (1 - k) spin / k``, folded into a settled law; ``settled+table``:
``settled`` plus a smooth correction of the direction over incidence and speed ratio), each fitted by robust least squares to all
redirects' (achieved kick, heading, ``v_in``) -> velocity and compared by k-fold cross-validation
on the settled direction (``cross_validate``); ``docs/calibration.md`` has the figures.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np
from scipy.optimize import least_squares

from ..errors import ConfigError
from ..kick_model import PHYSICAL_RANGES, SETTLED_RANGES, RedirectModel
from ..stp.skills.spin_aim import spin_positions
from ..world.ball_model import TwoPhaseBall
from .fit_ball import KickData, fit_launch
from .tracks import Series

SPIN_BOUNDS = (0.0, 1.5)  #: [1] spin kept through the kick, as a share of the incoming rolling spin
TAIL_MIN = 8  #: detections needed after the slide for a model-free settled direction
TAIL_SPAN = 0.2  #: [m] and the distance they must span
VELOCITY_SCALE = 0.08  #: [m/s] soft-L1 scale of the model fits
EARLY_SHARE = 0.75  #: ``v_out`` is fitted to the detections of the first this share of the fitted slide ...
EARLY_MIN = 8  #: ... and at least this many
SPIN_DIRECTION_MIN = 0.2  #: [1] the spin share from the settled direction needs |sin(v_in, settled)| >= this


@dataclass(frozen=True, slots=True)
class RedirectData:
    """One redirect as seen: the pass, the redirecting robot, its kick, the ball's detections."""

    passer: tuple[str, int]
    robot: tuple[str, int]  #: the redirecting robot
    commanded: float  #: [m/s] its commanded kick
    kick: float  #: [m/s] its achieved kick (the kicker calibration)
    pose: tuple[float, float, float]  #: x, y [m], theta [rad] of the robot (its detections before the contact)
    kick_window: tuple[float, float]  #: [s] the control step whose feedback said it kicked
    pass_kick: KickData  #: the pass: the ball at rest, the passer's kick window, detections until the contact
    outgoing: Series  #: detections from the contact on
    face: float  #: [m] kicker offset + ball radius: the ball's centre at contact, in front of the robot's centre


@dataclass(frozen=True, slots=True)
class RedirectSample:
    """One redirect, measured."""

    kick: float  #: [m/s] achieved kick
    heading: np.ndarray  #: (2,) unit kicker normal
    v_in: np.ndarray  #: [m/s] (2,) incoming velocity at the contact
    v_out: np.ndarray  #: [m/s] (2,) outgoing velocity just after the kick
    spin: float  #: [1] spin kept (0..1.5)
    v_settled: np.ndarray  #: [m/s] (2,) velocity when the ball rolls again
    v_launch: np.ndarray  #: [m/s] (2,) the launch-equivalent fresh kick (settled / k_switch)
    settle_time: float  #: [s] from the kick to rolling
    tail_angle: float  #: [rad] model-free direction of the track after the slide (nan: too short)
    rms: float  #: [m] rms position residual of the outgoing fit
    incidence: float  #: [rad] angle between the reversed incoming ball and the kicker normal
    redirect_angle: float  #: [rad] angle between the reversed incoming ball and the settled ball

    @property
    def settled_angle(self) -> float:
        """[rad] the measured settled direction: the tail's when there is one, else the fit's."""
        if math.isfinite(self.tail_angle):
            return self.tail_angle
        return math.atan2(self.v_settled[1], self.v_settled[0])


def contact(ball: TwoPhaseBall, data: RedirectData):
    """(contact time [s], contact point [m], incoming velocity [m/s]) from the pass's fitted line."""
    k = data.pass_kick
    launch = fit_launch(ball, k)
    u = np.array([math.cos(launch.angle), math.sin(launch.angle)])
    x, y, th = data.pose
    n = np.array([math.cos(th), math.sin(th)])
    un = float(u @ n)
    if un > -0.05:
        raise ConfigError(f"redirect by {data.robot}: the pass does not come at the kicker face (u.n = {un:.2f})")
    s = (data.face - float((k.rest - np.array([x, y])) @ n)) / un
    t_c = launch.t0 + float(ball.time_to_distance(launch.speed, s))
    speed = float(ball.speed_after_distance(launch.speed, s))
    if not (math.isfinite(t_c) and speed > 0.05):
        raise ConfigError(f"redirect by {data.robot}: the pass stops {s:.2f} m short of the robot")
    return t_c, k.rest + u * s, u * speed


@dataclass(frozen=True, slots=True)
class Outgoing:
    """The ball after a kick, fitted to its detections with the two-phase ball and the spin kept."""

    v_out: np.ndarray  #: [m/s] (2,) velocity just after the kick
    spin: float  #: [1] share of the incoming rolling spin kept (``SPIN_BOUNDS``)
    v_settled: np.ndarray  #: [m/s] (2,) velocity when the ball rolls again
    settle_time: float  #: [s] from the kick to rolling
    tail_angle: float  #: [rad] model-free direction of the track after the slide (nan: too short)
    rms: float  #: [m] rms position residual


def fit_spun(ball: TwoPhaseBall, t, xy, p_c, v_in, scale: float):
    """The spun path (``spin_positions``) fitted to the detections ``xy`` [m] at ``t`` [s] after the
    kick by robust least squares over the kick point (from ``p_c`` [m]), ``v_out`` and the share of
    the spin of a ball rolling at ``v_in`` [m/s], from two spin starts: (kick point [m], ``v_out``
    [m/s], share [1], per-detection residuals [m])."""
    j = min(len(t) - 1, 5)
    v0 = (xy[j] - xy[0]) / max(t[j] - t[0], 1e-3)

    def residuals(p):
        return (spin_positions(ball, p[0:2], p[2:4], p[4] * v_in, t) - xy).ravel()

    best = None
    for spin in (0.2, 0.9):
        r = least_squares(residuals, [p_c[0], p_c[1], v0[0], v0[1], spin],
                          bounds=([-np.inf] * 4 + [SPIN_BOUNDS[0]], [np.inf] * 4 + [SPIN_BOUNDS[1]]),
                          loss="soft_l1", f_scale=scale, x_scale=[0.005, 0.005, 0.05, 0.05, 0.1], max_nfev=200)
        if best is None or r.cost < best.cost:
            best = r
    p = best.x
    return p[0:2], p[2:4], float(p[4]), np.linalg.norm(residuals(p).reshape(-1, 2), axis=1)


def _slide_time(ball: TwoPhaseBall, v_out, spin: float, v_in) -> float:
    """[s] how long a ball kicked to ``v_out`` with ``spin`` of a ball rolling at ``v_in`` slides."""
    return float(np.linalg.norm(v_out - spin * v_in)) * (1.0 - ball.k_switch) / ball.acc_slide


def _tail_direction(ball: TwoPhaseBall, t, xy, v_out, spin, v_in) -> float:
    """[rad] the model-free direction of the detections after the slide ``v_out``/``spin`` implies (nan: too short)."""
    tail = t > _slide_time(ball, v_out, spin, v_in) + 0.05
    if tail.sum() < TAIL_MIN:
        return math.nan
    seg = xy[tail]
    d = seg[-1] - seg[0]
    if math.hypot(d[0], d[1]) < TAIL_SPAN:
        return math.nan
    axis = np.linalg.svd(seg - seg.mean(axis=0), full_matrices=False)[2][0]
    axis = axis if axis @ d > 0 else -axis
    return math.atan2(axis[1], axis[0])


def spin_from_direction(k_switch: float, v_out, v_in, direction: float) -> float | None:
    """[1] the share of the incoming rolling spin that turns ``v_out`` [m/s] into a settled ball
    going in ``direction`` [rad] (``k v_out + (1 - k) spin v_in`` along it), or None when the
    incoming ball's line is too near that direction to tell (``SPIN_DIRECTION_MIN``), or it was at rest."""
    e = np.array([-math.sin(direction), math.cos(direction)])
    across = float(e @ np.asarray(v_in, dtype=float))
    if not abs(across) > SPIN_DIRECTION_MIN * float(np.linalg.norm(v_in)):  # also a ball from rest
        return None
    return -k_switch * float(e @ np.asarray(v_out, dtype=float)) / ((1.0 - k_switch) * across)


def fit_outgoing(ball: TwoPhaseBall, t, xy, p_c, v_in, scale: float = 0.004) -> Outgoing:
    """Fit the detections ``xy`` [m] (n, 2) at ``t`` [s] after a kick (``t`` from the contact) at about
    ``p_c`` [m] of a ball that came in at ``v_in`` [m/s] (its rolling spin).

    Three steps. (1) The spun path (``spin_positions``: kick point, ``v_out`` and the spin free) over
    the whole track gives the slide's length and, after it, the model-free settled direction
    (the tail's line). (2) ``v_out`` is refitted over the first ``EARLY_SHARE`` of that slide
    only. (3) The spin share is the one that turns that ``v_out`` into the tail's direction
    (``spin_from_direction``). Why not the whole-track fit's share: the constant-deceleration slide
    and roll do not draw a real (MuJoCo's) spun ball over a whole track, and the fit paid for the
    mismatch with the spin, turning ``v_out`` towards the settled direction by 1-4 degrees and
    finding a share of 0.6-0.7 where the ball's settled direction says 0.85 (docs/calibration.md).
    Without a tail (a short track) the whole-track fit's share is kept. ``rms`` is the whole-track
    fit's residual."""
    t, xy = np.asarray(t, dtype=float), np.asarray(xy, dtype=float)
    v_in = np.asarray(v_in, dtype=float)
    p_fit, v_out, spin, err = fit_spun(ball, t, xy, p_c, v_in, scale)
    tail_angle = _tail_direction(ball, t, xy, v_out, spin, v_in)
    if math.isfinite(tail_angle):
        early = t <= max(EARLY_SHARE * _slide_time(ball, v_out, spin, v_in), t[min(EARLY_MIN, len(t)) - 1])
        _, v_early, _, _ = fit_spun(ball, t[early], xy[early], p_fit, v_in, scale)
        s_dir = spin_from_direction(ball.k_switch, v_early, v_in, tail_angle)
        if s_dir is not None:
            v_out, spin = v_early, float(np.clip(s_dir, *SPIN_BOUNDS))
    v_set = ball.k_switch * v_out + (1.0 - ball.k_switch) * spin * v_in
    return Outgoing(np.array(v_out), spin, v_set, _slide_time(ball, v_out, spin, v_in), tail_angle,
                    float(np.sqrt(np.mean(err ** 2))))


def measure(ball: TwoPhaseBall, data: RedirectData, scale: float = 0.004) -> RedirectSample:
    """Fit one redirect's incoming and outgoing ball."""
    t_c, p_c, v_in = contact(ball, data)
    tr = data.outgoing
    keep = tr.t > t_c + 0.012
    t, xy = tr.t[keep] - t_c, tr.xy[keep]
    if len(t) < 10:
        raise ConfigError(f"redirect by {data.robot}: only {len(t)} detections of the outgoing ball")
    o = fit_outgoing(ball, t, xy, p_c, v_in, scale)
    v_out, spin, v_set, t_sl, tail_angle = o.v_out, o.spin, o.v_settled, o.settle_time, o.tail_angle
    x, y, th = data.pose
    n = np.array([math.cos(th), math.sin(th)])
    back = -v_in / np.linalg.norm(v_in)
    return RedirectSample(data.kick, n, v_in, v_out, spin, v_set, v_set / ball.k_switch, t_sl, tail_angle,
                          o.rms, _angle_between(back, n), _angle_between(back, v_set))


def signed_angle(a, b) -> float:
    """[rad] the angle from vector ``a`` to vector ``b``, in [-pi, pi]."""
    return math.atan2(a[0] * b[1] - a[1] * b[0], a[0] * b[0] + a[1] * b[1])


def _angle_between(a, b) -> float:
    return abs(signed_angle(a, b))


# -- the models ---------------------------------------------------------------------------------
def _design(samples) -> tuple[np.ndarray, np.ndarray, np.ndarray]:
    """Columns kick * n, -v_n, v_t (each (N, 2)) of the linear redirect law."""
    n = np.stack([s.heading for s in samples])
    v = np.stack([s.v_in for s in samples])
    vn = np.sum(v * n, axis=1)[:, None] * n
    kick = np.array([s.kick for s in samples])[:, None] * n
    return kick, -vn, v - vn


def _fit_linear(samples, target: np.ndarray, ranges: dict, fixed_gain: bool) -> np.ndarray:
    """(gain, normal damping, tangential keep) of ``target`` ~ gain kick n - d v_n + t v_t, within ``ranges``."""
    kick, mvn, vt = _design(samples)
    keys = ("kick_gain", "normal_damping", "tangential_keep")
    lo = [ranges[k][0] for k in keys]
    hi = [ranges[k][1] for k in keys]
    if fixed_gain:
        lo[0], hi[0] = 1.0 - 1e-9, 1.0 + 1e-9

    def residuals(p):
        return (p[0] * kick + p[1] * mvn + p[2] * vt - target).ravel()

    x0 = np.clip([1.0, 0.2, 0.8], np.array(lo) + 1e-9, np.array(hi) - 1e-9)
    r = least_squares(residuals, x0, bounds=(lo, hi), loss="soft_l1", f_scale=VELOCITY_SCALE)
    return r.x


@dataclass(frozen=True, slots=True)
class FittedModel:
    """One candidate fitted to a set of redirects: what it predicts for the launch-equivalent velocity."""

    name: str
    model: RedirectModel  #: the law the AI would invert (settled for every candidate but "immediate")
    bend: float  #: [1] the bend term folded into it (0: none)
    correction: np.ndarray | None = None  #: "table": coefficients of the direction correction [rad]
    #: "physical+spin": the physical law of the velocity just after the kick, with the spin kept
    #: (``spin_kept = bend k / (1 - k)``), for an aim that follows the bent path (``stp.skills.spin_aim``)
    physical: RedirectModel | None = None

    def predict(self, samples) -> np.ndarray:
        """[m/s] (N, 2) predicted launch-equivalent velocities."""
        out = np.stack([self.model.outgoing(s.kick, s.heading, s.v_in) for s in samples])
        if self.correction is not None:
            a = _features(samples) @ self.correction
            c, s_ = np.cos(a), np.sin(a)
            out = np.stack([c * out[:, 0] - s_ * out[:, 1], s_ * out[:, 0] + c * out[:, 1]], axis=1)
        return out


def _features(samples) -> np.ndarray:
    """Smooth terms of the direction correction: 1, incidence, incidence^2, |v_in| / kick, and their product."""
    inc = np.array([s.incidence for s in samples])
    ratio = np.array([np.linalg.norm(s.v_in) / max(s.kick, 0.1) for s in samples])
    return np.stack([np.ones_like(inc), inc, inc * inc, ratio, inc * ratio], axis=1)


def _signed(a) -> np.ndarray:
    return np.remainder(np.asarray(a) + math.pi, 2 * math.pi) - math.pi


def fit_model(name: str, samples, k_switch: float) -> FittedModel:
    """Fit candidate ``name`` (one of ``MODELS``) to ``samples``."""
    if len(samples) < 4:
        raise ConfigError(f"the redirect fit needs at least 4 redirects, got {len(samples)}")
    launch = np.stack([s.v_launch for s in samples])
    if name == "immediate":
        g, d, t = _fit_linear(samples, np.stack([s.v_out for s in samples]), PHYSICAL_RANGES, True)
        return FittedModel(name, RedirectModel(float(d), float(t), 1.0), 0.0)
    if name == "settled":
        g, d, t = _fit_linear(samples, launch, SETTLED_RANGES, False)
        return FittedModel(name, RedirectModel(float(d), float(t), float(g), settled=True), 0.0)
    if name == "physical+spin":
        g, d, t = _fit_linear(samples, np.stack([s.v_out for s in samples]), PHYSICAL_RANGES, False)
        base = RedirectModel(float(d), float(t), float(g))
        pred = np.stack([base.outgoing(s.kick, s.heading, s.v_in) for s in samples])
        v = np.stack([s.v_in for s in samples])
        b_max = (1.0 - k_switch) / k_switch  # all of a rolling ball's spin kept
        b = float(np.clip(np.sum((launch - pred) * v) / max(float(np.sum(v * v)), 1e-9), 0.0, b_max))
        model = RedirectModel(float(np.clip(d - b, *SETTLED_RANGES["normal_damping"])),
                              float(np.clip(t + b, *SETTLED_RANGES["tangential_keep"])), float(g), settled=True)
        return FittedModel(name, model, b, physical=RedirectModel(float(d), float(t), float(g),
                                                                  spin_kept=min(1.0, b / b_max)))
    if name == "settled+table":
        base = fit_model("settled", samples, k_switch)
        pred = base.predict(samples)
        err = _signed(np.arctan2(launch[:, 1], launch[:, 0]) - np.arctan2(pred[:, 1], pred[:, 0]))
        x = _features(samples)
        coef = np.linalg.lstsq(x.T @ x + 1e-3 * np.eye(x.shape[1]), x.T @ err, rcond=None)[0]
        return FittedModel(name, base.model, 0.0, coef)
    raise ConfigError(f"unknown redirect model {name!r}; expected one of {list(MODELS)}")


MODELS = ("immediate", "settled", "physical+spin", "settled+table")  #: the candidates, in the docs' order


@dataclass(frozen=True, slots=True)
class Score:
    """A candidate's held-out errors against the measured settled direction and speed."""

    name: str
    rms_deg: float  #: [deg] rms direction error
    p95_deg: float  #: [deg] 95th percentile of |direction error|
    max_deg: float  #: [deg]
    speed_rms: float  #: [1] rms relative error of the settled speed
    n: int  #: held-out redirects


def direction_errors(fitted: FittedModel, samples) -> tuple[np.ndarray, np.ndarray]:
    """([rad] signed settled-direction errors, [1] relative settled-speed errors) of ``fitted`` on ``samples``."""
    pred = fitted.predict(samples)
    meas = np.array([s.settled_angle for s in samples])
    ang = _signed(np.arctan2(pred[:, 1], pred[:, 0]) - meas)
    launch = np.stack([s.v_launch for s in samples])
    speed = np.linalg.norm(pred, axis=1) / np.linalg.norm(launch, axis=1) - 1.0
    return ang, speed


def cross_validate(name: str, samples, k_switch: float, folds: int, order: np.ndarray) -> Score:
    """k-fold held-out errors of candidate ``name``; fold ``f`` holds out ``order[f::folds]``."""
    n = len(samples)
    folds = max(2, min(folds, n // 2))
    ang, spd = [], []
    for f in range(folds):
        test = order[f::folds]
        train = np.setdiff1d(order, test)
        fitted = fit_model(name, [samples[i] for i in train], k_switch)
        a, s = direction_errors(fitted, [samples[i] for i in test])
        ang.append(a)
        spd.append(s)
    a = np.degrees(np.abs(np.concatenate(ang)))
    s = np.concatenate(spd)
    return Score(name, float(np.sqrt(np.mean(a ** 2))), float(np.percentile(a, 95)), float(a.max()),
                 float(np.sqrt(np.mean(s ** 2))), int(len(a)))
