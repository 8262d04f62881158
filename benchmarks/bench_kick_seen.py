"""How soon after B's kick does our world model see the ball's new direction? (issue 13, part 3)

Runs experiment 3 (the redirect at B, then C's one-touch shot) on the ``exact`` plant and on the
``latency`` plant (+100 ms of vision delay, 20 % of frames dropped) and, per episode, from the
simulator's own record of B's kick (truth: outside the AI), measures

* ``detect``: the kick time until our world model reports a kick (``BallState.kicked_at`` set;
  predicted through our own kicker, ``world.own_kicks``, or seen);
* ``vision``: ... until vision has shown it (the kick detected from frames, ``BallState.seen``);
* ``seen``: the kick time until our world ball's velocity is within ``TOL_DEG`` of the true one
  and stays so for ``HOLD`` control steps (C re-plans on it from then);
* the baseline measured in the same run: the vision delay itself (capture to delivery, the
  plant's figure) plus one frame period -- what no world model can beat -- and the ratio.

Usage: ``python benchmarks/bench_kick_seen.py [EPISODES]`` (default 12 per plant).
"""

from __future__ import annotations

import math
import statistics
import sys

import numpy as np

from sslcombo.runner.episode import run_episode
from sslcombo.runner.setup import ROLE_IDS
from sslcombo.scenario import load_scenario
from sslcombo.sim.plant import plant_seed

TOL_DEG = 3.0
HOLD = 3


def measure(scenario, seed: int, pseed: int | None) -> dict | None:
    b_id = ROLE_IDS["B"]
    rows = []  # (t, true vel, world vel, world kicked_at)
    t_kick = []

    def probe(obs, world):
        for e in obs.events:
            if e.kind == "kick" and e.team == "blue" and e.robot_id == b_id and not t_kick:
                t_kick.append(float(e.t))
        seen = world.ball.seen if world.ball.kick_predicted else world.ball
        rows.append((float(obs.time), np.array(obs.truth.ball_vel, dtype=float), np.array(world.ball.vel, dtype=float),
                     world.ball.kicked_at, seen.kicked_at))

    res = run_episode(scenario, seed, plant_seed=pseed, probe=probe)
    if not t_kick:
        return None
    tk = t_kick[0]
    after = [r for r in rows if r[0] >= tk]
    detect = next((r[0] - tk for r in after if r[3] is not None and r[3] >= tk - 0.05), math.nan)
    vision = next((r[0] - tk for r in after if r[4] is not None and r[4] >= tk - 0.05), math.nan)
    ok = []
    for t, vt, vw, _, _ in after:
        a = math.degrees(abs(math.atan2(vt[0] * vw[1] - vt[1] * vw[0], vt @ vw)))
        ok.append((t, a <= TOL_DEG and np.linalg.norm(vw) > 0.2))
    seen = math.nan
    for i in range(len(ok) - HOLD):
        if all(x[1] for x in ok[i:i + HOLD]):
            seen = ok[i][0] - tk
            break
    plant = res.metrics["plant"]["vision"]
    return {"detect": detect, "vision": vision, "seen": seen, "vision_delay": plant["delay"], "success": res.success}


def main(argv) -> int:
    n = int(argv[0]) if argv else 12
    base = load_scenario("experiment-3")
    print(f"experiment 3, {n} episodes per plant; B's kick -> world model (median [s])")
    print(f"{'plant':10s} {'detect':>8s} {'vision':>8s} {'seen':>8s} {'baseline':>9s} {'seen/base':>9s} {'success':>8s}")
    for plant in ("exact", "latency"):
        s = base.with_(plant=plant)
        out = [measure(s, seed, None if plant == "exact" else plant_seed(s.seed, 0)) for seed in range(n)]
        out = [o for o in out if o is not None]
        det = statistics.median([o["detect"] for o in out if math.isfinite(o["detect"])])
        vis = statistics.median([o["vision"] for o in out if math.isfinite(o["vision"])])
        seen = statistics.median([o["seen"] for o in out if math.isfinite(o["seen"])])
        base_t = out[0]["vision_delay"] + 1.0 / 60.0
        print(f"{plant:10s} {det:8.3f} {vis:8.3f} {seen:8.3f} {base_t:9.3f} {seen / base_t:9.2f} "
              f"{sum(o['success'] for o in out):4d}/{len(out)}")
    return 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
