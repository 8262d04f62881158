"""Measure rSim's plant (rc-robosim, raw, no adapter): ball, kicker, redirect, robot response.

    .venv/bin/python tools/probe_rsim.py [--dt-ms 2] [--seed 0]

Prints the figures that docs/simulator.md ("rSim backend") and the ``rsim-like`` plant profile
quote:

1. a ball kicked from rest: its speed ratio after 0.1 s, the sliding deceleration, the
   sliding -> rolling switch (ratio of the kick speed) and the rolling deceleration;
2. the kicker: achieved against commanded speed;
3. kicks on a moving ball at redirect angles 20-110 deg and several incoming speeds: the
   redirect model ``v_out = k n - normal_damping v_in_n + tangential_keep v_in_t`` fitted right
   after the kick and 0.3 s later (scaled by the speed a spin-free ball keeps over 0.3 s), the
   extra bend over those 0.3 s and the speed lost to the spin the kick kept;
4. a robot's response to velocity steps: delay, acceleration, 63 % and 95 % times, gain.

rSim is deterministic; the seed only jitters where the ball meets the kicker plate (+-1 cm).
Needs rc-robosim (``make rsim``).
"""

from __future__ import annotations

import argparse
import math
import sys
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parents[1] / "src"))
from sslcombo.kick_model import RedirectModel  # noqa: E402
from sslcombo.sim.rsim_field import BALL_RADIUS, KICKER_OFFSET  # noqa: E402

FIELD_B = 1  # rSim's Division B
FAR = 1.6  # [m] distance the incoming ball rolls before it reaches the plate
FIELD_X = 2.5  # [m] where the robot stands (rSim coordinates), far from the walls


def _robosim():
    try:
        import robosim
    except ImportError:
        sys.exit("rc-robosim is not installed: `make rsim` builds and installs it")
    return robosim


class Raw:
    """A raw rSim world with zero or one blue robot; state read once per step."""

    def __init__(self, dt_ms: int, ball, robot=None) -> None:
        self.dt = dt_ms / 1000.0
        rs = _robosim()
        robots = [] if robot is None else [[robot[0], robot[1], math.degrees(robot[2])]]
        self.w = rs.SSL(FIELD_B, len(robots), 0, dt_ms, [float(v) for v in ball], robots, [])
        self.st = np.asarray(self.w.get_state())
        self.t = 0.0
        self.v0 = np.array(ball[2:4], dtype=float)

    def step(self, action=None) -> np.ndarray:
        acts = [action] if action is not None else ([[0.0] * 8] if len(self.st) > 5 else [])
        self.w.step(acts)
        self.st = np.asarray(self.w.get_state())
        self.t += self.dt
        return self.st

    @property
    def ball_v(self) -> np.ndarray:
        return self.st[3:5]


def ball_track(dt_ms: int, v0: float, seconds: float) -> tuple[np.ndarray, np.ndarray]:
    """A ball kicked from rest by a robot at rest (rSim's kicker) along +x from near the -x wall:
    times [s] after the kick (the middle of each step, since rSim's velocity is the step's mean)
    and speeds [m/s], until ``seconds`` or until the ball nears the +x wall."""
    x0 = -4.2
    w = Raw(dt_ms, [x0 + KICKER_OFFSET + BALL_RADIUS + 0.001, 0.0, 0.0, 0.0], robot=(x0, 0.0, 0.0))
    w.step()
    w.step([0, 0, 0, 0, 0, v0, 0, 0])
    v = [float(np.hypot(*w.ball_v))]
    while len(v) * w.dt < seconds and w.st[0] < 4.3:
        w.step()
        v.append(float(np.hypot(*w.ball_v)))
    return (np.arange(len(v)) + 0.5) * w.dt, np.array(v)


