"""The positioning search's frame time: >= 2 000 candidates rated per frame, 6 robots, one core.

Usage: ``.venv/bin/python benchmarks/bench_positioning.py [--situations N] [--frames F]``

Scenes: random situations of ``experiments.situations_positioning`` (A with the ball, B, C, a
keeper and two field opponents: 6 robots) on the 2006 field. Each situation is played for
``frames`` frames at 60 Hz: the opponents' positions carry vision noise (1.3 mm), B and C walk
towards the search's current spots at 1 m/s, and every frame the search runs warm-started from
the last frame's best (``PositioningSearch.step``: the 1-2-3 shoot's candidates and the direct
pass's). Baseline in the same run, on the same frames: today's rules (``positioning =
"triangle"``: C's open spot ``evaluation.open_space_for_shot`` and B's vertex
``evaluation.triangle_vertex``; the selector runs them once per decision, not every frame, but
they are what the search replaces). Prints p50/p99 of the frame [ms] of both, the ratio, the
candidates rated per frame, and how far the chosen spots move from one frame to the next with
and without hysteresis. Target: p99 <= 2 ms with >= 2 000 candidates.

As in bench_ai_frame.py the machine is shared: besides the percentiles over all frames the table
gives those of each frame's fastest of ``--repeats`` runs ("min of reps"), and the same for the
CPU time of this thread (``time.thread_time``: what the frame costs the core, without the time
the scheduler gave other processes).
"""

from __future__ import annotations

import argparse
import os
import time

os.environ.setdefault("NUMBA_NUM_THREADS", "1")

import numpy as np  # noqa: E402

from sslcombo.experiments.positioning_figure import static_world  # noqa: E402
from sslcombo.experiments.situations_positioning import SituationSpec, draw_situation  # noqa: E402
from sslcombo.geometry.field import load_field  # noqa: E402
from sslcombo.profiles import load_robot_profile  # noqa: E402
from sslcombo.stp import evaluation as ev  # noqa: E402
from sslcombo.stp.params import PlayParams  # noqa: E402
from sslcombo.stp.positioning_search import PositioningSearch, SearchParams  # noqa: E402
from sslcombo.stp.success_model import load_success_model  # noqa: E402
from sslcombo.world.ball_model import load_ball  # noqa: E402

RATE = 60.0


