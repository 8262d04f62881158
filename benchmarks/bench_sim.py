"""Benchmark of the embedded simulator: simulated seconds per wall second, 3v1, 6v6 and 11v11.

Each scene runs ``--seconds`` of simulated play at a 1 ms physics step and a 10 ms control step,
in this process (one core): every robot drives to random waypoints (local velocity commands
through the drive limits), the robot nearest the ball of each team chases it with its kicker
armed (ON_CONTACT), so the ball is kicked around, bounces off walls and robots, and vision frames
(60 Hz, realistic profile: with its 10 ms command delay and 3 % lost commands) are produced.
The controller's run is recorded and replayed by the simulator alone (deterministic: checked),
so "ours" is the simulator's own rate: once with the commands as lists of ``RobotCommand`` (as
the runner sends them) and once as ``CommandArrays`` (the array form, the same step bit for bit).
The baseline, measured in the same run, is raw ``mujoco.mj_step`` on the same model and the
scene's own states: each control step's state, as the simulator had it at its first physics
step, is set and stepped ``substeps`` physics steps in one call, with no Python layer (so the
same contacts, robot against robot and ball, as the scene; the cost of setting the states is
taken off). Rates are simulated seconds per CPU second of this (single-threaded) process, which
is what one free core gives and is far less disturbed than wall-clock time on a shared machine;
the wall-clock rate (with the controller) is printed too. "in mj_step" is the share of a third,
instrumented replay spent inside MuJoCo; "ceiling" is the ratio the scene would have with none
of our per-step overhead (ratio / that share), "mj_step calls / step" how often a control step's
physics is split (vision captures, packets, kicks, and single steps while a robot can reach the
ball). The old baseline (before issue 17's third round), raw ``mj_step`` from the start state
with every robot moving in parallel (no robot contacts), is printed as its own column. Printed:
a table with the rates and their ratios.

    .venv/bin/python benchmarks/bench_sim.py [--seconds 20] [--repeat 3]
    .venv/bin/python benchmarks/bench_sim.py --ball     # the ball calibration and restitution figures
    .venv/bin/python benchmarks/bench_sim.py --realism  # measured radio, drive and kicker-delay effects
    .venv/bin/python benchmarks/bench_sim.py --motion-effects  # the realism's effect on the motion test's loop
"""

from __future__ import annotations

import argparse
import math
import time

import mujoco
import numpy as np
from rich.console import Console
from rich.table import Table

from sslcombo.frames import KickMode, RobotCommand
from sslcombo.sim import CommandArrays, SimConfig, Simulator, robot_specs

WARMUP = 20  #: control steps run before timing
SCENES = (("3v1", "f180-2006", "cmrd2006", 3, 1), ("6v6", "div-b", "modern", 6, 6), ("11v11", "div-a", "modern", 11, 11))


def _setup(field: str, profile: str, blue: int, yellow: int, seed: int,
           control_dt: float = 0.01) -> tuple[Simulator, np.random.Generator]:
    cfg = SimConfig.from_names(field, "realistic", control_dt=control_dt)
    sim = Simulator(cfg, robot_specs(profile, blue, yellow), np.random.default_rng(seed))
    rng = np.random.default_rng(seed + 1)
    f = cfg.field
    poses = {}
    taken: list[tuple[float, float]] = []
    for s in sim.specs:
        while True:
            x = rng.uniform(-f.half_length + 0.2, f.half_length - 0.2)
            y = rng.uniform(-f.half_width + 0.2, f.half_width - 0.2)
            if all(math.hypot(x - a, y - b) > 0.3 for a, b in taken) and math.hypot(x, y) > 0.3:
                break
        taken.append((x, y))
        poses[s.key] = (x, y, rng.uniform(-math.pi, math.pi))
    sim.arrange(poses, ball=(0.0, 0.0, 2.0, 1.0))
    return sim, rng


