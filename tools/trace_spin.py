"""Trace B's redirect and C's meeting, trial by trial, on a plant the AI does not know (a diagnosis tool).

    PYTHONPATH=src .venv/bin/python tools/trace_spin.py PLANT TRIALS [SCENARIO] [ENGINE] [PLANTS]
    e.g. tools/trace_spin.py varied 1,2,4,5,6,7          (the spin-keeping plants of seed 20063)

Runs the listed trial indices of SCENARIO (default experiment-3) with ``--calibration auto``
through ``runner.episode.run_episode`` with its ``probe`` hook, and prints per trial, from the
simulator's truth (outside the AI): B's kick (the direction it wanted to C, the immediate and the
settled outgoing direction against it, where the ball passes C's planned contact point:
``lat@C``), the Coulomb prediction of the settled velocity with the whole spin kept
(``PHYS``), the best kept-spin share that draws the true path from the true kick with the
calibrated and the plant's ball, and what ``calibration.fit_redirect.fit_outgoing`` makes of the
noiseless truth (``FIT``); then where the ball passes C (in C's frame: ``lx`` along its heading,
the face is at 9.45 cm, ``ly`` along the face), C's last plan against where C truly was, and how
far C's planned meeting point was from the ball's true path 0.05-0.5 s after B's kick, with the
world model's ball against the truth then (``wv-tv``, ``wp-tp``). ``CFIN=receive`` overrides C's
finish. Not part of the package; the AI is untouched (it only wraps ``Redirect.tick`` to log).
"""
import math, sys, json
from dataclasses import replace
import numpy as np
from sslcombo.scenario import load_scenario
from sslcombo.experiments.trials import trial_seed, trial_plant
from sslcombo.runner.episode import run_episode
from sslcombo.stp.skills import redirect as R

if __name__ != '__main__':
    raise SystemExit('a script: run it')
plant = sys.argv[1]; idx = [int(x) for x in sys.argv[2].split(',')]
scen_name = sys.argv[3] if len(sys.argv) > 3 else "experiment-3"
engine = sys.argv[4] if len(sys.argv) > 4 else "mujoco"
plants = int(sys.argv[5]) if len(sys.argv) > 5 else 10
s = load_scenario(scen_name)
s = replace(s, plant=plant, calibration="auto", engine=engine, plants=plants)
import os
if os.environ.get("CFIN"): s = replace(s, extra={**s.extra, "team": {**s.extra.get("team", {}), "c_finish": os.environ["CFIN"]}})

log = []
orig = R.Redirect.tick
def tick(self, world, robot_id, target, **kw):
    out = orig(self, world, robot_id, target, **kw)
    a = self.aim
    log.append(dict(t=world.time, id=robot_id, state=self.state.value, target=np.asarray(target, float).tolist(),
                    heading=None if a is None else a.heading, kick=None if a is None else a.kick_speed,
                    meet=None if self.meeting is None else self.meeting.ball_point.tolist(),
                    spin=None if self._spin is None else self._spin[0].tolist()))
    return out
R.Redirect.tick = tick

def ang(v): return math.degrees(math.atan2(v[1], v[0]))
def wrap(a): return (a + 180) % 360 - 180