def play_situation(sit, frames, repeats, hysteresis, rng_seed, model, params, fld, prof, ball, noise_rng,
                   baseline=True):
    """Frame times [ms] (repeats, frames) of the search and of the baseline, and the spot moves [m]."""
    t_s, t_b = np.zeros((repeats, frames)), np.zeros((repeats, frames))  # wall time
    c_s, c_b = np.zeros((repeats, frames)), np.zeros((repeats, frames))  # this thread's CPU time
    moves, rated = [], []
    for rep in range(repeats):
        search = PositioningSearch(model, params, np.random.default_rng(rng_seed), SearchParams(hysteresis=hysteresis))
        b, c = np.array(sit.b, dtype=float), np.array(sit.c, dtype=float)
        a = np.array(sit.a, dtype=float)
        opp0 = np.array([sit.keeper, *sit.field_opponents], dtype=float)
        last = None
        for k in range(frames):
            opp = opp0 + noise_rng.normal(0.0, 0.0013, opp0.shape)
            others = np.vstack([a[None], opp])
            t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
            found = search.step(fld, a, b, c, others, opp, prof, ball)
            t_s[rep, k] = (time.perf_counter_ns() - t0) * 1e-6
            c_s[rep, k] = (time.thread_time_ns() - c0) * 1e-6
            if baseline:
                world = static_world(fld, a, [a, b, c], opp, k / RATE)
                t0, c0 = time.perf_counter_ns(), time.thread_time_ns()
                spot = ev.open_space_for_shot(world, 2, a, prof, ball, params)
                if spot is not None:
                    ev.triangle_vertex(world, 1, a, spot.pos, 2, prof, ball, params, require_safe=False)
                t_b[rep, k] = (time.perf_counter_ns() - t0) * 1e-6
                c_b[rep, k] = (time.thread_time_ns() - c0) * 1e-6
            ch = found.get("123")
            if ch is None:
                continue
            rated.append(ch.rated + (found["direct-pass"].rated if found.get("direct-pass") else 0))
            if rep == 0 and last is not None:
                moves.append(max(np.hypot(*(ch.b - last.b)), np.hypot(*(ch.c - last.c))))
            last = ch
            for pos, tgt in ((b, ch.b), (c, ch.c)):  # walk at 1 m/s towards the spot
                d = tgt - pos
                n = float(np.hypot(*d))
                pos += d if n <= 1.0 / RATE else d / n * (1.0 / RATE)
    return (t_s, c_s), (t_b, c_b), np.asarray(moves), rated


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--situations", type=int, default=8)
    ap.add_argument("--frames", type=int, default=30, help="frames per situation (60 Hz)")
    ap.add_argument("--repeats", type=int, default=3)
    ap.add_argument("--seed", type=int, default=7)
    args = ap.parse_args()
    if hasattr(os, "sched_setaffinity"):
        os.sched_setaffinity(0, {min(os.sched_getaffinity(0))})  # one core
    spec = SituationSpec(field_opponents=(2, 2))  # keeper + 2: 6 robots
    fld, prof, ball = load_field(spec.field), load_robot_profile(spec.profile).limited(spec.speed_limit), load_ball()
    model, params = load_success_model(), PlayParams()
    rng = np.random.default_rng(args.seed)
    sits = [draw_situation(rng, spec) for _ in range(args.situations + 1)]
    noise = np.random.default_rng(args.seed + 1)
    play_situation(sits[0], 5, 1, 0.03, 0, model, params, fld, prof, ball, noise)  # warm-up: numba compilation
    rows = {}
    for hyst in (SearchParams().hysteresis, 0.0):
        S, B, M, rated = [], [], [], []
        for i, sit in enumerate(sits[1:]):
            s, b, m, r = play_situation(sit, args.frames, args.repeats, hyst, i, model, params, fld, prof, ball, noise,
                                        baseline=hyst > 0)
            S.append(s)
            B.append(b)
            M.append(m)
            rated += r
        rows[hyst] = ([np.concatenate([x[k] for x in S], axis=1) for k in (0, 1)],
                      [np.concatenate([x[k] for x in B], axis=1) for k in (0, 1)], np.concatenate(M), rated)
    (s, cs), (b, cb), m, rated = rows[SearchParams().hysteresis]
    load = os.getloadavg()[0] if hasattr(os, "getloadavg") else float("nan")
    print(f"machine load average {load:.1f} on {os.cpu_count()} cores (others' processes share this core)")
    print(f"positioning search, 6 robots, {args.situations} random situations x {args.frames} frames x "
          f"{args.repeats} repeats; candidates rated per frame (1-2-3 shoot + direct pass, within the rules): "
          f"min {min(rated)}, median {int(np.median(rated))}")
    print(f"{'':>17} {'search p50':>10} {'p99':>7} | {'triangle p50':>12} {'p99':>7} | {'ratio p50':>9} "
          f"{'p99':>6} | target p99 <= 2 ms")
    for label, fs, fb in (("wall, all frames", s.ravel(), b.ravel()), ("wall, min of reps", s.min(axis=0), b.min(axis=0)),
                          ("CPU, all frames", cs.ravel(), cb.ravel()), ("CPU, min of reps", cs.min(axis=0), cb.min(axis=0))):
        p50, p99 = np.percentile(fs, [50, 99])
        b50, b99 = np.percentile(fb, [50, 99])
        ok = "ok" if p99 <= 2.0 else "MISSED"
        print(f"{label:>17} {p50:10.3f} {p99:7.3f} | {b50:12.3f} {b99:7.3f} | {p50 / b50:9.2f} {p99 / b99:6.2f} | {ok}")
    for hyst, (_, _, mv, _) in rows.items():
        print(f"hysteresis {hyst:.2f}: the chosen spots moved by more than 5 cm in {np.mean(mv > 0.05) * 100:.0f} % "
              f"of frames (median move {np.median(mv) * 100:.1f} cm, {mv.size} frame pairs)")


if __name__ == "__main__":
    main()