def _controller(sim: Simulator, rng: np.random.Generator):
    """A cheap team behaviour: random waypoints, the nearest robot of each team chases the ball."""
    f = sim.field
    n = sim.n
    way = np.column_stack([rng.uniform(-f.half_length, f.half_length, n), rng.uniform(-f.half_width, f.half_width, n)])
    vmax = np.array([s.profile.max_speed for s in sim.specs])
    teams = np.array([s.team == "blue" for s in sim.specs])

    def commands(obs_truth) -> list[RobotCommand]:
        poses = sim.robot_poses
        pos = poses[:, :2]
        th = poses[:, 2]
        ball = obs_truth.ball_pos
        d = np.hypot(*(pos - ball).T)
        target = way.copy()
        for mask in (teams, ~teams):
            if mask.any():
                idx = np.flatnonzero(mask)[np.argmin(d[mask])]
                target[idx] = ball
        reached = np.hypot(*(pos - way).T) < 0.2
        if reached.any():
            k = int(reached.sum())
            way[reached] = np.column_stack([rng.uniform(-f.half_length, f.half_length, k),
                                            rng.uniform(-f.half_width, f.half_width, k)])
        delta = target - pos
        dist = np.hypot(delta[:, 0], delta[:, 1])
        speed = np.minimum(vmax, 2.0 * dist)
        vw = delta / np.maximum(dist, 1e-9)[:, None] * speed[:, None]
        c, s = np.cos(th), np.sin(th)
        fwd, left = c * vw[:, 0] + s * vw[:, 1], -s * vw[:, 0] + c * vw[:, 1]
        face = np.arctan2(ball[1] - pos[:, 1], ball[0] - pos[:, 0])
        err = np.remainder(face - th + math.pi, 2 * math.pi) - math.pi
        return [RobotCommand(sp.team, sp.robot_id, forward=float(fwd[i]), left=float(left[i]),
                             angular=float(np.clip(5.0 * err[i], -5, 5)), kick_speed=3.0,
                             kick_mode=KickMode.ON_CONTACT) for i, sp in enumerate(sim.specs)]

    return commands


class _TimedMujoco:
    """Stands in for the ``mujoco`` module inside the simulator: times ``mj_step`` (CPU time of
    the process; the share is taken against the same run's total, timer overhead included in both),
    and keeps MuJoCo's state at the first ``mj_step`` of each control step (``mark()`` starts one):
    the states the raw baseline replays."""

    def __init__(self) -> None:
        self.spent = 0.0
        self.calls = 0
        self.states: list[tuple[np.ndarray, np.ndarray]] = []
        self._new_step = False

    def __getattr__(self, name):
        return getattr(mujoco, name)

    def mark(self) -> None:
        self._new_step = True

    def mj_step(self, m, d, nstep=1):
        if self._new_step:
            self.states.append((d.qpos.copy(), d.qvel.copy()))
            self._new_step = False
        t = time.process_time()
        mujoco.mj_step(m, d, nstep)
        self.spent += time.process_time() - t
        self.calls += 1


def raw_rate(model, states, substeps: int, repeat: int = 3) -> float:
    """[physics steps per CPU s] raw ``mj_step`` on the scene's own states: each control step's
    state (as the simulator had it at its first physics step: robot velocities after the drive)
    is set, then one ``mj_step(model, data, substeps)``; the same contacts as the scene, with no
    Python layer. The cost of setting the states (the same loop without ``mj_step``) is taken
    off. Best of ``repeat``."""
    d = mujoco.MjData(model)
    best = math.inf
    for _ in range(repeat):
        t = time.process_time()
        for q, v in states:
            d.qpos[:] = q
            d.qvel[:] = v
            mujoco.mj_step(model, d, substeps)
        t = time.process_time() - t
        t0 = time.process_time()
        for q, v in states:
            d.qpos[:] = q
            d.qvel[:] = v
        best = min(best, t - (time.process_time() - t0))
    return len(states) * substeps / best


