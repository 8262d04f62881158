"""Benchmark of the gym environments: environment steps per CPU second on one core, against
rSoccer's SSL environments on rSim measured in the same run.

Every environment is stepped with seeded uniform random actions for ``--steps`` steps, reset
whenever an episode ends (resets are counted, as a training loop pays them), in this process;
rates are steps (and simulated seconds) per CPU second of this single-threaded process, the best
of ``--repeat`` runs, which a shared machine disturbs far less than wall-clock time. Ours:
``sslcombo/Redirect-v0`` and ``sslcombo/OneTwoThree-v0`` (10 ms per step) on the ``rsim-like``
plant and on a pool of 10 ``varied`` plants, and with ``action_repeat=3`` (30 ms per step, the
nearest to rSoccer's 25 ms); steps are compared per CPU second and, since the steps differ in
length, simulated seconds per CPU second too. A breakdown of our 10 ms step says how much of it
is the simulator, our world model (which makes the observations), the referee and the
observation. The baseline:
rSoccer's ``SSLGoToBallShoot-v0`` and ``SSLPassEndurance-v0`` (PyPI ``rsoccer-gym``, on
``rc-robosim``; 25 ms per step), instantiated from their classes with the arguments of their
registrations. Without ``rsoccer_gym`` (it needs the old ``gym``: ``pip install --no-deps
rsoccer-gym 'gym>=0.26,<0.27'`` after ``make rsim``), rSim is driven directly as rSoccer's
``RSimSSL`` does (one ``robosim.SSL.step`` of 25 ms with the commands, one ``get_state``
parsed into a frame), and the table says so. Printed: the rates and our ratios to each baseline.

    .venv/bin/python benchmarks/bench_gym.py [--steps 3000] [--repeat 3]
"""

from __future__ import annotations

import argparse
import contextlib
import io
import time

import numpy as np
from rich.console import Console
from rich.table import Table

RSOCCER_DT = 0.025  #: [s] rSoccer's SSL step
OURS_DT = 0.01  #: [s] our step (CONTROL_DT)


def _run(env, steps: int, seed: int, reset) -> tuple[float, int, int]:
    """(CPU seconds, steps, resets) of ``steps`` random steps with resets on episode ends."""
    rng = np.random.default_rng(seed)
    shape = env.action_space.shape
    resets = 1
    t0 = time.process_time()
    reset(env, seed)
    n = 0
    while n < steps:
        done = env_step(env, rng.uniform(-1.0, 1.0, shape).astype(np.float32))
        n += 1
        if done:
            reset(env, seed + resets)
            resets += 1
    return time.process_time() - t0, n, resets


def env_step(env, action) -> bool:
    out = env.step(action)
    if len(out) == 5:  # gymnasium
        return bool(out[2] or out[3])
    steps = getattr(env, "steps", 0)  # old gym: no time limit without its wrapper; use the registration's
    return bool(out[2]) or steps >= getattr(env, "bench_limit", 1200)


def _best(make, steps: int, repeat: int, reset) -> dict:
    env = make()
    _run(env, min(steps, 300), 999, reset)  # warm-up: compiled kernels, caches
    best = None
    for k in range(repeat):
        cpu, n, resets = _run(env, steps, 1000 * (k + 1), reset)
        if best is None or cpu < best[0]:
            best = (cpu, n, resets)
    cpu, n, resets = best
    return {"cpu": cpu, "steps": n, "resets": resets, "rate": n / cpu}


def _gymnasium_reset(env, seed):
    env.reset(seed=seed)


def _gym_reset(env, seed):
    import random

    random.seed(seed)
    np.random.seed(seed)
    env.reset()


