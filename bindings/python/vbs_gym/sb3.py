"""Stable-Baselines3 adapter: :class:`VBSVecEnv`, an SB3 ``VecEnv`` over the native batch.

    from stable_baselines3 import PPO
    from vbs_gym.sb3 import VBSVecEnv

    model = PPO("MlpPolicy", VBSVecEnv(8, target_depth=(20.0, 60.0))).learn(100_000)

Same-step reset as SB3 expects: when an environment ends, ``infos[i]["terminal_observation"]``
holds its last observation, ``infos[i]["TimeLimit.truncated"]`` tells a truncation (and not a
termination), ``infos[i]["is_success"]`` whether it ended within ``success_tolerance`` (1 m)
of the target without terminating (what SB3's ``EvalCallback`` reads), and the returned
observation is already the first of the next episode. It composes with ``VecNormalize``,
``VecMonitor`` (wrap it in ``VecMonitor`` for ``evaluate_policy``'s episode statistics) and
the other SB3 wrappers.
"""

from __future__ import annotations

import os
from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium.vector import AutoresetMode
from stable_baselines3.common.vec_env.base_vec_env import VecEnv, VecEnvIndices, VecEnvStepReturn

from . import _common
from ._core import OptionError
from ._config import check_options
from .vector import VBSBuoyVectorEnv, VBSHoverVectorEnv

#: env id -> (vector env class, the keywords the id registers).
_VECTOR_ENVS: dict[str, tuple[type, dict[str, Any]]] = {
    "VBSHover-v1": (VBSHoverVectorEnv, {}),
    "VBSBuoy-v1": (VBSBuoyVectorEnv, {}),
    "VBSBuoySea-v1": (VBSBuoyVectorEnv, {"sea": True}),
}


def _check_info_keys(info_keys: Any) -> tuple[str, ...]:
    """``info_keys`` as a tuple of the environment's info key names; OptionError otherwise."""
    if isinstance(info_keys, str):
        if info_keys != "all":
            raise OptionError(f"info_keys must be 'all' or a sequence of info key names, got {info_keys!r}")
        return tuple(_common.INFO_KEYS)
    try:
        keys = tuple(info_keys)
    except TypeError:
        raise OptionError(f"info_keys must be 'all' or a sequence of info key names, got {info_keys!r}") from None
    unknown = [k for k in keys if k not in _common.INFO_KEYS]
    if unknown:
        raise OptionError(f"unknown info keys {unknown}: the keys are {', '.join(_common.INFO_KEYS)}")
    return keys