def run_scene(field: str, profile: str, blue: int, yellow: int, seconds: float, seed: int = 0,
              control_dt: float = 0.01) -> dict:
    """One scene: the test controller drives it once (timed: simulator + controller, CPU and wall
    clock), recording its commands and ball resets; the simulator alone then replays them on a
    fresh, identical simulator (timed: the simulator's rate; the same seed gives the same run,
    checked), once with the commands as ``RobotCommand`` lists and once as ``CommandArrays``, and
    once more with ``mj_step`` timed (its share, and the states of the raw baseline). The old
    baseline, raw ``mj_step`` from the start state with every robot moving in parallel (no robot
    contacts), is measured first."""
    import sslcombo.sim.simulator as simulator_module

    sim, rng = _setup(field, profile, blue, yellow, seed, control_dt)
    ctrl = _controller(sim, rng)
    steps = int(round(seconds / sim.config.control_dt))
    # the old baseline: raw mj_step on a copy of the same start state, robots moving apart, no Python layer
    m = sim.model
    d = mujoco.MjData(m)
    d.qpos[:] = sim.data.qpos
    d.qvel[:] = sim.data.qvel
    d.qvel[6::3] = 0.5
    d.qvel[7::3] = 0.3
    nphys = steps * sim.config.substeps
    t0 = time.process_time()
    mujoco.mj_step(m, d, nphys)
    apart = time.process_time() - t0
    truth = sim.truth()
    script: list = []  # (commands, ball reset or None) per step, warm-up included
    for _ in range(WARMUP):  # loads the numba kernels and warms caches; not timed
        cmds = ctrl(truth)
        script.append((cmds, None))
        truth = sim.step(cmds).truth
    kicks = touches = frames = 0
    w0 = time.perf_counter()
    t0 = time.process_time()
    for _ in range(steps):
        cmds = ctrl(truth)
        obs = sim.step(cmds)
        truth = obs.truth
        frames += len(obs.frames)
        reset = None
        for e in obs.events:
            kicks += e.kind == "kick"
            touches += e.kind == "touch"
            if e.kind in ("goal", "out") and not any(sim.ball_gap(0.0, 0.0, i) < 0.01 for i in range(sim.n)):
                reset = (0.0, 0.0, float(rng.uniform(-2, 2)), float(rng.uniform(-2, 2)))
        if reset is not None:
            sim.place_ball(*reset)
        script.append((cmds, reset))
    with_ctrl = time.process_time() - t0
    wall = time.perf_counter() - w0
    final = sim.data.qpos.copy()
    arrays = [(CommandArrays.of(cmds, sim.index), reset) for cmds, reset in script]

    def replay(script, timed=None) -> float:
        rsim, _ = _setup(field, profile, blue, yellow, seed, control_dt)
        for cmds, _ in script[:WARMUP]:
            rsim.step(cmds)
        if timed is not None:
            simulator_module.mujoco = timed
        try:
            t = time.process_time()
            for cmds, reset in script[WARMUP:]:
                if timed is not None:
                    timed.mark()
                rsim.step(cmds)
                if reset is not None:
                    rsim.place_ball(*reset)
            t = time.process_time() - t
        finally:
            simulator_module.mujoco = mujoco
        if not np.array_equal(rsim.data.qpos, final):
            raise RuntimeError("the replay differs from the recorded run: the simulator is not deterministic")
        return t

    ours = replay(script)
    ours_arrays = replay(arrays)
    timed = _TimedMujoco()
    share_total = replay(script, timed)
    sim_s = steps * sim.config.control_dt
    raw = raw_rate(m, timed.states, sim.config.substeps) * sim.config.physics_dt
    return {"ours": sim_s / ours, "ours_arrays": sim_s / ours_arrays, "ours_with_ctrl": sim_s / with_ctrl,
            "raw": raw, "apart": sim_s / apart,
            "wall_with_ctrl": sim_s / wall, "physics_share": timed.spent / max(share_total, 1e-9),
            "calls_per_step": timed.calls / steps,
            "kicks": kicks, "touches": touches, "frames": frames}


