"""Gymnasium's and SB3's env checkers, the SB3 adapter (VecNormalize, VecMonitor, PPO,
SubprocVecEnv) and torchrl's GymWrapper."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym import VBSBuoyEnv, VBSHoverEnv

from _helpers import SHORT, assert_same


@pytest.mark.parametrize("cls", [VBSHoverEnv, VBSBuoyEnv])
def test_gymnasium_check_env(cls):
    from gymnasium.utils.env_checker import check_env

    with warnings.catch_warnings():
        warnings.simplefilter("error")  # no checker warning either
        check_env(cls(), skip_render_check=True)
    check_env(gym.make(cls._env_name).unwrapped, skip_render_check=True)


@pytest.mark.parametrize("cls", [VBSHoverEnv, VBSBuoyEnv])
def test_sb3_check_env(cls):
    from stable_baselines3.common.env_checker import check_env

    check_env(cls(), warn=True)


def test_vbs_vec_env_protocol():
    from stable_baselines3.common.vec_env import VecEnv

    from vbs_gym.sb3 import VBSVecEnv

    venv = VBSVecEnv(4, info_keys="all", **SHORT)
    assert isinstance(venv, VecEnv) and venv.num_envs == 4
    assert venv.seed(10) == [10, 11, 12, 13]
    obs = venv.reset()
    assert obs.shape == (4, 14) and obs.dtype == np.float32
    # the seeds reach the environments: env i gets the stream of seed 10 + i
    single = VBSHoverEnv(**SHORT)
    assert_same(obs[2], single.reset(seed=12)[0])
    assert venv.get_attr("render_mode") == [None] * 4
    assert venv.get_attr("max_episode_steps", indices=[0, 1]) == [30, 30]
    assert venv.env_is_wrapped(gym.Wrapper) == [False] * 4
    assert venv.env_method("state", indices=[3])[0].shape == (6,)
    venv.set_attr("threads", 2)
    assert venv.get_attr("threads") == [2] * 4
    ended = 0
    act = np.array([[1.0, 1.0], [-1.0, -1.0], [1.0, 1.0], [-1.0, -1.0]], np.float32)
    for _ in range(40):
        obs, rew, dones, infos = venv.step(act)
        assert rew.shape == (4,) and dones.dtype == np.bool_ and len(infos) == 4
        for i in range(4):
            for k in ("depth", "heave_velocity", "pitch", "pitch_rate", "ballast", "pump_flow", "step_energy", "depth_error"):
                assert k in infos[i]
            if dones[i]:
                ended += 1
                assert infos[i]["terminal_observation"].shape == (14,)
                assert not np.array_equal(infos[i]["terminal_observation"], obs[i])
                # flooding ends by termination (crush depth), expelling by truncation
                assert infos[i]["TimeLimit.truncated"] == (i % 2 == 1)
    assert ended >= 4
    venv.close()


def test_sb3_infos_equal_the_single_env_info_rows():
    """The adapter's column-wise infos hold what the single env's info has, value and type."""
    from vbs_gym import _common, _core

    core = _core.BatchEnv(num_envs=37)
    core.reset()
    info = core.step(np.linspace(-1, 1, 74, dtype=np.float32).reshape(37, 2))[4]
    rows = _common.info_rows(info)
    assert len(rows) == 37
    for i, row in enumerate(rows):
        ref = _common.info_row(info, i)
        assert list(row) == list(ref)
        for k, v in ref.items():
            assert type(row[k]) is type(v), k
            assert np.array_equal(row[k], v), k
            if isinstance(v, np.ndarray):
                assert row[k].dtype == v.dtype and row[k].shape == v.shape
    # The rows do not share memory with the core's output arrays.
    rows[0]["ballast"][0] = 99.0
    assert info["ballast"][0, 0] != 99.0


def test_vbs_vec_env_with_vecnormalize_and_vecmonitor():
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from vbs_gym.sb3 import VBSVecEnv

    venv = VecNormalize(VecMonitor(VBSVecEnv(3, **SHORT)))
    venv.reset()
    episodes = 0
    for _ in range(40):
        obs, rew, dones, infos = venv.step(np.ones((3, 2), np.float32))
        assert np.isfinite(obs).all() and np.isfinite(rew).all()
        episodes += sum("episode" in info for info in infos)
    assert episodes >= 3
    assert venv.get_attr("render_mode") == [None] * 3


def test_ppo_learns_on_vbs_vec_env():
    from stable_baselines3 import PPO

    from vbs_gym.sb3 import VBSVecEnv

    # PPO's defaults collect 2048 steps per environment before the first update (16384 here,
    # minutes on a 2-core machine); a shorter rollout keeps the test fast and exercises the same
    # collect / reset / train path.
    model = PPO("MlpPolicy", VBSVecEnv(8), n_steps=256, batch_size=256, n_epochs=2, seed=0, device="cpu")
    model.learn(4096)
    assert model.num_timesteps >= 4096


def _make_env():
    return VBSHoverEnv(max_episode_steps=20)


def test_sb3_subproc_vec_env():
    from stable_baselines3.common.vec_env import SubprocVecEnv

    venv = SubprocVecEnv([_make_env, _make_env], start_method="fork")
    try:
        venv.seed(0)
        obs = venv.reset()
        assert obs.shape == (2, 14)
        truncated = 0
        for t in range(25):
            obs, rew, dones, infos = venv.step(np.zeros((2, 2), np.float32))
            assert np.isfinite(obs).all() and np.isfinite(rew).all()
            if dones.any():
                assert t == 19 and dones.all()
                truncated += sum(info["TimeLimit.truncated"] for info in infos)
                assert all(info["terminal_observation"].shape == (14,) for info in infos)
        assert truncated == 2
    finally:
        venv.close()


@pytest.mark.parametrize("mode", ["SameStep", "Disabled"])
def test_torchrl_gym_wrapper(mode):
    pytest.importorskip("torchrl")
    from torchrl.envs import GymWrapper
    from torchrl.envs.utils import check_env_specs

    env = GymWrapper(gym.make_vec("VBSHover-v1", num_envs=4, autoreset_mode=mode, max_episode_steps=30))
    assert env.batch_size == (4,)
    check_env_specs(env)
    td = env.rollout(100, break_when_any_done=False)
    assert td.batch_size == (4, 100)
    assert td["next", "observation"].shape == (4, 100, 14)
    assert td["next", "done"].any()  # crossed episode ends (30-step episodes)
    env.close()


def test_the_sb3_adapter_builds_only_what_sb3_reads_unless_asked():
    """By default each step's infos hold SB3's keys only (TimeLimit.truncated; at an episode's
    end terminal_observation and is_success); info_keys adds the environment's keys; the
    trajectories do not depend on it."""
    pytest.importorskip("stable_baselines3")
    from vbs_gym.sb3 import VBSVecEnv

    lean, full, some = (VBSVecEnv(5, info_keys=k, **SHORT) for k in ((), "all", ("depth", "vector_reward")))
    for v in (lean, full, some):
        v.seed(3)
    obs = [v.reset() for v in (lean, full, some)]
    assert lean.reset_infos == [{}] * 5 and set(some.reset_infos[0]) == {"depth", "vector_reward"}
    rng = np.random.default_rng(0)
    ended = 0
    for _ in range(70):
        a = rng.uniform(-1, 1, (5, 2)).astype(np.float32)
        outs = [v.step(a) for v in (lean, full, some)]
        for o, r, d, _ in outs[1:]:
            np.testing.assert_array_equal(o, outs[0][0])
            np.testing.assert_array_equal(r, outs[0][1])
            np.testing.assert_array_equal(d, outs[0][2])
        _, _, dones, infos = outs[0]
        _, _, _, infos_full = outs[1]
        for i in range(5):
            sb3_keys = {"TimeLimit.truncated"} | ({"terminal_observation", "is_success"} if dones[i] else set())
            assert set(infos[i]) == sb3_keys
            assert set(infos_full[i]) == sb3_keys | set(vbs_gym._core.INFO_KEYS)
            assert set(outs[2][3][i]) == sb3_keys | {"depth", "vector_reward"}
            if dones[i]:
                ended += 1
                np.testing.assert_array_equal(infos[i]["terminal_observation"], infos_full[i]["terminal_observation"])
    assert ended >= 5
    with pytest.raises(vbs_gym.OptionError, match="unknown info keys"):
        VBSVecEnv(2, info_keys=("depht",))
    with pytest.raises(vbs_gym.OptionError):
        VBSVecEnv(2, info_keys="some")
