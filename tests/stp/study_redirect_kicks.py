"""Study (not a test): B's redirect in full episodes, what the AI aimed against what happened.

For each seed of a shipped scenario, ``run_episode`` is run with B's ``Redirect.tick`` watched (its
target and aim every frame). At B's kick (the simulator's ``kick`` event: ``v_in``, ``v_out``,
``direction``, ``speed``, ``pos``) it prints, signed in the redirect's own frame (> 0: the ball
turned further than wanted):

* ``metric``: the episode's ``redirect_error_deg`` (against the line from B's centre to C's centre,
  the metric's own sign);
* ``ref``: the angle between that line and the line B aims along (the ball at the kick to B's
  target, C's contact point), in the metric's sign: what a perfect redirect scores on the metric;
* ``err``: the outgoing ball against B's own line;
* ``aim``: what the shared ``RedirectModel`` gives for the heading and kick B commanded (in force
  at the kick: sent the radio's delay before it) with the kick's true incoming ball and robot
  velocity -- the skill's prediction and inversion alone;
* ``head``: the kick's direction minus that heading -- the robot's heading error at the kick plus
  the kicker's own scatter (0.86 deg, 1 sigma).

``python tests/stp/study_redirect_kicks.py experiment-1,experiment-2,experiment-3 30``
"""

from __future__ import annotations

import math
import sys

import numpy as np

from sslcombo.kick_model import RedirectModel
from sslcombo.profiles import load_vision_profile
from sslcombo.runner.episode import run_episode
from sslcombo.runner.setup import ROLE_IDS
from sslcombo.scenario import load_scenario
from sslcombo.stp.skills import redirect as redirect_module

from test_skill_redirect import aimed_outgoing

_SEEN: list = []  # (world time, robot id, target, RedirectAim) of every Redirect tick


def _watch() -> None:
    tick = redirect_module.Redirect.tick

    def watched(self, world, robot_id, target, **kw):
        out = tick(self, world, robot_id, target, **kw)
        if out.info.get("aim") is not None:
            _SEEN.append((world.time, robot_id, np.asarray(target, dtype=float), out.info["aim"]))
        return out

    redirect_module.Redirect.tick = watched


def _angle(v, ref) -> float:
    """[deg] angle of ``v`` from ``ref``, counter-clockwise positive."""
    return math.degrees(math.atan2(ref[0] * v[1] - ref[1] * v[0], ref[0] * v[0] + ref[1] * v[1]))


def kick_row(name: str, seed: int, model: RedirectModel) -> tuple[object, dict | None]:
    _SEEN.clear()
    scenario = load_scenario(name)
    res = run_episode(scenario, seed)
    b = ROLE_IDS["B"]
    kick = next((e for e in res.events if e["kind"] == "kick" and e["team"] == "blue" and e["id"] == b), None)
    if kick is None:
        return res, None
    d, t = kick["detail"], kick["t"]
    delay = load_vision_profile(scenario.vision).command_delay
    seen = [s for s in _SEEN if s[1] == b and s[0] <= t - delay + 1e-9]
    if not seen:
        return res, None
    _, _, target, aim = seen[-1]
    pos, v_in, v_out = (np.asarray(d[k], dtype=float) for k in ("pos", "v_in", "v_out"))
    want = target - pos
    sign = math.copysign(1.0, v_in[0] * want[1] - v_in[1] * want[0])  # + for a counter-clockwise redirect
    row = {
        "outcome": res.failure or "goal",
        "metric": res.metrics.get("redirect_error_deg"),
        "err": sign * _angle(v_out, want),
        "aim": sign * _angle(aimed_outgoing(model, d, aim.heading, aim.kick_speed), want),
        "head": sign * math.degrees(math.remainder(d["direction"] - aim.heading, 2 * math.pi)),
    }
    if row["metric"] is not None:  # metric = ref - (counter-clockwise error): solve for ref
        row["ref"] = row["metric"] + _angle(v_out, want)
    return res, row


def main(names: list[str], n: int) -> None:
    _watch()
    model = RedirectModel()
    for name in names:
        rows, outcomes = [], {}
        for seed in range(n):
            res, row = kick_row(name, seed, model)
            key = res.failure or "goal"
            outcomes[key] = outcomes.get(key, 0) + 1
            if row is not None:
                rows.append(row)
        print(f"{name}: {n} seeds, outcomes {dict(sorted(outcomes.items()))}, B kicked {len(rows)}")
        for key in ("metric", "ref", "err", "aim", "head"):
            vals = np.array([r[key] for r in rows if r.get(key) is not None], dtype=float)
            print(f"  {key:6s} mean {vals.mean():+.2f} s.d. {vals.std():.2f} deg")


if __name__ == "__main__":
    main(sys.argv[1].split(",") if len(sys.argv) > 1 else ["experiment-1"], int(sys.argv[2]) if len(sys.argv) > 2 else 10)
