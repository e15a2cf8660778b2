"""The SB3 trainer's staggered reset (the torchrl trainer's is in test_train_torchrl.py; both
are ``vbs_gym.tools.trainer_common.staggered_start`` on their APIs)."""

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


def test_staggered_reset_leaves_the_monitor_counting_each_environments_own_episode():
    """The stagger's masked resets bypass ``VecMonitor``; the wrapper clears the monitor's
    counters there, so every episode it reports, the first included, is one whole episode of
    the environment (``horizon`` steps, the return of those steps), not the stagger plus it."""
    n, horizon, seed = 6, 20, 5
    _, StaggeredReset = _wrappers()
    venv = VBSVecEnv(n, max_episode_steps=horizon)
    venv.seed(2)
    env = StaggeredReset(VecMonitor(venv), horizon, seed=seed)
    env.reset()
    zero = np.zeros((n,) + env.action_space.shape, dtype=np.float32)
    lengths, first, later, own, count = [], [], [], np.zeros(n), np.zeros(n, dtype=int)
    for _ in range(2 * horizon):
        _, rew, done, infos = env.step(zero)
        own += rew
        for i in np.flatnonzero(done):
            lengths.append(infos[i]["episode"]["l"])
            (first if count[i] == 0 else later).append((infos[i]["episode"]["r"], own[i]))
            own[i], count[i] = 0.0, count[i] + 1
    assert len(first) == n and len(later) >= n - 1
    assert set(lengths) == {horizon}, lengths
    # A first episode's return also counts the stagger's zero-command steps, which the learner
    # did not see (rewards are <= 0); a later one is exactly the learner's.
    assert all(r <= seen + 1e-3 for r, seen in first), first
    np.testing.assert_allclose([r for r, _ in later], [seen for _, seen in later], rtol=1e-5)
    env.close()
