"""Policy classes for Stable-Baselines3 on the env's observation, and the LQR written on it.

- :class:`DepthFeatures`: a features extractor adding fine-scale copies of the depth error and
  the heave velocity to the observation;
- :class:`ResidualLQRPolicy`: an actor-critic whose action mean is a (learnable) linear state
  feedback started at the paper's LQR, plus an optional MLP residual (``ppo_lqr_gains.yaml``,
  the former structured entry; today's is the environment's ``action_mode="residual"`` on the
  tuned LQG with a plain ``MlpPolicy``);
- :func:`lqr_obs_gain`: the digital LQR baseline as a matrix on the scaled observation.

Saved models pickle these classes by their import path. Models saved before the tools moved
out of the library name ``vbs_gym.train.DepthFeatures`` and ``vbs_gym.train.ResidualLQRPolicy``;
:mod:`vbs_gym.train` re-exports these classes so that such models still load.

This module imports torch and Stable-Baselines3 (the ``sb3`` extra).
"""

from __future__ import annotations

import json
from collections.abc import Sequence
from typing import Any

import numpy as np
import torch
from stable_baselines3.common.policies import ActorCriticPolicy
from stable_baselines3.common.torch_layers import BaseFeaturesExtractor

from . import _config, _core
from .baselines import LQR

__all__ = ["DepthFeatures", "ResidualLQRPolicy", "lqr_obs_gain"]

#: Positions of the AUV's observation entries, by name (the core's order).
_OBS = {name: i for i, name in enumerate(_core.AUV_OBS_NAMES)}
#: The divisors the env applies to each entry at the default parameters (SI units).
_SCALES = _core.observation_scales(None, "auv")


class DepthFeatures(BaseFeaturesExtractor):
    """The observation plus fine-scale copies of the depth error and the heave velocity.

    The env scales the depth error by 100 m and the heave velocity by 0.5 m/s, so holding a
    depth to a few centimetres means acting on inputs of order 1e-3. This extractor appends
    ``tanh(e / s)`` for each depth-error scale ``s`` (m) and ``tanh(w / s)`` for each
    velocity scale (m/s), computed from the observation with the env's scales
    (``depth_scale``, ``velocity_scale``: by default the core's at the default parameters,
    :func:`vbs_gym._core.observation_scales`). No parameters; the MLP sees ``9 + extras``.
    """

    def __init__(
        self,
        observation_space,
        depth_scales: Sequence[float] = (5.0, 1.0, 0.2),
        velocity_scales: Sequence[float] = (0.05, 0.01),
        depth_scale: float = _SCALES["depth_error"],
        velocity_scale: float = _SCALES["heave_velocity"],
    ):
        n = int(np.prod(observation_space.shape))
        super().__init__(observation_space, features_dim=n + len(depth_scales) + len(velocity_scales))
        self.register_buffer("_dgain", torch.tensor([depth_scale / s for s in depth_scales], dtype=torch.float32))
        self.register_buffer(
            "_vgain", torch.tensor([velocity_scale / s for s in velocity_scales], dtype=torch.float32)
        )

    def forward(self, obs):
        x = torch.flatten(obs, start_dim=1)
        e = torch.tanh(x[:, _OBS["depth_error"], None] * self._dgain)
        w = torch.tanh(x[:, _OBS["heave_velocity"], None] * self._vgain)
        return torch.cat([x, e, w], dim=1)


