"""One full AI frame: world model update + the skills of all our robots, on one core.

Usage: ``.venv/bin/python benchmarks/bench_ai_frame.py [--cycles N]``

Scenes: 6 robots (3 v 3) and 22 robots (11 v 11) on Division A. Synthetic 60 Hz vision frames
(the ``realistic`` profile's noise and missed ball detections) show a pass from robot 0 to
robot 1 while the opponents stand; every frame the world model takes the frame, predicts to
now, and our robots run their skills: robot 0 ``PassToPoint`` (until the ball leaves), robot 1
``Redirect`` (perpendicular; it intercepts the pass: the heaviest skill), robot 2 ``Shoot``, the
others ``MoveToPose``. Baseline in the same run: the world model update + state alone. Prints
p50/p99 of the frame [ms], the baseline's, and the ratio; targets (issue 17) p99 <= 1 ms (6) and <= 2 ms (22).

Every cycle replays the same frames with fresh skills, so a frame's work is the same in every
cycle; the machine is shared, so besides the raw percentiles over all frames the table gives
the percentiles of each frame's *fastest* cycle ("min over cycles"): the cost of the work with
the other processes' interference (which only ever adds time) taken out. ``--clock cpu`` times
with the thread's CPU clock instead of the wall clock (on a loaded machine: time spent waiting
for a core is not counted). A second table breaks the frame down by stage (median over frames
of the fastest cycle): the world model's update and state, each skill, recording the commands.
"""

from __future__ import annotations

import argparse
import math
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from sslcombo.frames import BallDetection, RobotDetection, VisionFrame  # noqa: E402
from sslcombo.geometry.field import load_field  # noqa: E402
from sslcombo.profiles import load_robot_profile, load_vision_profile  # noqa: E402
from sslcombo.stp.skills import (MoveToPose, PassToPoint, Redirect, RedirectParams, Shoot,  # noqa: E402
                                 SkillContext)
from sslcombo.world.ball_model import load_ball  # noqa: E402
from sslcombo.world.model import WorldModel  # noqa: E402
from sslcombo.world.response import RobotResponse  # noqa: E402

RATE = 60.0
FRAMES_PER_CYCLE = 60  # one second of the pass (the ball reaches B after about 1.2 s)


def scene(n_per_team: int, rng: np.random.Generator):
    """Start poses: ours on the left half, theirs on the right half, the ball at robot 0's kicker."""
    ours = {0: (-2.0, -1.0, 0.0), 1: (0.5, -1.0, math.pi), 2: (2.0, 1.5, 0.0)}
    for i in range(3, n_per_team):
        ours[i] = (-4.0 + 0.5 * i, 2.5 - 0.3 * (i % 3), 0.0)
    theirs = {i: (1.0 + 0.4 * i, -3.0 + 0.55 * i, math.pi) for i in range(n_per_team)}
    ours = {i: ours[i] for i in range(n_per_team)}
    return ours, theirs


def frames(ours, theirs, vision, rng, n):
    """``n`` frames of a 2.4 m/s pass from in front of robot 0 towards robot 1 (straight, two-phase)."""
    ball = load_ball()
    start = np.array([ours[0][0] + 0.1015, ours[0][1]])
    d = np.array([1.0, 0.0])
    out = []
    for k in range(n):
        t = k / RATE
        dist, _ = ball.travel(2.4, max(t - 0.1, 0.0))
        p = start + d * float(dist)
        balls = () if rng.random() < vision.ball_miss else (
            BallDetection(*(p + rng.normal(0.0, vision.ball_sigma, 2))),)

        def det(poses):
            return tuple(RobotDetection(i, x + rng.normal(0, vision.robot_sigma), y + rng.normal(0, vision.robot_sigma),
                                        th + rng.normal(0, vision.robot_angle_sigma)) for i, (x, y, th) in poses.items())

        out.append(VisionFrame(k, t, t + vision.delay, 0, balls, det(ours), det(theirs)))
    return out


STAGES = ("wm.update", "wm.state", "PassToPoint", "Redirect", "Shoot", "MoveToPose", "command_sent")