from sslcombo.runner.episode import scenario_calibration
for i in idx:
    seed = trial_seed(s.seed, i); _, ps = trial_plant(s, i)
    log.clear(); truth = []; events = []
    def probe(obs, world):
        tr = obs.truth
        truth.append((tr.time, tr.ball_pos.copy(), tr.ball_vel.copy(), tr.ball_slip.copy(),
                      (tr.robots[("blue", 2)].pos.copy(), float(tr.robots[("blue", 2)].theta)),
                      world.ball.pos.copy(), world.ball.vel.copy()))
        events.extend(obs.events)
    res = run_episode(s, seed, plant_seed=ps, probe=probe)
    cal = scenario_calibration(s, ps); print('cal', cal.redirect.immediate, cal.redirect.model, cal.ball.model)
    kicks = [e for e in events if e.kind == "kick" and e.team == "blue"]
    line = f"trial {i} {res.outcome}/{res.failure}"
    # B = id 1, C = id 2 presumably; B's kick = second blue kick
    if len(kicks) >= 2:
        kb = kicks[1]; tk = kb.t
        # intended: B's last log before kick
        bl = [l for l in log if l['id'] == kb.robot_id and l['t'] <= tk]
        last = bl[-1]
        p_k = np.array(kb.detail['pos']); tgt = np.array(last['target'])
        want = ang(tgt - p_k)
        vout = kb.detail['v_out']
        # settled: first truth sample after kick where |slip| < 0.05
        after = [x for x in truth if x[0] > tk]
        settled = next((x for x in after if np.linalg.norm(x[3]) < 0.03 and x[0] > tk + 0.01), None)
        # path crossing: point of closest approach to target
        dists = [np.linalg.norm(x[1] - tgt) for x in after[:200]]
        j = int(np.argmin(dists)) if dists else 0
        cross = after[j][1] if after else None
        # lateral miss wrt line from kick to target
        u = (tgt - p_k) / np.linalg.norm(tgt - p_k)
        lat = float(u[0] * (cross - p_k)[1] - u[1] * (cross - p_k)[0]) if cross is not None else float('nan')
        # direction from kick point to actual ball position at target distance
        D = np.linalg.norm(tgt - p_k)
        at = next((x for x in after if np.linalg.norm(x[1] - p_k) >= D), None)
        dir_at = ang(at[1] - p_k) if at is not None else float('nan')
        k_true = res.metrics['plant']['ball']['k_switch'] if 'ball' in res.metrics['plant'] else None
        pre = [x for x in truth if x[0] <= tk][-1]
        w_in = pre[2] - pre[3]
        if settled is not None and k_true:
            pred = k_true * np.array(vout) + (1 - k_true) * w_in
            line += f" PHYS: settled pred(s=1) dir err {wrap(ang(pred)-ang(settled[2])):+.2f} speed {np.linalg.norm(pred):.2f} vs {np.linalg.norm(settled[2]):.2f}; w_in {np.linalg.norm(w_in):.2f} vin {np.linalg.norm(pre[2]):.2f}"
        from sslcombo.calibration.fit_redirect import spin_positions
        from dataclasses import replace as _r
        trk = [x for x in truth if tk < x[0] < tk + 0.6]
        tau = np.array([x[0] - tk for x in trk]); P = np.array([x[1] for x in trk])
        pb = res.metrics['plant']['ball']
        plant_ball = _r(cal.ball.model, acc_slide=pb['acc_slide'], acc_roll=pb['acc_roll'], k_switch=pb['k_switch'])
        p0 = np.array(kb.detail['pos'])
        for nm, bl in (('cal', cal.ball.model), ('plant', plant_ball)):
            errs = []
            for sg in np.linspace(0, 1.5, 31):
                q = spin_positions(bl, p0, np.array(vout), sg * w_in, tau)
                errs.append((np.sqrt(np.mean(np.sum((q - P) ** 2, axis=1))), sg, np.max(np.linalg.norm(q-P,axis=1))))
            e = min(errs); e65 = min(errs, key=lambda x: abs(x[1] - cal.redirect.immediate.spin_kept))
            line += f" [{nm} best s={e[1]:.2f} rms {e[0]*100:.1f}cm; s=cal rms {e65[0]*100:.1f} max {e65[2]*100:.1f}cm; s=1 rms {errs[20][0]*100:.1f}]"
        from sslcombo.calibration.fit_redirect import fit_outgoing
        trk2 = [x for x in truth if tk + 0.012 < x[0] < tk + 0.45]
        t2 = np.array([x[0] - tk for x in trk2]); P2 = np.array([x[1] for x in trk2])
        for nm, bl in (('cal', cal.ball.model), ('plant', plant_ball)):
            o = fit_outgoing(bl, t2, P2, p0, np.asarray(kb.detail['v_in']))
            line += f" FIT[{nm}] s={o.spin:.2f} vout err {np.linalg.norm(o.v_out - np.array(vout)):.2f} ({wrap(ang(o.v_out)-ang(vout)):+.1f}deg, |{np.linalg.norm(o.v_out):.2f}|) rms {o.rms*1000:.1f}mm"
        line += (f" | B kick t={tk:.2f} v_in={np.linalg.norm(kb.detail['v_in']):.2f} want={want:.1f} head={math.degrees(last['heading']):.1f} "
                 f"imm={wrap(ang(vout)-want):+.1f} |vout|={np.linalg.norm(vout):.2f} "
                 f"settled={'-' if settled is None else f'{wrap(ang(settled[2])-want):+.1f}@{settled[0]-tk:.2f}s |v|={np.linalg.norm(settled[2]):.2f}'} "
                 f"dirAtD={wrap(dir_at-want):+.1f} lat@C={lat*100:+.1f}cm aispin={last['spin']}")
        if len(kicks) >= 3:
            kc = kicks[2]
            line += f" | C kick t={kc.t:.2f} dt={kc.t-tk:.2f} v_in={np.linalg.norm(kc.detail['v_in']):.2f}"
    if len(kicks) >= 2:
        cl = [l for l in log if l['id'] != kb.robot_id and l['t'] > tk and l['meet'] is not None]
        pts = np.array([x[1] for x in after[:300]])
        parts = []
        for dt in (0.05, 0.1, 0.2, 0.3, 0.4, 0.5):
            c = next((l for l in cl if l['t'] >= tk + dt), None)
            if c is None: continue
            m = np.array(c['meet']); dmin = np.min(np.linalg.norm(pts - m, axis=1))
            tr_ = next(x for x in truth if x[0] >= c['t'] - 1e-9)
            parts.append(f"{dt:.2f}:{dmin*100:.1f}cm/{c['state'][:3]} wv-tv {wrap(ang(tr_[6])-ang(tr_[2])):+.1f}deg {np.linalg.norm(tr_[6])-np.linalg.norm(tr_[2]):+.2f} wp-tp {np.linalg.norm(tr_[5]-tr_[1])*100:.1f}cm")
        # ball in C's frame at closest approach to C's centre (truth)
        best = None
        for x in after[:400]:
            cp, th = x[4]; d = x[1] - cp
            lx, ly = math.cos(th)*d[0] + math.sin(th)*d[1], -math.sin(th)*d[0] + math.cos(th)*d[1]
            if best is None or np.hypot(lx, ly) < best[0]: best = (np.hypot(lx, ly), lx, ly, x[0]-tk)
        line += f" | CLOSE ball in C frame lx={best[1]*100:.1f} ly={best[2]*100:.1f}cm at {best[3]:.2f}s"
        tc = tk + best[3]
        c_ = [l for l in cl if l['t'] <= tc]
        if c_:
            l = c_[-1]; hv = np.array([math.cos(l['heading']), math.sin(l['heading'])])
            plan_c = np.array(l['meet']) - 0.0945 * hv
            x = next(x for x in after if x[0] >= tc - 1e-9)
            cp, th = x[4]
            line += f" plan-vs-C {np.linalg.norm(plan_c-cp)*100:.1f}cm head err {math.degrees(l['heading']-th):+.1f}deg"
            for dtb in (0.3, 0.2, 0.1):
                l2 = next((l for l in cl if l['t'] >= tc - dtb), None)
                if l2: line += f" meet@-{dtb}: {np.linalg.norm(np.array(l2['meet'])-np.array(l['meet']))*100:.1f}cm"

        evs = [f"{e.kind}:{e.robot_id}@{e.t-tk:.2f}{'F' if e.detail.get('face') else ''}" for e in events if e.t > tk and e.kind in ('touch','kick')]
        line += " ev " + ",".join(evs)
        line += " | C meet->truth " + " ".join(parts) + f" Cspin={cl[-1]['spin'] if cl else None}"
    print(line, flush=True)