def ball_profile(dt_ms: int, v0: float) -> dict:
    """Early drop, sliding and rolling decelerations and the switch of a ball kicked at ``v0``."""
    t, v = ball_track(dt_ms, v0, 6.0)
    dt = t[1] - t[0]
    a = -np.diff(v) / dt  # deceleration between step i and i + 1
    slide = float(np.median(a[: max(3, int(0.03 / dt))]))
    k_start = float(v[0] + slide * dt / 2)  # back to the kick instant
    sw = np.flatnonzero(a < 0.5 * slide)
    i_sw = int(sw[0]) + 1 if len(sw) else len(t) - 1
    roll_mask = (t > t[i_sw] + 0.05) & (t < t[i_sw] + 2.0) & (v > 0.3)
    roll = -np.polyfit(t[roll_mask], v[roll_mask], 1)[0] if roll_mask.sum() > 5 else math.nan
    return {"kick": v0, "v_first": k_start, "ratio_0.1s": float(np.interp(0.1, t, v)) / k_start,
            "acc_slide": slide, "t_switch": float(t[i_sw]), "k_switch": float(v[i_sw]) / k_start, "acc_roll": roll}


def arrival_speed(dt_ms: int, v0: float, d: float) -> float:
    """[m/s] speed of a ball placed at v0 (no spin, as rSim places it) after rolling d metres."""
    w = Raw(dt_ms, [0.0, 0.0, v0, 0.0])
    x = 0.0
    while x < d:
        st = w.step()
        if np.hypot(*st[3:5]) < 1e-3:
            return 0.0
        x = st[0]
    return float(np.hypot(*w.ball_v))


def start_speed(dt_ms: int, target: float, d: float) -> float:
    """The placement speed that arrives at ``target`` [m/s] after ``d`` [m] (bisection)."""
    lo, hi = target, target * 3 + 2.0
    for _ in range(30):
        mid = 0.5 * (lo + hi)
        if arrival_speed(dt_ms, mid, d) < target:
            lo = mid
        else:
            hi = mid
    return 0.5 * (lo + hi)


def redirect_run(dt_ms: int, heading: float, v_start: float, back: np.ndarray, kick: float, lateral: float):
    """One kick on a moving ball: the robot at rest with ``heading``, the ball coming from ``back``
    (unit vector from the plate towards where the ball starts) at v_start, fired as ON_CONTACT."""
    n = np.array([math.cos(heading), math.sin(heading)])
    tang = np.array([-n[1], n[0]])
    robot = np.array([FIELD_X, 0.0])
    contact = robot + n * (KICKER_OFFSET + BALL_RADIUS) + tang * lateral
    start = contact + back * FAR
    u = -back
    w = Raw(dt_ms, [start[0], start[1], u[0] * v_start, u[1] * v_start], robot=(robot[0], robot[1], heading))
    prev_v, fire, v_in = w.ball_v.copy(), False, None
    out0, t_kick, hist = None, None, []
    while w.t < 2.5:
        st = w.step([0, 0, 0, 0, 0, kick if fire else 0.0, 0, 0])
        if fire:
            out0, t_kick, fire = w.ball_v.copy(), w.t, False
        elif t_kick is None and st[11] > 0.5:
            fire, v_in = True, prev_v.copy()
        if t_kick is not None:
            hist.append((w.t - t_kick, *w.ball_v, *w.st[0:2]))
            if w.t - t_kick >= 0.3 + 1e-9:
                break
        prev_v = w.ball_v.copy()
    if t_kick is None:
        return None
    h = np.array(hist)
    return {"n": n, "v_in": v_in, "v_out0": out0, "v_out03": h[-1, 1:3], "pos": h[0, 3:5]}


def spin_free_ratio(dt_ms: int, v: np.ndarray, seconds: float = 0.3) -> float:
    """Speed ratio after ``seconds`` of a ball placed moving at v with no spin (a kick from rest)."""
    w = Raw(dt_ms, [0.0, 0.0, float(v[0]), float(v[1])])
    w.step()
    v1 = float(np.hypot(*w.ball_v))
    while w.t < seconds + w.dt - 1e-9:
        w.step()
    return float(np.hypot(*w.ball_v)) / v1


def fit(rows: list, key: str, kick_gain: float) -> tuple[float, float]:
    """Least-squares normal_damping and tangential_keep of v_out = k n - nd v_in_n + tk v_in_t."""
    a_n, b_n, a_t, b_t = [], [], [], []
    for r in rows:
        n = r["n"]
        t = np.array([-n[1], n[0]])
        vin_n, vin_t = float(r["v_in"] @ n), float(r["v_in"] @ t)
        out = r[key]
        a_n.append(-vin_n)
        b_n.append(float(out @ n) - kick_gain * r["kick"])
        a_t.append(vin_t)
        b_t.append(float(out @ t))
    a_n, b_n, a_t, b_t = map(np.array, (a_n, b_n, a_t, b_t))
    return float(a_n @ b_n / (a_n @ a_n)), float(a_t @ b_t / (a_t @ a_t))