def ball_report() -> None:
    """The calibrated ball: MuJoCo parameters, measured phases per kick speed, hop, restitution."""
    from sslcombo.sim.ball_physics import calibrate, measure
    from sslcombo.world.ball_model import load_ball

    ball = load_ball()
    phys = calibrate(ball)
    con = Console(width=130)
    con.print(f"target (data/ball.toml): acc_slide {ball.acc_slide} m/s^2, k_switch {ball.k_switch}, "
              f"acc_roll {ball.acc_roll} m/s^2")
    con.print(f"calibrated: mu_slide {phys.mu_slide:.4f}, mu_roll {phys.mu_roll:.6f} m, torsional "
              f"{phys.mu_torsion} m, inertia ratio I/(m r^2) {phys.inertia_ratio:.4f}")
    t = Table(title="ball kicked without spin on the bare floor (MuJoCo, 1 ms)")
    for col in ("kick speed [m/s]", "acc_slide [m/s^2]", "k_switch", "acc_roll [m/s^2]", "max hop [mm]"):
        t.add_column(col, justify="right")
    for v in (1.0, 2.0, 3.0, 4.0, 5.0, 6.5):
        a_s, k, a_r = measure(ball, 0.001, phys.mu_slide, phys.mu_roll, phys.inertia_ratio, v)
        sim = Simulator(SimConfig.from_names("div-a", "ideal"), [], np.random.default_rng(0))
        sim.place_ball(-5.5, 0.0, v, 0.0)
        hop = 0.0
        for _ in range(50):
            sim.step()
            hop = max(hop, sim.truth().ball_height - ball.radius)
        t.add_row(f"{v:.1f}", f"{a_s:.3f}", f"{k:.3f}", f"{a_r:.3f}", f"{hop * 1000:.2f}")
    con.print(t)
    r = Table(title="ball-robot restitution (solref 0.005 0.3), ball at 2 m/s into a robot at rest")
    for col in ("surface", "incoming [m/s]", "outgoing [m/s]", "restitution"):
        r.add_column(col, justify="right")
    for name, theta in (("flat front (kicker)", math.pi), ("round body", 0.0)):
        sim = Simulator(SimConfig.from_names("div-b", "ideal"), robot_specs("cmrd2006", 1), np.random.default_rng(0))
        sim.arrange({("blue", 0): (0.0, 0.0, theta)}, ball=(-0.6, 0.0, 2.0, 0.0))
        v_in = v_out = None
        for _ in range(80):
            obs = sim.step()
            vx = obs.truth.ball_vel[0]
            if vx > 0 and not obs.events:
                v_in = vx
            elif vx < 0:
                v_out = -sim.step().truth.ball_vel[0]
                break
        r.add_row(name, f"{v_in:.3f}", f"{v_out:.3f}", f"{v_out / v_in:.3f}")
    con.print(r)