class VBSVecEnv(VecEnv):
    """An SB3 ``VecEnv`` of ``num_envs`` environments stepped together by the Rust core.

    Args:
        num_envs: number of environments.
        env_id: ``"VBSHover-v1"`` (default), ``"VBSBuoy-v1"`` or ``"VBSBuoySea-v1"``.
        success_tolerance: ``infos[i]["is_success"]`` at an episode's end is True when the
            episode was not terminated and ended within this distance (m) of its target.
        info_keys: which of the environment's info keys (``vbs_gym._core.INFO_KEYS``) each
            ``infos[i]`` holds besides what SB3 reads: ``()`` (the default: none, so the step
            builds only ``TimeLimit.truncated`` per environment, and at an episode's end
            ``terminal_observation`` and ``is_success``; SB3's ``VecMonitor`` adds the episode
            statistics), a sequence of key names, or ``"all"``. The observations, rewards and
            dones do not depend on it.
        **env_kwargs: the environments' keyword arguments (``params``, ``target_depth``,
            ``sensor_noise``, ``obs_mode``, ``reward_weights``, ``render_mode``,
            ``max_episode_steps``, ``on_non_finite``, ``threads``; ``sea`` for the buoy).
            With ``on_non_finite="terminate"`` (default) an environment whose physics went
            non-finite ends its episode with ``infos[i]["non_finite"] = True``; with
            ``"raise"`` ``step_wait`` raises :class:`vbs_gym.NonFinitePhysicsError`.

    There is no ``autoreset_mode`` keyword: SB3 needs the same-step reset this class does
    itself, and passing one raises :class:`vbs_gym.OptionError`.

    The batch is one object. ``get_attr`` returns, per index, that environment's
    ``target_depth`` or ``state`` (per-environment attributes) or else the batch's attribute;
    ``env_method("state")`` and ``env_method("set_state", s)`` act on the environments of
    ``indices`` only; any other method or ``set_attr`` acts on the whole batch, so it is
    called (once) only when ``indices`` selects every environment, and refused with
    :class:`vbs_gym.OptionError` otherwise. ``env_is_wrapped`` is False for every environment
    (there are no Gymnasium wrappers inside). ``set_options`` takes ``{"target_depth": d}``
    (one dict for all, or one per environment), used by the next ``reset()``.
    """

    def __init__(
        self,
        num_envs: int = 1,
        env_id: str = "VBSHover-v1",
        *,
        success_tolerance: float = 1.0,
        info_keys: Sequence[str] | str = (),
        **env_kwargs: Any,
    ):
        if env_id not in _VECTOR_ENVS:
            raise OptionError(f"env_id must be one of {sorted(_VECTOR_ENVS)}, got {env_id!r}")
        if "autoreset_mode" in env_kwargs:
            raise OptionError(
                "VBSVecEnv takes no autoreset_mode: SB3 needs the same-step reset (terminal_observation in the "
                "info, the next episode's first observation returned), which VBSVecEnv does itself; drop the keyword"
            )
        tol = float(success_tolerance)
        if not tol >= 0.0:
            raise OptionError(f"success_tolerance must be a non-negative number (m), got {success_tolerance!r}")
        self.success_tolerance = tol
        self.info_keys = _check_info_keys(info_keys)
        cls, registered = _VECTOR_ENVS[env_id]
        self.venv = cls(num_envs, autoreset_mode=AutoresetMode.DISABLED, **{**registered, **env_kwargs})
        self.env_id = env_id
        self.render_mode = self.venv.render_mode
        self._actions: np.ndarray | None = None
        super().__init__(num_envs, self.venv.single_observation_space, self.venv.single_action_space)

    # -- VecEnv API ------------------------------------------------------------------------------

    def _rows(self, info: dict[str, np.ndarray]) -> list[dict[str, Any]]:
        """One info dict per environment with the requested ``info_keys`` (none by default)."""
        if not self.info_keys:
            return [{} for _ in range(self.num_envs)]
        return _common.info_rows(info, self.info_keys)

    def reset(self) -> np.ndarray:
        seeds = self._seeds if any(s is not None for s in self._seeds) else None
        targets = [check_options("VBSVecEnv reset", o).get("target_depth") for o in self._options]
        options = {"target_depth": targets} if any(x is not None for x in targets) else None
        obs, info = self.venv.reset(seed=seeds, options=options)
        self.reset_infos = self._rows(info)
        self._reset_seeds()
        self._reset_options()
        return obs

    def step_async(self, actions: np.ndarray) -> None:
        self._actions = actions

    def step_wait(self) -> VecEnvStepReturn:
        actions = self._actions
        self._actions = None
        # The vector env's arrays as the core wrote them (fresh arrays, no Gymnasium info dict).
        obs, reward, terminated, truncated, info, faults = self.venv._step_raw(actions)
        dones = terminated | truncated
        time_limits = (truncated & ~terminated).tolist()
        if self.info_keys:
            infos = _common.info_rows(info, self.info_keys)
            for row, time_limit in zip(infos, time_limits):
                row["TimeLimit.truncated"] = time_limit
        else:
            # What SB3 reads of every step, built in one pass (the rest only where an episode ends).
            infos = [{"TimeLimit.truncated": t} for t in time_limits]
        if dones.any():
            success = ~terminated & (np.abs(info["depth_error"]) <= self.success_tolerance)
            for i in np.flatnonzero(dones):
                infos[i]["is_success"] = bool(success[i])
        if faults.any():
            for i in np.flatnonzero(faults):
                infos[i]["non_finite"] = True
        if dones.any():
            for i in np.flatnonzero(dones):
                infos[i]["terminal_observation"] = obs[i].copy()
            r_obs, r_info = self.venv._reset_raw(dones)
            obs[dones] = r_obs[dones]
            if self.info_keys:
                for i in np.flatnonzero(dones):
                    self.reset_infos[i] = _common.info_row(r_info, i, self.info_keys)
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

    def _whole_batch(self, what: str, indices: VecEnvIndices) -> list[int]:
        idx = list(self._get_indices(indices))
        if sorted(set(int(i) for i in idx)) != list(range(self.num_envs)):
            raise OptionError(
                f"VBSVecEnv: {what} acts on the whole batch (one object), so indices must select every "
                f"environment (or be None), got {indices!r}"
            )
        return idx

    def get_attr(self, attr_name: str, indices: VecEnvIndices = None) -> list[Any]:
        idx = list(self._get_indices(indices))
        if attr_name == "target_depth":
            depths = self.venv.target_depths
            return [float(depths[i]) for i in idx]
        if attr_name == "state":
            return [self.venv._core.state(int(i)) for i in idx]
        value = getattr(self.venv, attr_name)
        return [value for _ in idx]

    def set_attr(self, attr_name: str, value: Any, indices: VecEnvIndices = None) -> None:
        self._whole_batch(f"set_attr({attr_name!r})", indices)
        setattr(self.venv, attr_name, value)

    def env_method(self, method_name: str, *method_args, indices: VecEnvIndices = None, **method_kwargs) -> list[Any]:
        if method_name == "state":
            return [self.venv._core.state(int(i)) for i in self._get_indices(indices)]
        if method_name == "set_state":
            out = []
            for i in self._get_indices(indices):
                state = method_args[0] if method_args else method_kwargs["state"]
                self.venv._core.set_state(int(i), [float(x) for x in state])
                out.append(None)
            return out
        idx = self._whole_batch(f"env_method({method_name!r})", indices)
        result = getattr(self.venv, method_name)(*method_args, **method_kwargs)
        return [result for _ in idx]

    def env_is_wrapped(self, wrapper_class: type, indices: VecEnvIndices = None) -> list[bool]:
        return [False for _ in self._get_indices(indices)]


