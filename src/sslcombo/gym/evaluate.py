"""A policy's success on a gym environment: seeded episodes, the rate with its Wilson interval.

Episode ``i`` of an evaluation is ``reset(seed=seed + i)``: every policy evaluated with the same
seed meets the same layouts and the same plants, so two policies are compared trial for trial.
Evaluations run on fresh plants (``plants=0``: each episode's plant is drawn from its own seed),
which a policy trained on a pool of plants (``sslcombo gym train --plants N``) has not seen.
The result file (``format: sslcombo-gym-evaluation``) records the command, the version, the
code hash and, per entry, the environment, its options, the policy, the seeds and the counts.
"""

from __future__ import annotations

import sys
import time
from collections import Counter
from datetime import datetime, timezone
from pathlib import Path

import gymnasium

from .. import __version__
from ..errors import ConfigError
from ..experiments.journal import code_hash
from ..experiments.results import write_json
from ..experiments.stats import wilson
from . import ENV_IDS
from .policies import POLICIES, make_policy

FORMAT = "sslcombo-gym-evaluation"
ENVS = {"redirect": "sslcombo/Redirect-v0", "123": "sslcombo/OneTwoThree-v0"}  #: short names on the command line


def env_id(name: str) -> str:
    """The registered id of a short name ("redirect", "123") or of an id itself."""
    if name in ENVS:
        return ENVS[name]
    if name in ENV_IDS:
        return name
    raise ConfigError(f"unknown environment {name!r}; expected one of {sorted(ENVS)} or {sorted(ENV_IDS)}")


def load_policy(name: str, env):
    """A policy by name (``policies.POLICIES``) or a trained model's ``.zip`` (``gym.train``)."""
    if name.endswith(".zip"):
        from .train import ModelPolicy

        return ModelPolicy(name, env)
    if name not in POLICIES:
        raise ConfigError(f"unknown policy {name!r}; expected one of {list(POLICIES)} or a trained model's .zip")
    return make_policy(name, env)


def run_episode(env, policy, seed: int) -> dict:
    """One episode of ``policy`` from ``reset(seed=seed)``: how it ended and what it earned."""
    obs, info = env.reset(seed=seed)
    total, steps = 0.0, 0
    while True:
        obs, r, term, trunc, info = env.step(policy(obs, env.unwrapped.view()))
        total += r
        steps += 1
        if term or trunc:
            return {"seed": seed, "success": bool(info["is_success"]), "outcome": info["outcome"],
                    "failure": info["failure"], "return": total, "steps": steps, "t": info["t"]}


def evaluate(env_name: str, policy: str, *, episodes: int, seed: int, **options) -> dict:
    """The entry of ``policy`` on ``env_name`` over ``episodes`` seeded episodes (see the module)."""
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise ConfigError(f"episodes must be an integer >= 1, got {episodes!r}")
    eid = env_id(env_name)
    env = gymnasium.make(eid, plants=0, **options)
    pol = load_policy(policy, env)
    if hasattr(pol, "wrap"):  # a trained model acts on the environment it was trained on (a residual one)
        env = pol.wrap(env)
    t0 = time.perf_counter()
    runs = [run_episode(env, pol, seed + i) for i in range(episodes)]
    wall = time.perf_counter() - t0
    env.close()
    k = sum(r["success"] for r in runs)
    steps = sum(r["steps"] for r in runs)
    return {"env": eid, "options": options, "policy": policy, "residual": getattr(pol, "residual", None),
            "episodes": episodes, "seeds": [seed, seed + episodes - 1],
            "success": k, "rate": k / episodes, "ci95": list(wilson(k, episodes)),
            "outcomes": dict(Counter(r["failure"] or "success" for r in runs)),
            "mean_return": sum(r["return"] for r in runs) / episodes, "steps": steps, "wall_s": wall,
            "steps_per_s": steps / wall if wall > 0 else None, "episodes_detail": runs}


def document(entries: list[dict]) -> dict:
    """The result file's document around ``entries``."""
    return {"format": FORMAT, "version": 1, "sslcombo": __version__, "code": code_hash(),
            "command": " ".join(["sslcombo", *sys.argv[1:]]),
            "date": datetime.now(timezone.utc).isoformat(timespec="seconds"), "entries": entries}


def write(entries: list[dict], path: str | Path) -> Path:
    return write_json(document(entries), path)
