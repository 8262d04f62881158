"""A residual action for the gym environments: the agent corrects our hand-made skill.

``ResidualAction`` wraps an environment so that its action is a bounded correction added to what
``policies.HandMadePolicy`` asks for at the same step: the environment receives
``clip(hand_made + scale * correction, -1, 1)`` with the correction in [-1, 1] per entry, so a
correction of zero is the hand-made skill exactly, and ``scale`` bounds how far a learned policy
can move from it (in units of the robot's limits). The wrapped observation is the environment's
followed by the hand-made action it will be corrected against (both from our world model only:
the hand-made policy reads ``env.view()``). The reward, the endings and ``info`` are the
environment's; ``info["hand_made"]`` is the action that was corrected.

This is what makes learning feasible on a CPU budget: a policy that starts at zero correction
starts at the skill's success rate and learns only where the plant differs from our models.
"""

from __future__ import annotations

import math

import gymnasium
import numpy as np
from gymnasium import spaces

from ..errors import ConfigError, InputError
from .policies import HandMadePolicy

DEFAULT_SCALE = 0.3  #: the correction's bound, in units of the robot's limits


def check_scale(scale) -> float:
    """``scale`` as a float in (0, 2], or a ``ConfigError`` naming it."""
    if isinstance(scale, bool) or not isinstance(scale, (int, float)) or not math.isfinite(scale) \
            or not 0.0 < scale <= 2.0:
        raise ConfigError(f"the residual scale must be a number in (0, 2], got {scale!r}")
    return float(scale)


class ResidualAction(gymnasium.Wrapper):
    """The action is a correction of the hand-made skill's, at most ``scale`` of the limits (see
    the module docstring)."""

    def __init__(self, env: gymnasium.Env, scale: float = DEFAULT_SCALE) -> None:
        super().__init__(env)
        self.scale = check_scale(scale)
        self.base = HandMadePolicy(env)
        n = env.action_space.shape[0]
        low = np.concatenate([env.observation_space.low, -np.ones(n, np.float32)])
        high = np.concatenate([env.observation_space.high, np.ones(n, np.float32)])
        self.observation_space = spaces.Box(low, high, dtype=np.float32)
        self.action_space = spaces.Box(-1.0, 1.0, (n,), np.float32)
        self._hand = np.zeros(n, np.float32)

    def _observe(self, obs) -> np.ndarray:
        self._hand = self.base(obs, self.env.unwrapped.view())
        return np.concatenate([obs, self._hand]).astype(np.float32)

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        return self._observe(obs), info

    def step(self, action):
        try:
            a = np.asarray(action, dtype=np.float32).reshape(self.action_space.shape)
        except (TypeError, ValueError) as exc:
            raise InputError(f"a correction must be {self.action_space.shape[0]} numbers in [-1, 1], "
                              f"got {action!r}") from exc
        hand = self._hand
        out = np.clip(hand + self.scale * np.clip(a, -1.0, 1.0), -1.0, 1.0)
        obs, reward, terminated, truncated, info = self.env.step(out)
        info["hand_made"] = hand
        if terminated or truncated:  # the skill is not ticked past the end of its episode
            return np.concatenate([obs, np.zeros_like(hand)]).astype(np.float32), reward, terminated, truncated, info
        return self._observe(obs), reward, terminated, truncated, info
