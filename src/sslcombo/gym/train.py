"""Training a policy on a gym environment with Stable-Baselines3 on CPU (the ``sslcombo[train]`` extra).

``train`` runs PPO (or SAC) with SB3's default multilayer perceptron for a budget of environment
steps on a pool of ``plants`` plants of the profile (``core.POOL_SEED``), and saves the model
(``.zip``) with a JSON record beside it (command, version, code hash, options, budget, wall time,
the episodes' success rate over the training). With ``residual`` the policy learns a bounded
correction of the hand-made skill (``gym.residual.ResidualAction``) instead of the whole action,
from an exploration noise of ``RESIDUAL_STD`` of the correction's bound. ``ModelPolicy`` turns a
saved model into a policy for ``gym.evaluate``, which measures it on fresh plants (wrapping the
environment as it was trained). Neither the tests nor the rest of the
package import this module's libraries: they are loaded when a model is trained or loaded.
"""

from __future__ import annotations

import json
import math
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
RESIDUAL_STD = 0.37  #: a residual policy's initial exploration (exp(-1)): of the correction's bound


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

    def __init__(self, env_id: str, options: dict, residual: float | None = None, log: str | None = None) -> None:
        self.env_id, self.options, self.residual, self.log = env_id, dict(options), residual, log

    def __call__(self):
        from stable_baselines3.common.monitor import Monitor

        from . import ENV_IDS  # noqa: F401  (registers the environments in this process)

        return Monitor(wrap(gymnasium.make(self.env_id, **self.options), self.residual), filename=self.log,
                       info_keywords=("is_success",))


def wrap(env, residual: float | None):
    """``env`` as a policy trained with ``residual`` (None: the whole action) acts on it."""
    if residual is None:
        return env
    from .residual import ResidualAction

    return ResidualAction(env, residual)


def hyper(algo: str, residual: float | None) -> dict:
    """The hyper-parameters we set for ``algo`` (a residual policy explores less: ``RESIDUAL_STD``)."""
    h = dict(HYPER[algo])
    if residual is not None:
        if algo == "ppo":  # SAC's exploration is learnt (its entropy), not set
            h["policy_kwargs"] = {"log_std_init": math.log(RESIDUAL_STD)}
    return h


def train(env_id: str, out: str | Path, *, algo: str = "ppo", steps: int, seed: int = 0, n_envs: int = 1,
          plants: int = 50, residual: float | None = None, **options) -> dict:
    """Train ``algo`` on ``env_id`` for ``steps`` environment steps; save ``out`` (.zip) and its record.
    ``residual``: the bound of a correction of the hand-made skill (None: learn the whole action)."""
    if algo not in ALGOS:
        raise ConfigError(f"unknown algorithm {algo!r}; expected one of {list(ALGOS)}")
    for name, v, lo in (("steps", steps, 1), ("n_envs", n_envs, 1), ("plants", plants, 0)):
        if isinstance(v, bool) or not isinstance(v, int) or v < lo:
            raise ConfigError(f"{name} must be an integer >= {lo}, got {v!r}")
    if residual is not None:
        from .residual import check_scale

        residual = check_scale(residual)
    out = Path(out)
    if out.suffix != ".zip":
        raise ConfigError(f"the model file must end in .zip, got {str(out)!r}")
    sb3 = _sb3()
    from stable_baselines3.common.vec_env import DummyVecEnv, SubprocVecEnv

    # every training episode's return, length and success: <out>.<rank>.monitor.csv (``figure`` reads them)
    factories = [EnvFactory(env_id, {"plants": plants, **options}, residual, str(out.with_suffix(f".{k}")))
                 for k in range(n_envs)]
    out.parent.mkdir(parents=True, exist_ok=True)
    venv = (SubprocVecEnv(factories) if n_envs > 1 else DummyVecEnv(factories))
    venv.seed(seed)
    model = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]("MlpPolicy", venv, seed=seed, device="cpu", verbose=0,
                                                   **hyper(algo, residual))
    t0 = time.perf_counter()
    model.learn(total_timesteps=steps)
    wall = time.perf_counter() - t0
    successes = [float(e["is_success"]) for e in model.ep_info_buffer] if model.ep_info_buffer else []
    venv.close()
    model.save(out)
    record = {"format": "sslcombo-gym-model", "version": 1, "sslcombo": __version__, "code": code_hash(),
              "command": " ".join(["sslcombo", *sys.argv[1:]]),
              "date": datetime.now(timezone.utc).isoformat(timespec="seconds"), "env": env_id, "algo": algo,
              "hyper": hyper(algo, residual), "residual": residual, "steps": steps, "seed": seed, "n_envs": n_envs, "plants": plants,
              "options": options, "wall_s": wall, "steps_per_s": steps / wall,
              "last_episodes_success": (sum(successes) / len(successes)) if successes else None,
              "last_episodes": len(successes), "model": out.name,
              "monitor": [out.with_suffix(f".{k}.monitor.csv").name for k in range(n_envs)]}
    write_json(record, out.with_suffix(".json"))
    return record


class ModelPolicy:
    """A saved SB3 model as a policy: its deterministic action for each observation. ``residual``
    (from the record beside the model) is the bound of its corrections of the hand-made skill, or
    None; ``wrap`` makes an environment what the model was trained on."""

    def __init__(self, path: str | Path, env) -> None:
        sb3 = _sb3()
        p = Path(path)
        if not p.is_file():
            raise ConfigError(f"model file {str(p)!r} does not exist")
        record = p.with_suffix(".json")
        rec = json.loads(record.read_text(encoding="utf-8")) if record.is_file() else {}
        algo, self.residual = rec.get("algo", "ppo"), rec.get("residual")
        if algo not in ALGOS:
            raise ConfigError(f"{str(record)!r} names the algorithm {algo!r}; expected one of {list(ALGOS)}")
        self.model = {"ppo": sb3.PPO, "sac": sb3.SAC}[algo].load(p, device="cpu")
        self.path = p
        self.wrap(env)

    def wrap(self, env):
        """``env`` as the model was trained on it (with the residual wrapper if it was), checked."""
        env = wrap(env, self.residual)
        if self.model.observation_space.shape != env.observation_space.shape:
            raise ConfigError(f"model {str(self.path)!r} observes {self.model.observation_space.shape}, the "
                              f"environment {env.observation_space.shape}: it was trained on another environment")
        return env

    def __call__(self, observation, view=None):
        return self.model.predict(observation, deterministic=True)[0]