def robot_step(dt_ms: int, cmd: tuple[float, float, float], seconds: float = 1.5) -> dict:
    """A robot at rest commanded (forward, left, angular): delay, acceleration, 63/95 % times, gain."""
    w = Raw(dt_ms, [-4.0, 2.5, 0.0, 0.0], robot=(0.0, 0.0, 0.0))
    ts, vs = [], []
    linear = cmd[2] == 0.0
    target = math.hypot(cmd[0], cmd[1]) if linear else cmd[2]
    while w.t < seconds:
        st = w.step([0, cmd[0], cmd[1], cmd[2], 0, 0, 0, 0])
        ts.append(w.t)
        vs.append(math.hypot(st[8], st[9]) if linear else math.radians(st[10]))
    t, v = np.array(ts), np.array(vs)
    final = float(v[-20:].mean())

    def first(frac: float) -> float:
        i = np.flatnonzero(v >= frac * final)
        return float(t[i[0]]) if len(i) else math.nan

    ramp = (v > 0.1 * final) & (v < 0.6 * final)
    slope, icpt = np.polyfit(t[ramp], v[ramp], 1) if ramp.sum() >= 2 else (math.nan, math.nan)
    return {"cmd": cmd, "gain": final / target, "delay": -icpt / slope, "acc": slope,
            "t63": first(0.632), "t95": first(0.95)}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--dt-ms", type=int, default=2, help="rSim step [ms] (the engine's default is 2)")
    ap.add_argument("--seed", type=int, default=0)
    args = ap.parse_args(argv)
    dt = args.dt_ms
    rng = np.random.default_rng(args.seed)
    print(f"rSim (rc-robosim) plant, {dt} ms steps, seed {args.seed}\n")

    print("1. ball kicked from rest (rSim's kicker, robot at rest)")
    print(f"{'kick':>6} {'v0':>10} {'v(0.1s)/v0':>10} {'slide':>8} {'switch t':>9} {'k_switch':>8} {'roll':>7}")
    profiles = [ball_profile(dt, v0) for v0 in (2.0, 4.0, 6.0)]
    for p in profiles:
        print(f"{p['kick']:6.2f} {p['v_first']:10.3f} {p['ratio_0.1s']:10.3f} {p['acc_slide']:8.2f} "
              f"{p['t_switch']:9.3f} {p['k_switch']:8.3f} {p['acc_roll']:7.3f}")
    print("   [m/s, m/s, 1, m/s^2, s, 1, m/s^2]\n")

    print("2. kicker: achieved / commanded speed (speed over the kick step, ball at rest at the plate)")
    gains = []
    for v0 in (1.0, 2.5, 4.0, 6.5):
        t, v = ball_track(dt, v0, 0.02)
        achieved = v[0] + (v[1] - v[2]) / (t[2] - t[1]) * t[0]  # the step's mean speed, back to the kick instant
        gains.append(achieved / v0)
        print(f"   commanded {v0:4.2f} m/s -> {achieved:.3f} m/s ({achieved / v0:.3f})")
    kick_gain = float(np.mean(gains))
    print()

    print("3. kick on a moving ball (robot at rest, heading from the nominal rSim model 0.2 / 1.0)")
    nominal = RedirectModel(0.2, 1.0)
    rows = []
    print(f"{'angle':>5} {'v_in':>5} {'kick':>5} {'redirect':>8} {'nd_0':>6} {'tk_0':>6} {'bend':>6} "
          f"{'kept':>6} {'loss':>6} {'nd_.3':>6} {'tk_.3':>6}")
    for v_arr in (1.0, 2.0, 3.0):
        v_start = start_speed(dt, v_arr, FAR)
        for angle in (20, 45, 70, 90, 110):
            kick = 2.5
            back = np.array([1.0, 0.0])  # the ball comes along -x ...
            out_dir = np.array([math.cos(math.radians(angle)), math.sin(math.radians(angle))])  # ... leaves at angle
            heading = nominal.heading_for(kick, -back * v_arr, out_dir)
            if heading is None:
                print(f"{angle:5d} {v_arr:5.1f} {kick:5.1f}   no heading reaches it")
                continue
            r = redirect_run(dt, heading, v_start, back, kick, float(rng.uniform(-0.01, 0.01)))
            if r is None:
                print(f"{angle:5d} {v_arr:5.1f} {kick:5.1f}   the ball never reached the plate")
                continue
            r["kick"] = kick
            ratio = spin_free_ratio(dt, r["v_out0"])
            r["v_out03s"] = r["v_out03"] / ratio  # as if it had decelerated like a spin-free ball
            d0 = math.atan2(r["v_out0"][1], r["v_out0"][0])
            d3 = math.atan2(r["v_out03"][1], r["v_out03"][0])
            bend = math.remainder(d3 - d0, 2 * math.pi)
            toward = math.remainder(math.atan2(-back[1], -back[0]) - d0, 2 * math.pi)  # the incoming direction
            r["bend"] = math.degrees(bend if toward >= 0 else -bend)  # > 0: towards where the ball came from
            r["kept_03"] = float(np.hypot(*r["v_out03"]) / np.hypot(*r["v_out0"]))
            r["loss"] = 1.0 - float(np.hypot(*r["v_out03"]) / np.hypot(*r["v_out0"])) / ratio
            vin_u = r["v_in"] / np.linalg.norm(r["v_in"])
            r["redirect"] = math.degrees(math.acos(float(np.clip(-vin_u @ (r["v_out0"] / np.linalg.norm(r["v_out0"])),
                                                                 -1, 1))))
            nd0, tk0 = fit([r], "v_out0", kick_gain)
            nd3, tk3 = fit([r], "v_out03s", kick_gain)
            print(f"{angle:5d} {np.hypot(*r['v_in']):5.2f} {kick:5.1f} {r['redirect']:8.1f} {nd0:6.3f} {tk0:6.3f} "
                  f"{r['bend']:6.1f} {r['kept_03']:6.3f} {r['loss']:6.3f} {nd3:6.3f} {tk3:6.3f}")
            rows.append(r)
    nd0, tk0 = fit(rows, "v_out0", kick_gain)
    nd3, tk3 = fit(rows, "v_out03s", kick_gain)
    bends = np.array([r["bend"] for r in rows])
    kept = np.array([r["kept_03"] for r in rows])
    losses = np.array([r["loss"] for r in rows])
    print("   [deg, m/s, m/s, deg, 1, 1, deg, 1, 1, 1, 1]; bend: over the 0.3 s after the kick, > 0 towards the "
          "incoming ball's direction; kept: speed after 0.3 s / right after; loss: against a spin-free ball")
    print(f"   fit over {len(rows)} kicks, right after: normal_damping {nd0:.3f}, tangential_keep {tk0:.3f}; "
          f"0.3 s after: {nd3:.3f}, {tk3:.3f}")
    print(f"   extra bend over 0.3 s: median {np.median(bends):.1f} deg (range {bends.min():.1f} to {bends.max():.1f}); "
          f"speed lost to kept spin: median {np.median(losses) * 100:.0f} % "
          f"(range {losses.min() * 100:.0f} to {losses.max() * 100:.0f} %); speed kept after 0.3 s: median "
          f"{np.median(kept):.2f} (range {kept.min():.2f}-{kept.max():.2f}; a kick from rest keeps "
          f"{spin_free_ratio(dt, np.array([2.5, 0.0])):.2f} at 2.5 m/s)\n")

    print("4. robot response to a velocity step from rest (rSim's motors; no firmware caps)")
    for cmd in ((0.1, 0.0, 0.0), (0.5, 0.0, 0.0), (1.0, 0.0, 0.0), (0.0, 0.5, 0.0), (0.0, 0.0, 2.0)):
        r = robot_step(dt, cmd)
        unit = "m/s^2" if cmd[2] == 0.0 else "rad/s^2"
        print(f"   forward {cmd[0]:.1f} left {cmd[1]:.1f} angular {cmd[2]:.1f}: gain {r['gain']:.3f}, "
              f"delay {r['delay'] * 1000:.1f} ms, acceleration {r['acc']:.2f} {unit}, "
              f"63 % at {r['t63'] * 1000:.0f} ms, 95 % at {r['t95'] * 1000:.0f} ms")
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