class ResidualLQRPolicy(ActorCriticPolicy):
    """An SB3 actor-critic whose action mean is ``clip(G obs, -1, 1) + MLP(features)``:
    a learned residual over a fixed linear state feedback ``G`` (2 x obs_dim, on the env's
    scaled observation). With ``base="lqr"`` (default) ``G`` is the paper's digital LQR
    on the observation (:func:`lqr_obs_gain`), so the untrained policy is the LQR; the
    residual head starts near zero. ``base_gain`` gives ``G`` explicitly.

    With ``learn_gain=True`` the gain itself is learned too, as ``G * exp(gain_lr_scale *
    S)`` with ``S`` (2 x obs_dim, a parameter, zero at the start) an element-wise log scale:
    PPO can then turn each feedback gain down (or up) directly; ``gain_lr_scale`` makes
    those steps larger than the MLP's. With ``residual=False`` the MLP head is left out: the
    policy is the learned linear feedback ``clip(G exp(gain_lr_scale S) obs)`` alone.
    The critic is an MLP either way."""

    def __init__(
        self,
        *args,
        base: str = "lqr",
        base_gain: Any = None,
        learn_gain: bool = False,
        gain_lr_scale: float = 10.0,
        residual: bool = True,
        **kwargs,
    ):
        self._init_learn_gain = bool(learn_gain)
        self._init_shape = None
        super().__init__(*args, **kwargs)
        if base_gain is None:
            n = self.observation_space.shape[0]
            # A model trained on the nine-entry observation reads its prefix (the LQR's gain on
            # the learning entries is zero).
            base_gain = lqr_obs_gain()[:, :n] if base == "lqr" else np.zeros((2, n))
        self.base = base
        self.learn_gain = bool(learn_gain)
        self.gain_lr_scale = float(gain_lr_scale)
        self.residual = bool(residual)
        self.register_buffer("base_gain", torch.as_tensor(np.asarray(base_gain, dtype=np.float32)))
        self._cur_obs = None

    def _build(self, lr_schedule) -> None:
        # The log gain scale must exist before the optimiser is made (in _build).
        if self._init_learn_gain:
            n = int(np.prod(self.observation_space.shape))
            self.gain_log_scale = torch.nn.Parameter(torch.zeros(2, n))
        super()._build(lr_schedule)

    def _get_constructor_parameters(self):
        data = super()._get_constructor_parameters()
        data.update(
            base=self.base,
            base_gain=self.base_gain.cpu().numpy().tolist(),
            learn_gain=self.learn_gain,
            gain_lr_scale=self.gain_lr_scale,
            residual=self.residual,
        )
        return data

    def gain(self):
        """The feedback gain applied now (2 x obs_dim)."""
        if self.learn_gain:
            return self.base_gain * torch.exp(self.gain_lr_scale * self.gain_log_scale)
        return self.base_gain

    def base_action(self, obs):
        x = torch.flatten(obs.float(), start_dim=1)
        return torch.clamp(x @ self.gain().T, -1.0, 1.0)

    def forward(self, obs, deterministic: bool = False):
        self._cur_obs = obs
        return super().forward(obs, deterministic)

    def evaluate_actions(self, obs, actions):
        self._cur_obs = obs
        return super().evaluate_actions(obs, actions)

    def get_distribution(self, obs):
        self._cur_obs = obs
        return super().get_distribution(obs)

    def _get_action_dist_from_latent(self, latent_pi):
        mean = self.base_action(self._cur_obs)
        if self.residual:
            mean = mean + self.action_net(latent_pi)
        return self.action_dist.proba_distribution(mean, self.log_std)


def lqr_obs_gain(target_depth: float = 60.0, params: Any = None) -> np.ndarray:
    """The digital LQR as a 2 x 9 matrix on the scaled observation: the baseline's command is
    ``clip(G @ obs, -1, 1)`` (checked to 1e-7 on random observations; the gain does not
    depend on the design depth on the defaults). Found by probing :class:`vbs_gym.baselines.LQR`."""
    n_obs = len(_OBS)
    eps = 1e-4
    pol = LQR(num_envs=n_obs + 1, target_depth=target_depth, params=params)
    scales = _core.observation_scales(json.dumps(_config.load_params(params)), "auv")
    obs = np.zeros((n_obs + 1, n_obs))
    obs[:, _OBS["depth"]] = target_depth / scales["depth"]  # at the target, no error
    for j in range(n_obs):
        obs[j + 1, j] += eps
    c = np.asarray(pol(obs), dtype=np.float64)
    return ((c[1:] - c[0]) / eps).T
