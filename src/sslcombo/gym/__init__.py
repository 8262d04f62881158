"""Gymnasium environments on the embedded simulator (the ``sslcombo[gym]`` extra).

Importing this package registers

- ``sslcombo/Redirect-v0`` (``gym.redirect_env.RedirectEnv``): B meets a pass from a scripted A
  and kicks it on, one touch, within C's reach;
- ``sslcombo/OneTwoThree-v0`` (``gym.onetwothree_env.OneTwoThreeEnv``): the whole 1-2-3 shoot
  with B and C commanded, against a stationary or active keeper.

Both run on a plant the AI does not know (option ``plant``), observe our world model (never the
simulator's truth) and pass ``gymnasium.utils.env_checker.check_env``. ``docs/gym.md`` gives the
spaces, the reward and the baselines.

    import gymnasium, sslcombo.gym
    env = gymnasium.make("sslcombo/Redirect-v0", plant="rsim-like")
"""

from __future__ import annotations

import gymnasium  # the extra: pip install 'sslcombo[gym]'

from .layout import LayoutRanges
from .onetwothree_env import OneTwoThreeEnv
from .redirect_env import RedirectEnv

__all__ = ["ENV_IDS", "LayoutRanges", "OneTwoThreeEnv", "RedirectEnv"]

#: id -> entry point (no step limit: each episode ends at its own timeout)
ENV_IDS = {
    "sslcombo/Redirect-v0": "sslcombo.gym.redirect_env:RedirectEnv",
    "sslcombo/OneTwoThree-v0": "sslcombo.gym.onetwothree_env:OneTwoThreeEnv",
}

for env_id, entry_point in ENV_IDS.items():
    if env_id not in gymnasium.registry:
        gymnasium.register(id=env_id, entry_point=entry_point)