def realism_report() -> None:
    """The realism figures measured on the simulator: lost commands, the drive's step response and
    error, and which glancing balls a delayed kicker still kicks."""
    import dataclasses

    from sslcombo.geometry.field import load_field
    from sslcombo.profiles import load_robot_profile, load_vision_profile
    from sslcombo.sim import RobotSpec

    con = Console(width=130)
    real = load_vision_profile("realistic")
    t = Table(title="radio (realistic profile), 4 robots, 5000 control steps")
    for col in ("command_delay [s]", "command_loss (profile)", "lost (measured)"):
        t.add_column(col, justify="right")
    sim = Simulator(SimConfig(field=load_field("div-b"), vision=real), robot_specs("modern", 4),
                    np.random.default_rng(0))
    for _ in range(5000):
        sim.step()
    t.add_row(f"{real.command_delay:.3f}", f"{real.command_loss:.3f}", f"{sim.commands_lost / sim.commands_sent:.4f}")
    con.print(t)

    t = Table(title="drive: a step command from rest, ideal vision (velocity at the end of each 10 ms step)")
    for col in ("profile", "command [m/s]", "tau [s]", "v(tau)/cmd", "v(3 tau)/cmd", "t to 95 % [s]",
                "drive error 1-sigma (measured)"):
        t.add_column(col, justify="right")
    for name in ("cmrd2006", "modern"):
        p = load_robot_profile(name)
        quiet = dataclasses.replace(p, drive_noise=0.0)
        for v_cmd in (0.1, 1.0):
            s = Simulator(SimConfig.from_names("div-a", "ideal"), [RobotSpec("blue", 0, quiet)], np.random.default_rng(0))
            s.arrange({("blue", 0): (-5.0, 0.0, 0.0)}, ball=(5.0, 4.0))
            vs = []
            for _ in range(300):
                vs.append(s.step([RobotCommand("blue", 0, forward=v_cmd)]).truth.robots[("blue", 0)].vel[0])
            vs = np.array(vs) / v_cmd
            T = s.config.control_dt
            k1 = int(round(p.drive_time_constant / T)) - 1
            k3 = int(round(3 * p.drive_time_constant / T)) - 1
            t95 = (int(np.argmax(vs >= 0.95)) + 1) * T
            # drive error: relative speed error at the end of each 0.1 s interval, 40 s at 0.5 m/s
            e = Simulator(SimConfig.from_names("div-a", "ideal"), [RobotSpec("blue", 0, dataclasses.replace(
                p, drive_time_constant=0.0))], np.random.default_rng(1))
            errs = []
            for rep in range(4):
                e.arrange({("blue", 0): (-5.5, 0.0, 0.0, 0.5, 0.0)}, ball=(5.0, 4.0))
                for k in range(1000):
                    r = e.step([RobotCommand("blue", 0, forward=0.5)]).truth.robots[("blue", 0)]
                    if k % 10 == 9:
                        errs.append(float(np.hypot(*r.vel)) / 0.5 - 1.0)
            t.add_row(name, f"{v_cmd:.1f}", f"{p.drive_time_constant:.3f}", f"{vs[k1]:.3f}", f"{vs[k3]:.3f}",
                      f"{t95:.2f}", f"{np.std(errs):.4f} (profile {p.drive_noise:.3f})")
    con.print(t)

    t = Table(title="kicker delay: a 3 m/s ball rolled 0.4 m at an armed, resting robot's face (41 mm each "
                    "side of its centre); share kicked (the rest are touches)")
    offsets = np.linspace(-0.040, 0.0, 9)  # the face point it is aimed at (negative: towards the edge it moves to)
    angles = (0, 30, 45, 60, 70)
    t.add_column("kick_delay [s]", justify="right")
    for a in angles:
        t.add_column(f"{a} deg off the normal", justify="right")
    for delay in (0.0, 0.002, 0.005, 0.010):
        prof = dataclasses.replace(load_robot_profile("cmrd2006"), kick_delay=delay, kick_speed_sigma=0.0,
                                   kick_angle_sigma=0.0)
        row = [f"{delay:.3f}"]
        for a in angles:
            hits = 0
            for lat in offsets:
                s = Simulator(SimConfig.from_names("div-b", "ideal"), [RobotSpec("blue", 0, prof)],
                              np.random.default_rng(0))
                d = np.array([math.cos(math.radians(a)), math.sin(math.radians(a))])
                touch = np.array([-(0.08 + 0.0215), -lat])
                s.arrange({("blue", 0): (0.0, 0.0, math.pi)}, ball=(*(touch - 0.4 * d), *(3.0 * d)))
                kinds = []
                for _ in range(50):
                    kinds += [ev.kind for ev in s.step([RobotCommand("blue", 0, kick_speed=3.0,
                                                                     kick_mode=KickMode.ON_CONTACT)]).events]
                hits += "kick" in kinds
            row.append(f"{hits}/{len(offsets)}")
        t.add_row(*row)
    con.print(t)


