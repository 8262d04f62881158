"""Recovery errors of the calibration on many plants (the figures of docs/calibration.md).

    .venv/bin/python tests/calibration/survey.py varied:0-5 grsim-like:0 exact:0

For each plant: calibrate from vision alone (the routine's default plan unless --test-plan),
then compare with the plant's drawn numbers and with a truth engine on the same plant.
"""

from __future__ import annotations

import argparse
import math
import os
import sys
import time

import numpy as np

sys.path.insert(0, os.path.dirname(__file__))
from truth import (TEST_PLAN, ball_prediction_errors, calibrated, redirect_truth_errors,  # noqa: E402
                   robot_truth, rolling_deceleration)

from sslcombo.calibration.routine import Plan  # noqa: E402


def main() -> None:
    ap = argparse.ArgumentParser()
    ap.add_argument("plants", nargs="+", help="PROFILE:SEED or PROFILE:FIRST-LAST")
    ap.add_argument("--test-plan", action="store_true", help="the tests' smaller plan")
    args = ap.parse_args()
    plan = TEST_PLAN if args.test_plan else Plan()
    rows = []
    for spec in args.plants:
        name, seeds = spec.split(":")
        lo, _, hi = seeds.partition("-")
        for seed in range(int(lo), int(hi or lo) + 1):
            t = time.monotonic()
            c = calibrated(name, seed, plan=plan)
            wall = time.monotonic() - t
            cal, p = c.cal, c.plant
            b = cal.ball.model
            row = {"plant": f"{name}:{seed}", "wall": wall, "spin": p.kick_keeps_spin,
                   "slide": b.acc_slide / p.ball.acc_slide - 1, "roll": b.acc_roll / p.ball.acc_roll - 1,
                   "k": b.k_switch - p.ball.k_switch}
            roll_speed, gains, lag, dgain, delay = [], [], [], [], []
            for k, r in zip(cal.kicker, cal.response):
                tr = robot_truth(p, k.key)
                roll_speed.append((b.k_switch * k.achieved(3.0) / 3.0) / (p.ball.k_switch * tr.kick_gain) - 1)
                gains.append(k.gain / tr.kick_gain - 1)
                lag.append(r.time_constant - tr.drive_time_constant)
                dgain.append(r.gain / tr.drive_gain - 1)
                delay.append(r.command_delay - p.vision.command_delay)
            rel = [g - np.mean(gains) for g in gains]
            ball_err, ball_nom = ball_prediction_errors(c)
            row["roll_true"] = b.acc_roll / rolling_deceleration(c) - 1
            row["bend"] = cal.redirect.bend
            red, red_nom = redirect_truth_errors(c)
            sc = {s.name: s for s in cal.redirect.scores}
            row.update(rolling_speed=max(roll_speed, key=abs), kick_gain=max(gains, key=abs), kick_rel=max(rel, key=abs),
                       lag=max(lag, key=abs), drive_gain=max(dgain, key=abs), radio=max(delay, key=abs),
                       vision_delay=cal.vision.delay - p.vision.delay, drop=cal.vision.frame_drop - p.vision.frame_drop,
                       ball_cm=100 * max(ball_err), ball_nom_cm=100 * max(ball_nom),
                       cv_rms=sc[cal.redirect.chosen].rms_deg, cv_p95=sc[cal.redirect.chosen].p95_deg,
                       cv_immediate=sc["immediate"].rms_deg, truth_rms=float(np.sqrt(np.mean(red ** 2))),
                       truth_max=float(np.max(np.abs(red))), truth_nominal=float(np.sqrt(np.mean(red_nom ** 2))),
                       chosen=cal.redirect.chosen, redirects=cal.redirect.redirects, missed=cal.redirect.missed)
            rows.append(row)
            print(" ".join(f"{k}={v:.3f}" if isinstance(v, float) else f"{k}={v}" for k, v in row.items()), flush=True)
    keys = [k for k, v in rows[0].items() if isinstance(v, float)]
    print("\nworst |value| over the plants:")
    for k in keys:
        vals = [r[k] for r in rows]
        print(f"  {k:14s} {max(vals, key=abs):+.4f}   (median {float(np.median(vals)):+.4f})")


if __name__ == "__main__":
    main()
