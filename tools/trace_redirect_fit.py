"""Calibrate one plant with the simulator's truth kept beside it, and compare each redirect's fit with the truth.

    PYTHONPATH=src .venv/bin/python tools/trace_redirect_fit.py PLANT INDEX [SCENARIO]
    e.g. tools/trace_redirect_fit.py varied 1      (plant 1 of experiment 3's seed: keeps the spin)

The routine runs exactly as ``--calibration auto`` runs it (the same engine and routine seeds, the
ordinary ``EngineBed``); a wrapper around the engine records the truth of every step for this
script only. Per redirect it prints the kept-spin share the calibration found, the share in the
AI's own terms from the truth (the true velocity just after the kick turned into the true settled
direction with the calibrated ball, ``fit_redirect.spin_from_direction``), and the share the
whole-track spun fit (``fit_redirect.fit_spun``, the fit before ``d493bea``) finds on the same
detections cut after 0.3, 0.45, 0.6 s and not cut; then the medians and the calibration's laws.
A diagnosis tool (docs/calibration.md, "The kept spin from the settled direction"), not part of
the package.
"""
import math
import sys
from dataclasses import replace

import numpy as np

from sslcombo.calibration import fit_redirect as FR
from sslcombo.calibration.bed import EngineBed
from sslcombo.calibration.embedded import plant_engine
from sslcombo.calibration.routine import calibrate
from sslcombo.experiments.trials import trial_plant
from sslcombo.profiles import load_robot_profile
from sslcombo.scenario import load_scenario
from sslcombo.sim.engines import CONTROL_DT

CUTS = (0.3, 0.45, 0.6, math.inf)  #: [s] after the kick: the whole-track fit on shorter tracks

if __name__ == "__main__":
    plant, index = sys.argv[1], int(sys.argv[2])
    s = replace(load_scenario(sys.argv[3] if len(sys.argv) > 3 else "experiment-3"), plant=plant)
    _, seed = trial_plant(s, index)
    engine_rng, routine_rng = np.random.default_rng(0).spawn(2)  # as calibration.auto seeds them
    sim, drawn = plant_engine(plant=plant, plant_seed=seed, field=s.field_name, profile=s.profile, rng=engine_rng)
    truth, kicks = [], []

    class Recorded:
        """The engine for the bed; the truth goes to this script's lists only."""

        def arrange(self, robots, ball=None):
            return sim.arrange(robots, ball=ball)

        def step(self, commands=()):
            o = sim.step(commands)
            truth.append((o.truth.time, o.truth.ball_vel.copy()))
            kicks.extend(e for e in o.events if e.kind == "kick")
            return o

        @property
        def time(self):
            return sim.time

    seen = []
    measure = FR.measure

    def measured(ball, data, scale=0.004):
        out = measure(ball, data, scale)
        seen.append((data, out))
        return out

    FR.measure = measured
    bed = EngineBed(Recorded(), name="mujoco", field=sim.field, robots=[x.key for x in sim.specs], control_dt=CONTROL_DT)
    cal = calibrate(bed, load_robot_profile(s.profile), routine_rng, budget_s=1e9, sim_time_cap=1800.0, info={})
    ball, k = cal.ball.model, cal.ball.model.k_switch
    T = np.array([x[0] for x in truth])
    V = np.array([x[1] for x in truth])
    rows = []
    for data, smp in seen:
        t_c, p_c, v_in = FR.contact(ball, data)
        kw = data.kick_window
        ev = min((e for e in kicks if e.robot_id == data.robot[1] and kw[0] - 0.05 <= e.t <= kw[1] + 0.05),
                 key=lambda e: abs(e.t - kw[1]), default=None)
        if ev is None:
            continue
        j = min(int(np.searchsorted(T, ev.t + 0.9)), len(T) - 1)  # settled long before
        true = FR.spin_from_direction(k, np.array(ev.detail["v_out"]), v_in, math.atan2(V[j][1], V[j][0]))
        tr = data.outgoing
        keep = tr.t > t_c + 0.012
        cut = []
        for c in CUTS:
            w = keep & (tr.t < t_c + c)
            cut.append(FR.fit_spun(ball, tr.t[w] - t_c, tr.xy[w], p_c, v_in, 0.004)[2])
        rows.append((smp.spin, np.nan if true is None else true, *cut))
        print(f"redirect at {ev.t:7.2f} s: calibrated {smp.spin:.2f}  truth {rows[-1][1]:.2f}  whole-track fit cut at "
              + " ".join(f"{c}s {x:.2f}" for c, x in zip(CUTS, cut)))
    med = np.nanmedian(np.array(rows), axis=0)
    print(f"plant {plant}:{index} (keeps spin: {drawn.kick_keeps_spin}), {len(rows)} redirects, medians: calibrated "
          f"{med[0]:.2f}, truth {med[1]:.2f}, whole-track fit cut at " + " ".join(f"{c}s {x:.2f}" for c, x in zip(CUTS, med[2:])))
    print("calibrated immediate law", cal.redirect.immediate, "\nplant's law", drawn.redirect)