def ours(steps: int, repeat: int) -> list[tuple[str, dict]]:
    from sslcombo.gym import OneTwoThreeEnv, RedirectEnv

    rows = []
    varied = {"plant": "varied", "plants": 10}
    for cls in (RedirectEnv, OneTwoThreeEnv):
        for label, opts in (("rsim-like", {"plant": "rsim-like"}), ("varied, 10 plants", varied),
                            ("varied, 10 plants, action_repeat 3", {**varied, "action_repeat": 3})):
            r = _best(lambda: cls(**opts), steps, repeat, _gymnasium_reset)
            rows.append((f"{cls.__name__} ({label})", {**r, "dt": OURS_DT * opts.get("action_repeat", 1)}))
    return rows


def breakdown(steps: int) -> dict:
    """Shares of one of our steps: the simulator, the world model (frames in, state out), the
    referee, the observation, resets, the rest (the env's step, the judge, the scripted A)."""
    from sslcombo.gym import RedirectEnv

    env = RedirectEnv(plant="rsim-like")
    keys = ("simulator", "world model: frames in", "world model: state", "referee", "observation")
    spent = dict.fromkeys(keys, 0.0)
    env.observe = timed_method(env.observe, spent, "observation")

    def reset(e, seed):
        e.reset(seed=seed)
        s = e.setup
        s.sim.step = timed_method(s.sim.step, spent, "simulator")
        s.blue_wm.update = timed_method(s.blue_wm.update, spent, "world model: frames in")
        s.blue_wm.command_sent = timed_method(s.blue_wm.command_sent, spent, "world model: frames in")
        s.blue_wm.state = timed_method(s.blue_wm.state, spent, "world model: state")
        e.referee = TimedReferee(e.referee, spent)

    _run(env, 300, 5, reset)
    spent.update(dict.fromkeys(keys, 0.0))
    rng = np.random.default_rng(7)
    reset(env, 7)
    t0 = time.process_time()
    for n in range(steps):
        if env_step(env, rng.uniform(-1, 1, 3).astype(np.float32)):
            t_reset = time.process_time()
            reset(env, 8 + n)
            spent["reset"] = spent.get("reset", 0.0) + time.process_time() - t_reset
    total = time.process_time() - t0
    spent["rest (step, judge, scripted A)"] = total - sum(spent.values())
    return {k: v / total for k, v in spent.items()}


class TimedReferee:
    """An episode's referee whose ``observe`` adds its CPU time to ``spent["referee"]``."""

    def __init__(self, referee, spent: dict) -> None:
        self.inner, self.observe = referee, timed_method(referee.observe, spent, "referee")

    def __getattr__(self, name):
        return getattr(self.inner, name)


def timed_method(fn, spent: dict, key: str):
    """``fn`` adding its CPU time to ``spent[key]``."""
    def wrapper(*a, **k):
        t = time.process_time()
        try:
            return fn(*a, **k)
        finally:
            spent[key] += time.process_time() - t
    return wrapper


def rsoccer(steps: int, repeat: int) -> tuple[list[tuple[str, dict]], str]:
    try:
        with contextlib.redirect_stdout(io.StringIO()), contextlib.redirect_stderr(io.StringIO()):
            from rsoccer_gym.ssl.ssl_go_to_ball_shoot import SSLGoToBallShootEnv
            from rsoccer_gym.ssl.ssl_hw_challenge import SSLPassEnduranceEnv
    except ImportError as exc:
        return direct_rsim(steps, repeat), f"rsoccer_gym not importable ({exc}): rSim driven as RSimSSL does"
    rows = []
    for name, make, limit in (
            ("SSLGoToBallShoot-v0", lambda: SSLGoToBallShootEnv(field_type=2, random_init=True, enter_goal_area=False),
             2400),
            ("SSLPassEndurance-v0", SSLPassEnduranceEnv, 120)):
        def build(make=make, limit=limit):
            with contextlib.redirect_stdout(io.StringIO()):
                env = make()
            env.bench_limit = limit
            return env
        r = _best(build, steps, repeat, _gym_reset)
        rows.append((f"rSoccer {name}", {**r, "dt": RSOCCER_DT}))
    return rows, "rsoccer-gym " + _version("rsoccer-gym") + " on rc-robosim " + _version("rc-robosim")