def load(
    path: str | os.PathLike,
    num_envs: int = 1,
    *,
    vecnormalize: str | os.PathLike | None = None,
    monitor: bool = True,
    **env_kwargs: Any,
) -> tuple[Any, VecEnv]:
    """A policy file and the environments it was trained on: ``(model, env)``.

        model, env = vbs_gym.sb3.load("agents/policies/ppo_mlp_estimate.zip")
        mean_return, std = evaluate_policy(model, env, n_eval_episodes=8)

    ``model`` is the SB3 model (the algorithm read from the file: PPO, SAC, TD3, A2C, DDPG) on
    the CPU. ``env`` is a :class:`VBSVecEnv` of ``num_envs`` environments built with the keywords
    the file records (the trainer's ``vbs_env_kwargs``, or those the observation space of any
    model trained on a vbs_gym env carries, so a plain ``model.save`` works too), under
    ``env_kwargs`` (the file's win where they meet, since the policy's actions and observations
    mean what they meant in training; its ``params`` sections are laid over yours), in a
    ``VecMonitor`` (``monitor=True``, for ``evaluate_policy``'s episode statistics), in a
    ``VecNormalize`` with the training's statistics (``training=False``, rewards not normalised)
    when there are any: ``vecnormalize``, or else the file beside the model that
    :func:`vbs_gym.evaluation.policies.find_vecnormalize` finds (``<stem>_vecnormalize.pkl``, a
    run's ``vecnormalize.pkl``). A file that records no keywords gives the defaults, with a
    warning that says so.
    """
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from .evaluation.policies import (
        _warn_unrecorded,
        _with_env_kwargs,
        find_vecnormalize,
        load_sb3_model,
        load_vecnormalize_stats,
        policy_kwargs_over,
        sb3_env_kwargs,
    )

    path = os.fspath(path)
    if not os.path.isfile(path):
        raise OptionError(f"no such SB3 model file: {path!r}")
    recorded = sb3_env_kwargs(path)
    if recorded is None:
        _warn_unrecorded(path)
        recorded = {}
    _with_env_kwargs(lambda envs: None, recorded)  # validates the recorded keywords
    stats_path = os.fspath(vecnormalize) if vecnormalize is not None else find_vecnormalize(path)
    if stats_path is not None:
        load_vecnormalize_stats(stats_path)  # a clear error for a bad file, before building
    model = load_sb3_model(path)
    kwargs = policy_kwargs_over(dict(env_kwargs), recorded)
    if isinstance(kwargs.get("target_depth"), list):
        kwargs["target_depth"] = tuple(kwargs["target_depth"])
    env: VecEnv = VBSVecEnv(int(num_envs), **kwargs)
    if monitor:
        env = VecMonitor(env)
    if stats_path is not None:
        env = VecNormalize.load(stats_path, env)
        env.training = False
        env.norm_reward = False
    return model, env
