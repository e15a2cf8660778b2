"""Ray RLlib integration: the native batched ``VectorEnv`` inside each RLlib env runner.

    from vbs_gym.rllib import ppo_config
    algo = ppo_config(num_env_runners=2, num_envs_per_env_runner=64, sensor_noise=True).build_algo()
    algo.train()

Needs the ``rllib`` extra (``ray[rllib]==2.61.0``, which pins ``gymnasium==1.2.2``, so it lives in
its own environment: ``make test-rllib`` builds ``.venv-rllib``). Importing :mod:`vbs_gym` does not
import this module, and this module imports Ray only inside its functions.

How the env runner gets the native batch (RLlib 2.61, new API stack): :func:`register` registers
each id (``VBSHover-v1``, ``VBSBuoy-v1``, ``VBSBuoySea-v1``) with ``ray.tune.registry.register_env``.
``SingleAgentEnvRunner.make_env`` then registers the creator with Gymnasium under a private id, with
``vector_entry_point=lambda num_envs: creator(env_config | {"num_envs": num_envs})``, and calls
``gym.make_vec(..., vectorization_mode=config.gym_env_vectorize_mode)``. With
``gym_env_vectorize_mode="vector_entry_point"`` (what :func:`ppo_config` sets) the creator is called
once per runner with ``num_envs`` and returns ``gym.make_vec(env_id, num_envs=N,
vectorization_mode="vector_entry_point", **env_config)``: one ``VBSHoverVectorEnv`` of N vehicles,
stepped in one Rust call. The runner's sampler expects Gymnasium's default ``next_step`` autoreset
(a finished sub-env's next step returns only its reset observation, which it records with
``add_env_reset``); the creator sets ``autoreset_mode="next_step"`` unless ``env_config`` names one.
"""

from __future__ import annotations

import functools
from typing import Any

__all__ = ["ENV_IDS", "make_env", "register", "ppo_config", "vector_env_class_names", "export_torchscript"]

#: The ids :func:`register` registers with Ray (the same names as Gymnasium's).
ENV_IDS = ("VBSHover-v1", "VBSBuoy-v1", "VBSBuoySea-v1")


def make_env(env_id: str, config: dict[str, Any] | None = None) -> Any:
    """The env creator registered with Ray: ``config`` is RLlib's ``env_config`` (an ``EnvContext``).

    With a ``num_envs`` key (what RLlib's vector entry point adds) it returns the native vector env
    ``gym.make_vec(env_id, num_envs=..., vectorization_mode="vector_entry_point", **rest)`` with
    ``autoreset_mode="next_step"`` by default; without, the single env ``gym.make(env_id, **config)``.
    Every other key is a ``gym.make`` keyword (``sensor_noise``, ``target_depth``, ``params``, ...).
    """
    import gymnasium as gym

    import vbs_gym  # noqa: F401 - registers the Gymnasium ids in this (worker) process

    kwargs = dict(config or {})
    num_envs = kwargs.pop("num_envs", None)
    if num_envs is None:
        kwargs.pop("autoreset_mode", None)
        return gym.make(env_id, **kwargs)
    kwargs.setdefault("autoreset_mode", "next_step")
    return gym.make_vec(env_id, num_envs=int(num_envs), vectorization_mode="vector_entry_point", **kwargs)


def register(env_ids: tuple[str, ...] | list[str] = ENV_IDS) -> None:
    """Register the ids with ``ray.tune.registry.register_env`` (idempotent; call after or before
    ``ray.init``: Ray keeps the creators for every worker)."""
    from ray.tune.registry import register_env

    for env_id in env_ids:
        register_env(env_id, functools.partial(make_env, env_id))


def ppo_config(
    env_id: str = "VBSHover-v1",
    *,
    num_env_runners: int = 2,
    num_envs_per_env_runner: int = 64,
    **env_kwargs: Any,
) -> Any:
    """A ready ``PPOConfig`` (new API stack) on ``env_id`` with the native vector env per runner.

    ``env_kwargs`` are the ``gym.make`` / ``gym.make_vec`` keywords, passed through ``env_config``
    (``sensor_noise=True``, ``target_depth=(10, 62)``, ``max_episode_steps=600``, ``threads=1``, ...).
    Registers the ids (:func:`register`). Change anything else on the returned config as usual:
    ``.training(...)``, ``.rl_module(...)``, ``.resources(...)``.
    """
    from ray.rllib.algorithms.ppo import PPOConfig

    register()
    return (
        PPOConfig()
        .api_stack(enable_rl_module_and_learner=True, enable_env_runner_and_connector_v2=True)
        .environment(env=env_id, env_config=dict(env_kwargs))
        .env_runners(
            num_env_runners=num_env_runners,
            num_envs_per_env_runner=num_envs_per_env_runner,
            gym_env_vectorize_mode="vector_entry_point",
        )
    )


def vector_env_class_names(algo: Any) -> list[str]:
    """The class name of the (unwrapped) vector env in each remote env runner of ``algo`` (the
    local runner's, if there are no remote ones)."""
    names = algo.env_runner_group.foreach_env_runner(
        lambda r: type(r.env.unwrapped).__name__ if r.env is not None else None,
        local_env_runner=False,
    )
    names = [n for n in names if n is not None]
    if not names:
        names = algo.env_runner_group.foreach_env_runner(
            lambda r: type(r.env.unwrapped).__name__ if r.env is not None else None,
            local_env_runner=True,
        )
    return [n for n in names if n is not None]


def _deterministic_module(rl_module: Any) -> Any:
    import torch

    from ray.rllib.core.columns import Columns

    class DeterministicPolicy(torch.nn.Module):
        """obs (batch, obs_dim) -> the action distribution's mean (batch, act_dim)."""

        def __init__(self, module: Any) -> None:
            super().__init__()
            self.module = module

        def forward(self, obs: torch.Tensor) -> torch.Tensor:
            out = self.module.forward_inference({Columns.OBS: obs})
            inputs = out[Columns.ACTION_DIST_INPUTS]
            mean, _log_std = torch.chunk(inputs, 2, dim=-1)
            return mean

    return DeterministicPolicy(rl_module)


def export_torchscript(rl_module: Any, path: str, obs_dim: int) -> str:
    """Write the RL module's deterministic forward pass (the Gaussian's mean; actions in [-1, 1]
    as the env takes them, since RLlib's default ``normalize_actions`` is the identity on this
    action space) as a TorchScript file that ``vbs-gym eval --policy PATH`` runs. Returns ``path``."""
    import torch

    wrapper = _deterministic_module(rl_module).eval()
    example = torch.zeros(4, obs_dim, dtype=torch.float32)
    with torch.no_grad():
        traced = torch.jit.trace(wrapper, example, check_trace=False)
        # The trace must not have baked in the batch size.
        for n in (1, 7):
            x = torch.randn(n, obs_dim)
            if not torch.allclose(traced(x), wrapper(x), atol=1e-5):
                raise RuntimeError("the traced policy differs from the RL module")
    traced.save(path)
    return path