def run(n_per_team: int, cycles: int, seed: int = 1, clock=time.perf_counter_ns):
    """(frame times [ms] (cycles, frames), baseline's, stage times [ms] (stages, cycles, frames))."""
    rng = np.random.default_rng(seed)
    fld, ball = load_field("div-a"), load_ball()
    prof, vision = load_robot_profile("modern"), load_vision_profile("realistic")
    ctx = SkillContext(prof, ball, "blue", 1.0 / RATE)
    ours, theirs = scene(n_per_team, rng)
    seq = frames(ours, theirs, vision, rng, FRAMES_PER_CYCLE)
    full = np.zeros((cycles, FRAMES_PER_CYCLE))
    base = np.zeros((cycles, FRAMES_PER_CYCLE))
    stages = np.zeros((len(STAGES), cycles, FRAMES_PER_CYCLE))
    target_c = np.array([1.5, 0.8])
    for cyc in range(cycles + 1):  # cycle 0 warms up (numba compilation, caches)
        for with_skills in (False, True):
            # as the episode runner builds it: our robots predicted through their nominal response
            wm = WorldModel(fld, ball, our_team="blue", attack_positive_x=True,
                            response=RobotResponse.of(prof, vision, period=1.0 / RATE))
            passer, redirect, shooter = PassToPoint(ctx), Redirect(ctx, RedirectParams(mode="perpendicular")), Shoot(ctx)
            movers = {i: MoveToPose(ctx) for i in range(3, n_per_team)}
            for k, fr in enumerate(seq):
                now = fr.t_sent
                t0 = clock()
                wm.update(fr)
                t1 = clock()
                world = wm.state(now)
                marks = [t0, t1, clock()]
                if with_skills:
                    cmds = [passer.tick(world, 0, np.array(ours[1][:2]), arrival_speed=1.5).command]
                    marks.append(clock())
                    cmds.append(redirect.tick(world, 1, target_c, spot=np.array(ours[1][:2])).command)
                    marks.append(clock())
                    cmds.append(shooter.tick(world, 2).command)
                    marks.append(clock())
                    for i, m in movers.items():
                        cmds.append(m.tick(world, i, np.array([ours[i][0] + 0.3, ours[i][1]]), 0.0).command)
                    marks.append(clock())
                    wm.command_sent(cmds, now)
                    marks.append(clock())
                dt = (marks[-1] - t0) * 1e-6
                if cyc > 0:
                    (full if with_skills else base)[cyc - 1, k] = dt
                    if with_skills:
                        stages[:, cyc - 1, k] = np.diff(marks) * 1e-6
    return full, base, stages


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--cycles", type=int, default=30, help="passes simulated per scene (60 frames each)")
    ap.add_argument("--clock", choices=("wall", "cpu"), default="wall",
                    help="wall clock, or the thread's CPU time (a loaded machine)")
    args = ap.parse_args()
    clock = time.perf_counter_ns if args.clock == "wall" else time.thread_time_ns
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    print(f"one AI frame = world model update + skills of all our robots; {args.cycles} x {FRAMES_PER_CYCLE} frames, "
          f"{args.clock} clock")
    print(f"{'robots':>6} {'':>16} {'p50 ms':>7} {'p99 ms':>7} | {'base p50':>8} {'base p99':>8} | "
          f"{'ratio p50':>9} {'ratio p99':>9} | target p99")
    breakdown = []
    for n, target in ((3, 1.0), (11, 2.0)):
        full, base, stages = run(n, args.cycles, clock=clock)
        fastest = np.argmin(full, axis=0)  # per frame, its fastest cycle
        breakdown.append((2 * n, [float(np.median(s[fastest, np.arange(s.shape[1])])) for s in stages]))
        for label, f, b in (("all frames", full.ravel(), base.ravel()),
                            ("min over cycles", full.min(axis=0), base.min(axis=0))):
            p50, p99 = np.percentile(f, [50, 99])
            b50, b99 = np.percentile(b, [50, 99])
            ok = "ok" if p99 <= target else "MISSED"
            print(f"{2 * n:>6} {label:>16} {p50:7.3f} {p99:7.3f} | {b50:8.3f} {b99:8.3f} | "
                  f"{p50 / b50:9.2f} {p99 / b99:9.2f} | <= {target:.0f} ms {ok}")
    print("\nby stage, ms (median over frames of each frame's fastest cycle):")
    print(f"{'robots':>6} " + " ".join(f"{s:>12}" for s in STAGES))
    for n, med in breakdown:
        print(f"{n:>6} " + " ".join(f"{m:12.3f}" for m in med))


if __name__ == "__main__":
    main()