def _version(dist: str) -> str:
    from importlib.metadata import PackageNotFoundError, version

    try:
        return version(dist)
    except PackageNotFoundError:
        return "?"


def direct_rsim(steps: int, repeat: int) -> list[tuple[str, dict]]:
    """rSim stepped as rSoccer's ``RSimSSL`` does: 1 blue robot, 25 ms per step, state read back."""
    import robosim

    class Direct:
        action_space = type("S", (), {"shape": (3,)})()

        def __init__(self):
            self.sim = robosim.SSL(2, 1, 0, int(RSOCCER_DT * 1000), np.zeros(4), np.array([[0.0, 0.0, 0.0]]),
                                   np.zeros((0, 3)))
            self.steps = 0
            self.bench_limit = 1200

        def reset(self):
            self.steps = 0
            self.sim.reset(np.array([0.5, 0.0, 0.0, 0.0]), np.array([[0.0, 0.0, 0.0]]), np.zeros((0, 3)))

        def step(self, a):
            cmd = np.zeros((1, 8))
            cmd[0, 1:4] = a * np.array([2.5, 2.5, 10.0])
            self.sim.step(cmd)
            state = self.sim.get_state()
            self.steps += 1
            return np.asarray(state, dtype=np.float32), 0.0, False, {}

    return [("rSim direct (as RSimSSL)", {**_best(Direct, steps, repeat, _gym_reset), "dt": RSOCCER_DT})]


def _sim_ratio(r: dict, b: dict) -> float:
    return r["rate"] * r["dt"] / (b["rate"] * b["dt"])


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=3000)
    ap.add_argument("--repeat", type=int, default=3)
    args = ap.parse_args()
    con = Console()
    try:
        import gymnasium  # noqa: F401
    except ModuleNotFoundError:
        con.print("gymnasium is not installed (pip install 'sslcombo[gym]'): nothing to measure")
        return
    mine = ours(args.steps, args.repeat)
    base, source = rsoccer(args.steps, args.repeat)
    t = Table(title=f"Environment steps per CPU second, one core ({args.steps} random steps, best of {args.repeat})")
    for col in ("environment", "step [ms]", "resets", "steps / CPU s", "sim s / CPU s"):
        t.add_column(col, justify="right" if col != "environment" else "left")
    for name, r in mine + base:
        t.add_row(name, f"{1000 * r['dt']:.0f}", str(r["resets"]), f"{r['rate']:.0f}", f"{r['rate'] * r['dt']:.1f}")
    con.print(t)
    con.print(f"baseline: {source}")
    ratios = Table(title="Ours / baseline (steps per CPU s; in brackets simulated seconds per CPU s)")
    ratios.add_column("ours")
    for name, _ in base:
        ratios.add_column(name, justify="right")
    for name, r in mine:
        ratios.add_row(name, *[f"{r['rate'] / b['rate']:.2f}x ({_sim_ratio(r, b):.2f}x)" for _, b in base])
    con.print(ratios)
    worst = min(r["rate"] / b["rate"] for _, r in mine for _, b in base)
    best = max(r["rate"] / b["rate"] for _, r in mine for _, b in base)
    con.print(f"issue 19's target, 10x rSoccer's step rate: {'met' if worst >= 10 else 'NOT met'} "
              f"(ours / rSoccer between {worst:.2f}x and {best:.2f}x per step; "
              f"{min(_sim_ratio(r, b) for _, r in mine for _, b in base):.2f}x to "
              f"{max(_sim_ratio(r, b) for _, r in mine for _, b in base):.2f}x per simulated second)")
    shares = breakdown(args.steps)
    con.print("where one of our 10 ms steps goes (RedirectEnv, rsim-like): "
              + ", ".join(f"{k} {100 * v:.0f} %" for k, v in shares.items()))


if __name__ == "__main__":
    main()
