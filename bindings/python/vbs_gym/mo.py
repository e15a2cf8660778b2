"""The multi-objective environments (MO-Gymnasium's API): ``mo-vbs-hover-v1`` and
``mo-vbs-buoy-v1``, single and native vector forms.

They are VBSHover-v1 and VBSBuoy-v1 with the reward vector as the reward: ``step`` returns the
objectives' vector reward (float64, shape ``(3,)``; the vector form ``(num_envs, 3)``), in
:data:`vbs_gym.OBJECTIVES` order, and ``reward_space`` is a ``Box`` of that shape. Everything
else (observations, terminations, infos, keywords, seeding) is that of the scalar
environment, bit for bit, and the scalar environment's reward is the vector's weighted sum:
``mo_gymnasium.wrappers.LinearReward`` over ``mo-vbs-hover-v1`` at weights ``(1, 1, 1)`` gives
``VBSHover-v1`` to floating-point rounding (NumPy's dot may sum in another order)::

    import mo_gymnasium as mo_gym
    import vbs_gym  # registers the ids
    env = mo_gym.make("mo-vbs-hover-v1")
    obs, info = env.reset(seed=0)
    obs, vector_reward, terminated, truncated, info = env.step(env.action_space.sample())
"""

from __future__ import annotations

from typing import TYPE_CHECKING, Any

import numpy as np
from gymnasium import spaces

from . import _config
from .envs import VBSBuoyEnv, VBSHoverEnv
from .vector import BuoyVectorOptions, HoverVectorOptions, VBSBuoyVectorEnv, VBSHoverVectorEnv

if TYPE_CHECKING:
    from typing_extensions import Unpack

__all__ = ["MOVBSHoverEnv", "MOVBSBuoyEnv", "MOVBSHoverVectorEnv", "MOVBSBuoyVectorEnv", "reward_space"]


def reward_space(config: _config.EnvConfig) -> spaces.Box:
    """The vector reward's space: each entry is at most 0 and at least minus (the objective's
    largest per-step cost + its termination cost) over its scale."""
    o = config.objectives
    low = -(np.asarray(o["bounds"]) + np.asarray(o["termination_costs"])) / np.asarray(o["scales"])
    return spaces.Box(low=low, high=np.zeros_like(low), dtype=np.float64)


class _MOEnv:
    """The single form: the scalar env's step with the vector as its reward."""

    config: _config.EnvConfig

    def _setup(self, options: dict[str, Any]) -> None:
        super()._setup(options)  # type: ignore[misc]
        self.reward_space = reward_space(self.config)
        self.reward_dim = int(self.reward_space.shape[0])

    def step(self, action):
        obs, _, terminated, truncated, info = super().step(action)  # type: ignore[misc]
        return obs, info["vector_reward"].copy(), terminated, truncated, info


class MOVBSHoverEnv(_MOEnv, VBSHoverEnv):
    __doc__ = "``mo-vbs-hover-v1``: :class:`vbs_gym.VBSHoverEnv` with the vector reward.\n\n" + (
        VBSHoverEnv.__doc__ or ""
    )
    _env_name = "mo-vbs-hover-v1"


class MOVBSBuoyEnv(_MOEnv, VBSBuoyEnv):
    __doc__ = "``mo-vbs-buoy-v1``: :class:`vbs_gym.VBSBuoyEnv` with the vector reward.\n\n" + (
        VBSBuoyEnv.__doc__ or ""
    )
    _env_name = "mo-vbs-buoy-v1"


class _MOVectorEnv:
    """The vector form: rewards of shape (num_envs, number of objectives)."""

    config: _config.EnvConfig

    def _setup(self, num_envs: int, options: dict[str, Any]) -> None:
        super()._setup(num_envs, options)  # type: ignore[misc]
        self.single_reward_space = reward_space(self.config)
        self.reward_dim = int(self.single_reward_space.shape[0])
        self.reward_space = spaces.Box(
            low=np.tile(self.single_reward_space.low, (num_envs, 1)),
            high=np.tile(self.single_reward_space.high, (num_envs, 1)),
            dtype=np.float64,
        )

    def step(self, actions):
        obs, _, terminated, truncated, info = super().step(actions)  # type: ignore[misc]
        return obs, info["vector_reward"], terminated, truncated, info


class MOVBSHoverVectorEnv(_MOVectorEnv, VBSHoverVectorEnv):
    __doc__ = "Native vector form of ``mo-vbs-hover-v1``: rewards of shape (num_envs, 3).\n\n" + (
        VBSHoverVectorEnv.__doc__ or ""
    )
    _env_name = "mo-vbs-hover-v1"

    def __init__(self, num_envs: int = 1, **options: Unpack[HoverVectorOptions]) -> None:
        self._setup(num_envs, options)


class MOVBSBuoyVectorEnv(_MOVectorEnv, VBSBuoyVectorEnv):
    __doc__ = "Native vector form of ``mo-vbs-buoy-v1``: rewards of shape (num_envs, 3).\n\n" + (
        VBSBuoyVectorEnv.__doc__ or ""
    )
    _env_name = "mo-vbs-buoy-v1"

    def __init__(self, num_envs: int = 1, **options: Unpack[BuoyVectorOptions]) -> None:
        self._setup(num_envs, options)