def motion_effects_report() -> None:
    """tests/motion/test_sim_drive.py's three poses (its own ``drive_to``) with one realism effect at a time."""
    import dataclasses
    import pathlib
    import sys

    sys.path.insert(0, str(pathlib.Path(__file__).resolve().parents[1] / "tests" / "motion"))
    import test_sim_drive as t  # the motion engineer's closed loop, unchanged

    from sslcombo.world.model import WorldModel
    from sslcombo.world.tracking_config import TrackingConfig

    load_r, load_v, wm = t.load_robot_profile, t.load_vision_profile, t.WorldModel
    cases = {"none": (dict(drive_time_constant=0, drive_noise=0), dict(command_delay=0, command_loss=0), 0.0),
             "radio": (dict(drive_time_constant=0, drive_noise=0), {}, 0.0),
             "drive lag only": (dict(drive_noise=0), dict(command_delay=0, command_loss=0), 0.0),
             "drive error only": (dict(drive_time_constant=0), dict(command_delay=0, command_loss=0), 0.0),
             "all": ({}, {}, 0.0),
             "all, world model told 10 ms": ({}, {}, 0.01)}
    poses = [(0, "modern", (-2.0, -1.0, 0.0), (1.5, 1.0), 2.0), (1, "cmrd2006", (1.0, 1.5, 3.0), (-1.0, -0.5), -2.5),
             (2, "modern", (0.0, 0.0, 0.0), (0.4, -0.3), 0.0)]
    table = Table(title="motion.control.drive under realistic vision: arrival late [s] / worst hold [mm]")
    table.add_column("effects on")
    for _, prof, *_ in poses:
        table.add_column(prof, justify="right")
    try:
        for name, (rk, vk, cd) in cases.items():
            t.load_robot_profile = lambda n, rk=rk: dataclasses.replace(load_r(n), **rk)
            t.load_vision_profile = lambda n, vk=vk: dataclasses.replace(load_v(n), **vk)
            t.WorldModel = lambda f, b, cd=cd: wm(f, b, config=TrackingConfig(command_delay=cd))
            row = [name]
            for seed, prof, start, target, theta in poses:
                t_pred, arrived, truth, tg = t.drive_to(seed, prof, start, target, theta)
                hold = max(np.linalg.norm(tr.pos - tg) for tt, tr, _ in truth if tt > truth[0][0] + t_pred + 0.5)
                late = f"{arrived - t_pred:+.2f}" if arrived is not None else "never"
                row.append(f"{late} / {hold * 1000:.1f}")
            table.add_row(*row)
    finally:
        t.load_robot_profile, t.load_vision_profile, t.WorldModel = load_r, load_v, wm
    Console(width=130).print(table)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seconds", type=float, default=20.0, help="simulated seconds per scene")
    ap.add_argument("--repeat", type=int, default=3, help="runs per scene; the best is reported")
    ap.add_argument("--control-dt", type=float, default=0.01, help="control period [s] (a multiple of 1 ms)")
    ap.add_argument("--ball", action="store_true", help="print the ball calibration and restitution instead")
    ap.add_argument("--realism", action="store_true", help="print the measured radio, drive and kicker figures instead")
    ap.add_argument("--motion-effects", action="store_true",
                    help="print the realism's effect on tests/motion/test_sim_drive.py's closed loop instead")
    args = ap.parse_args()
    if args.ball:
        ball_report()
        return
    if args.realism:
        realism_report()
        return
    if args.motion_effects:
        motion_effects_report()
        return
    table = Table(title=f"embedded simulator, 1 ms physics / {args.control_dt * 1000:g} ms control, {args.seconds:g} s "
                        f"per scene, best of {args.repeat}, one core (rates: simulated s per CPU s)")
    for col in ("scene", "field", "ours, RobotCommand", "ours, CommandArrays", "incl. test controller",
                "(same, wall clock)", "raw mj_step, same states", "ratio, RobotCommand", "ratio, CommandArrays",
                "in mj_step", "ceiling", "mj_step calls / step", "old baseline (robots apart)", "kicks", "touches",
                "frames"):
        table.add_column(col, justify="right")
    for name, field, profile, nb, ny in SCENES:
        runs = [run_scene(field, profile, nb, ny, args.seconds, seed=k, control_dt=args.control_dt)
                for k in range(args.repeat)]
        best = max(runs, key=lambda r: r["ours"] / r["raw"])
        table.add_row(name, field, f"{best['ours']:.0f}x", f"{best['ours_arrays']:.0f}x", f"{best['ours_with_ctrl']:.0f}x",
                      f"{best['wall_with_ctrl']:.0f}x", f"{best['raw']:.0f}x",
                      f"{best['ours'] / best['raw']:.2f}", f"{best['ours_arrays'] / best['raw']:.2f}",
                      f"{100 * best['physics_share']:.0f} %",
                      f"{best['ours'] / best['raw'] / max(best['physics_share'], 1e-9):.2f}",
                      f"{best['calls_per_step']:.2f}", f"{best['apart']:.0f}x",
                      str(best["kicks"]), str(best["touches"]), str(best["frames"]))
        print("  ", name, "ratio (RobotCommand / CommandArrays) of each run:",
              ", ".join(f"{r['ours'] / r['raw']:.2f} / {r['ours_arrays'] / r['raw']:.2f}" for r in runs), flush=True)
    Console(width=200).print(table)
    print("ratio: ours / raw mj_step on the same model and the scene's own states (each run its own baseline; the run "
          "with the best ratio shown). ceiling: the ratio with none of our per-step overhead (ratio / share in "
          "mj_step); below 1 where MuJoCo runs slower inside the simulator than alone (caches). old baseline: raw "
          "mj_step from the start state with the robots moving apart (no robot contacts), as before this round")


if __name__ == "__main__":
    main()
