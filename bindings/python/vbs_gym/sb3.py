"""Stable-Baselines3 adapter: :class:`VBSVecEnv`, an SB3 ``VecEnv`` over the native batch.

    from stable_baselines3 import PPO
    from vbs_gym.sb3 import VBSVecEnv

    model = PPO("MlpPolicy", VBSVecEnv(8, target_depth=(20.0, 60.0))).learn(100_000)

Same-step reset as SB3 expects: when an environment ends, ``infos[i]["terminal_observation"]``
holds its last observation, ``infos[i]["TimeLimit.truncated"]`` tells a truncation (and not a
termination), and the returned observation is already the first of the next episode. It
composes with ``VecNormalize``, ``VecMonitor`` and the other SB3 wrappers.
"""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from . import _common
from ._core import OptionError
from .vector import VBSBuoyVectorEnv, VBSHoverVectorEnv

_VECTOR_ENVS = {"VBSHover-v0": VBSHoverVectorEnv, "VBSBuoy-v0": VBSBuoyVectorEnv}


class VBSVecEnv(VecEnv):
    """An SB3 ``VecEnv`` of ``num_envs`` environments stepped together by the Rust core.

    Args:
        num_envs: number of environments.
        env_id: ``"VBSHover-v0"`` (default) or ``"VBSBuoy-v0"``.
        **env_kwargs: the environments' keyword arguments (``params``, ``target_depth``,
            ``sensor_noise``, ``obs_mode``, ``reward_weights``, ``render_mode``,
            ``max_episode_steps``, ``on_non_finite``, ``threads``; ``sea`` for the buoy).
            With ``on_non_finite="terminate"`` (default) an environment whose physics went
            non-finite ends its episode with ``infos[i]["non_finite"] = True``; with
            ``"raise"`` ``step_wait`` raises :class:`vbs_gym.NonFinitePhysicsError`.

    The batch is one object, so ``get_attr`` returns the batch's attribute once per index,
    ``set_attr`` sets it for all environments and ``env_method`` calls the batch's method once
    per index. ``env_is_wrapped`` is False for every environment (there are no Gymnasium
    wrappers inside). Reset options are not used.
    """

    def __init__(self, num_envs: int = 1, env_id: str = "VBSHover-v0", **env_kwargs: Any):
        if env_id not in _VECTOR_ENVS:
            raise OptionError(f"env_id must be one of {sorted(_VECTOR_ENVS)}, got {env_id!r}")
        env_kwargs.pop("autoreset_mode", None)
        self.venv = _VECTOR_ENVS[env_id](num_envs, autoreset_mode=AutoresetMode.DISABLED, **env_kwargs)
        self.env_id = env_id
        self.render_mode = self.venv.render_mode
        self._actions: np.ndarray | None = None
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)

    # -- VecEnv API ------------------------------------------------------------------------------

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        obs, info = self.venv.reset(seed=seeds)
        self.reset_infos = _common.info_rows(info)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        actions = self._actions
        self._actions = None
        obs, reward, terminated, truncated, info = self.venv.step(actions)
        dones = terminated | truncated
        infos = _common.info_rows(info)
        for row, time_limit in zip(infos, (truncated & ~terminated).tolist()):
            row["TimeLimit.truncated"] = time_limit
        if "non_finite" in info:
            for i in np.flatnonzero(info["non_finite"]):
                infos[i]["non_finite"] = True
        if dones.any():
            for i in np.flatnonzero(dones):
                infos[i]["terminal_observation"] = obs[i].copy()
            r_obs, r_info = self.venv.reset(options={"reset_mask": dones})
            obs[dones] = r_obs[dones]
            for i in np.flatnonzero(dones):
                self.reset_infos[i] = _common.info_row(r_info, i)
        return obs, reward.astype(np.float32), dones, infos

    def close(self) -> None:
        self.venv.close()

    def get_images(self) -> Sequence[np.ndarray | None]:
        if self.render_mode != "rgb_array":
            return [None] * self.num_envs
        return list(self.venv.render())

    def render(self, mode: str | None = None) -> np.ndarray | None:
        return super().render(mode)

    def seed(self, seed: int | None = None) -> Sequence[int | None]:
        return super().seed(seed)

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        value = getattr(self.venv, attr_name)
        return [value for _ in self._get_indices(indices)]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        method = getattr(self.venv, method_name)
        return [method(*method_args, **method_kwargs) for _ in self._get_indices(indices)]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]
