"""Training a policy on a gym environment with Stable-Baselines3 on CPU (the ``sslcombo[train]`` extra).

``train`` runs PPO (or SAC) with SB3's default multilayer perceptron for a budget of environment
steps on a pool of ``plants`` plants of the profile (``core.POOL_SEED``), and saves the model
(``.zip``) with a JSON record beside it (command, version, code hash, options, budget, wall time,
the episodes' success rate over the training). ``ModelPolicy`` turns a saved model into a policy
for ``gym.evaluate``, which measures it on fresh plants. Neither the tests nor the rest of the
package import this module's libraries: they are loaded when a model is trained or loaded.
"""

from __future__ import annotations

import json
import sys
import time
from datetime import datetime, timezone
from pathlib import Path

import gymnasium

from .. import __version__
from ..errors import ConfigError
from ..experiments.journal import code_hash
from ..experiments.results import write_json

ALGOS = ("ppo", "sac")
#: the hyper-parameters we set (the rest are SB3's defaults); gamma: episodes last 150-500 steps
HYPER = {"ppo": {"n_steps": 1024, "batch_size": 256, "gamma": 0.995, "gae_lambda": 0.95, "learning_rate": 3e-4},
         "sac": {"gamma": 0.995, "learning_starts": 5000, "buffer_size": 200_000}}


def _sb3():
    try:
        import stable_baselines3
        import torch
    except ModuleNotFoundError as exc:
        raise ConfigError(f"training needs the train extra (stable-baselines3, torch): "
                          f"pip install 'sslcombo[train]' ({exc})") from exc
    torch.set_num_threads(1)
    return stable_baselines3


class EnvFactory:
    """Makes one environment in a worker process (picklable: SB3's subprocesses import it)."""

    def __init__(self, env_id: str, options: dict) -> None:
        self.env_id, self.options = env_id, dict(options)

    def __call__(self):
        from stable_baselines3.common.monitor import Monitor

        from . import ENV_IDS  # noqa: F401  (registers the environments in this process)

        return Monitor(gymnasium.make(self.env_id, **self.options), info_keywords=("is_success",))


def train(env_id: str, out: str | Path, *, algo: str = "ppo", steps: int, seed: int = 0, n_envs: int = 1,
          plants: int = 50, **options) -> dict:
    """Train ``algo`` on ``env_id`` for ``steps`` environment steps; save ``out`` (.zip) and its record."""
    if algo not in ALGOS:
        raise ConfigError(f"unknown algorithm {algo!r}; expected one of {list(ALGOS)}")
    for name, v, lo in (("steps", steps, 1), ("n_envs", n_envs, 1), ("plants", plants, 0)):
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise ConfigError(f"{name} must be an integer >= {lo}, got {v!r}")
    out = Path(out)
    if out.suffix != ".zip":
        raise ConfigError(f"the model file must end in .zip, got {str(out)!r}")
    sb3 = _sb3()
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    factory = EnvFactory(env_id, {"plants": plants, **options})
    venv = (SubprocVecEnv([factory] * n_envs) if n_envs > 1 else DummyVecEnv([factory]))
    venv.seed(seed)
    model = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]("MlpPolicy", venv, seed=seed, device="cpu", verbose=0,
                                                   **HYPER[algo])
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - t0
    successes = [float(e["is_success"]) for e in model.ep_info_buffer] if model.ep_info_buffer else []
    venv.close()
    out.parent.mkdir(parents=True, exist_ok=True)
    model.save(out)
    record = {"format": "sslcombo-gym-model", "version": 1, "sslcombo": __version__, "code": code_hash(),
              "command": " ".join(["sslcombo", *sys.argv[1:]]),
              "date": datetime.now(timezone.utc).isoformat(timespec="seconds"), "env": env_id, "algo": algo,
              "hyper": HYPER[algo], "steps": steps, "seed": seed, "n_envs": n_envs, "plants": plants,
              "options": options, "wall_s": wall, "steps_per_s": steps / wall,
              "last_episodes_success": (sum(successes) / len(successes)) if successes else None,
              "last_episodes": len(successes), "model": out.name}
    write_json(record, out.with_suffix(".json"))
    return record


class ModelPolicy:
    """A saved SB3 model as a policy: its deterministic action for each observation."""

    def __init__(self, path: str | Path, env) -> None:
        sb3 = _sb3()
        p = Path(path)
        if not p.is_file():
            raise ConfigError(f"model file {str(p)!r} does not exist")
        record = p.with_suffix(".json")
        algo = json.loads(record.read_text(encoding="utf-8")).get("algo", "ppo") if record.is_file() else "ppo"
        if algo not in ALGOS:
            raise ConfigError(f"{str(record)!r} names the algorithm {algo!r}; expected one of {list(ALGOS)}")
        self.model = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo].load(p, device="cpu")
        if self.model.observation_space.shape != env.observation_space.shape:
            raise ConfigError(f"model {str(p)!r} observes {self.model.observation_space.shape}, the environment "
                              f"{env.observation_space.shape}: it was trained on another environment")

    def __call__(self, observation, view=None):
        return self.model.predict(observation, deterministic=True)[0]
