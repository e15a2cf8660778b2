"""The SB3 trainer's staggered reset (the torchrl trainer's is in test_train_torchrl.py; both
are ``vbs_gym.tools.train.staggered_start`` on their APIs)."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("stable_baselines3")

from stable_baselines3.common.vec_env import VecMonitor  # noqa: E402

from vbs_gym.sb3 import VBSVecEnv  # noqa: E402
from vbs_gym.tools.train import _wrappers  # noqa: E402


def test_staggered_reset_puts_each_env_its_own_number_of_steps_into_an_episode():
    """Env i's first episode ends (truncated) after horizon - k_i steps, k_i drawn from the
    wrapper's seeded generator, and the reset's observations are the batch's."""
    n, horizon, seed = 10, 25, 3
    _, StaggeredReset = _wrappers()
    venv = VBSVecEnv(n, max_episode_steps=horizon)
    venv.seed(1)
    env = StaggeredReset(VecMonitor(venv), horizon, seed=seed)
    k = np.random.default_rng(seed).integers(0, horizon, size=n)
    assert len(set(k.tolist())) > 1
    obs = env.reset()
    assert obs.shape == (n, env.observation_space.shape[0]) and np.isfinite(obs).all()
    first_end = np.full(n, -1)
    zero = np.zeros((n,) + env.action_space.shape, dtype=np.float32)
    for step in range(1, horizon + 1):
        _, _, done, infos = env.step(zero)
        for i in np.flatnonzero(done & (first_end < 0)):
            assert infos[i].get("TimeLimit.truncated", False)
            first_end[i] = step
    np.testing.assert_array_equal(first_end, horizon - k)
    env.close()
