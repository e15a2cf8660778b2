"""The multi-objective forms through MO-Gymnasium and morl-baselines, as their docs use them.

Collected only where both are importable: ``make test-morl`` runs it in ``.venv-morl``
(MO-Gymnasium's pygame-ce would replace the main venv's pygame); the main venv's pytest skips it.
"""

import numpy as np
import pytest

mo_gym = pytest.importorskip("mo_gymnasium")
pytest.importorskip("morl_baselines")

import gymnasium as gym  # noqa: E402
from mo_gymnasium.wrappers import LinearReward, MORecordEpisodeStatistics  # noqa: E402
from mo_gymnasium.wrappers.vector import MORecordEpisodeStatistics as MOVectorStatistics  # noqa: E402

import vbs_gym  # noqa: E402, F401  (registers the ids)


def test_mo_gymnasium_make_builds_the_vector_reward_env():
    env = mo_gym.make("mo-vbs-hover-v1")
    assert env.unwrapped.reward_space.shape == (3,)
    env.reset(seed=0)
    _, vector, *_ = env.step(env.action_space.sample())
    assert vector.shape == (3,) and env.unwrapped.reward_space.contains(vector)
    assert mo_gym.make("mo-vbs-buoy-v1").unwrapped.reward_dim == 3


@pytest.mark.parametrize("kwargs", [{}, {"target_depth": (10.0, 60.0)}, {"params": {"water": {"payload": {"enabled": True}}}}])
def test_vbshover_is_linear_reward_over_the_mo_env_at_the_default_weights(kwargs):
    mo = LinearReward(mo_gym.make("mo-vbs-hover-v1", **kwargs))
    scalar = gym.make("VBSHover-v1", **kwargs)
    rng = np.random.default_rng(1)
    o1, i1 = mo.reset(seed=3)
    o2, i2 = scalar.reset(seed=3)
    np.testing.assert_array_equal(o1, o2)
    for _ in range(400):
        a = rng.uniform(-1, 1, 2).astype(np.float32)
        o1, r1, t1, u1, i1 = mo.step(a)
        o2, r2, t2, u2, i2 = scalar.step(a)
        # The reward to floating-point rounding (NumPy's dot may sum in another order); the
        # observations, terminations and infos bit for bit (LinearReward's own keys,
        # vector_reward and reward_weights, hold the same values as the scalar env's).
        assert r1 == pytest.approx(r2, rel=1e-12, abs=1e-12)
        np.testing.assert_array_equal(o1, o2)
        assert (t1, u1) == (t2, u2)
        assert set(i1) == set(i2)
        for k in i2:
            np.testing.assert_array_equal(i1[k], i2[k], err_msg=k)
        if t1 or u1:
            break


def test_mo_record_episode_statistics_sums_the_vector_single_and_vector():
    env = MORecordEpisodeStatistics(mo_gym.make("mo-vbs-hover-v1", params={"episode": {"max_time": 60.0}}), gamma=0.99)
    env.reset(seed=0)
    total = np.zeros(3)
    while True:
        _, v, term, trunc, info = env.step(np.array([0.3, 0.3], np.float32))
        total += v
        if term or trunc:
            break
    np.testing.assert_allclose(info["episode"]["r"], total, rtol=1e-5)
    assert info["episode"]["l"] == 60
    vec = MOVectorStatistics(gym.make_vec("mo-vbs-hover-v1", num_envs=3, params={"episode": {"max_time": 20.0}}))
    vec.reset(seed=0)
    for _ in range(20):
        _, rewards, term, trunc, info = vec.step(np.zeros((3, 2), np.float32))
        assert rewards.shape == (3, 3)
    assert "episode" in info and np.asarray(info["episode"]["r"]).shape == (3, 3)


def test_morl_baselines_capql_trains_on_the_mo_env():
    from morl_baselines.multi_policy.capql.capql import CAPQL

    env = MORecordEpisodeStatistics(
        mo_gym.make("mo-vbs-hover-v1", action_mode="heave_trim", params={"episode": {"max_time": 300.0}}), gamma=0.99
    )
    agent = CAPQL(env, learning_rate=3e-4, gamma=0.99, buffer_size=20_000, net_arch=[64, 64], batch_size=64,
                  learning_starts=500, log=False, seed=0, device="cpu")
    agent.train(total_timesteps=3_000, eval_env=None, ref_point=None)
    obs, _ = env.reset(seed=1)
    action = agent.eval(obs, np.array([0.5, 0.3, 0.2], dtype=np.float32))
    assert np.shape(action) == (2,) and np.all(np.abs(action) <= 1.0 + 1e-6)
