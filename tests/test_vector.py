"""The native VectorEnv against the single env and Gymnasium's SyncVectorEnv: same seeds and
actions give bit-identical results, in each autoreset mode."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv

import vbs_gym
from vbs_gym import VBSBuoyEnv, VBSBuoyVectorEnv, VBSHoverEnv, VBSHoverVectorEnv

from _helpers import SHORT, SHORT_BUOY, action_sequence, assert_same

VEHICLES = {
    "hover": (VBSHoverEnv, VBSHoverVectorEnv, SHORT, 2),
    "buoy": (VBSBuoyEnv, VBSBuoyVectorEnv, SHORT_BUOY, 1),
}


def _sync(single, kw, n, mode):
    return SyncVectorEnv([lambda: single(**kw) for _ in range(n)], autoreset_mode=mode)


def test_make_vec_uses_the_native_vector_env():
    envs = gym.make_vec("VBSHover-v1", num_envs=3)
    assert isinstance(envs.unwrapped, VBSHoverVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.NEXT_STEP
    assert envs.autoreset_mode == AutoresetMode.NEXT_STEP
    assert envs.single_observation_space == gym.spaces.Box(-1, 1, (14,), np.float32)
    assert envs.action_space.shape == (3, 2)
    envs = gym.make_vec("VBSBuoy-v1", num_envs=2, autoreset_mode="SameStep")
    assert isinstance(envs.unwrapped, VBSBuoyVectorEnv)
    assert envs.metadata["autoreset_mode"] == AutoresetMode.SAME_STEP
    assert envs.action_space.shape == (2, 1)


@pytest.mark.parametrize("vehicle", ["hover", "buoy"])
def test_single_equals_vector_n1_and_n(vehicle):
    single_cls, vec_cls, kw, tanks = VEHICLES[vehicle]
    n, steps, seed = 5, 12, 123
    actions = action_sequence(steps, n, tanks, seed=1, bias=0.0)
    # Single envs, one by one.
    singles = []
    for i in range(n):
        env = single_cls(**kw)
        obs, info = env.reset(seed=seed + i)
        traj = [(obs, info)]
        for t in range(steps):
            traj.append(env.step(actions[t, i]))
        singles.append(traj)
    # Native vector env with n = 1, per environment.
    for i in range(n):
        v1 = vec_cls(1, **kw)
        obs, info = v1.reset(seed=seed + i)
        assert_same(obs[0], singles[i][0][0])
        for t in range(steps):
            obs, rew, term, trunc, info = v1.step(actions[t, i : i + 1])
            s_obs, s_rew, s_term, s_trunc, s_info = singles[i][t + 1]
            assert_same(obs[0], s_obs)
            assert_same(float(rew[0]), s_rew)
            assert bool(term[0]) == s_term and bool(trunc[0]) == s_trunc
            for k, val in s_info.items():
                assert_same(info[k][0] if isinstance(val, np.ndarray) else float(info[k][0]), val, k)
    # Native vector env with n, and threads: the same.
    for threads in (1, 2):
        vn = vec_cls(n, threads=threads, **kw)
        obs, _ = vn.reset(seed=seed)
        for i in range(n):
            assert_same(obs[i], singles[i][0][0])
        for t in range(steps):
            obs, rew, term, trunc, info = vn.step(actions[t])
            for i in range(n):
                assert_same(obs[i], singles[i][t + 1][0])
                assert_same(float(rew[i]), singles[i][t + 1][1])


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED])
@pytest.mark.parametrize("vehicle", ["hover", "buoy"])
def test_autoreset_modes_match_sync_vector_env(vehicle, mode):
    single_cls, vec_cls, kw, tanks = VEHICLES[vehicle]
    n, steps = 4, 70
    native = vec_cls(n, autoreset_mode=mode, **kw)
    sync = _sync(single_cls, kw, n, mode)
    assert native.metadata["autoreset_mode"] == sync.metadata["autoreset_mode"] == mode
    actions = action_sequence(steps, n, tanks, seed=7, bias=[0.6, -0.6, 0.3, 0.8])
    assert_same(native.reset(seed=99), sync.reset(seed=99))
    ended = {"terminated": 0, "truncated": 0}
    for t in range(steps):
        out_n = native.step(actions[t])
        out_s = sync.step(actions[t])
        assert_same(out_n, out_s, f"step {t}")
        ended["terminated"] += int(out_n[2].sum())
        ended["truncated"] += int(out_n[3].sum())
        if mode == AutoresetMode.DISABLED:
            done = out_n[2] | out_n[3]
            if done.any():
                assert_same(
                    native.reset(options={"reset_mask": done.copy()}),
                    sync.reset(options={"reset_mask": done.copy()}),
                    f"reset at {t}",
                )
    # Both ways of ending an episode were exercised.
    assert ended["terminated"] > 0 and ended["truncated"] > 0, ended


def test_seeding_conventions():
    kw = dict(SHORT)
    n = 3
    native = VBSHoverVectorEnv(n, **kw)
    sync = _sync(VBSHoverEnv, kw, n, AutoresetMode.NEXT_STEP)
    # int seed: env i gets seed + i
    assert_same(native.reset(seed=5), sync.reset(seed=5))
    # list of seeds (with None: that env continues its stream)
    assert_same(native.reset(seed=[11, None, 13]), sync.reset(seed=[11, None, 13]))
    # no seed: every stream continues
    a = np.zeros((n, 2), np.float32)
    assert_same(native.step(a), sync.step(a))
    assert_same(native.reset(), sync.reset())
    # a single env reset with seed s gives the stream of s
    env = VBSHoverEnv(**kw)
    o1, _ = env.reset(seed=11)
    o2, _ = native.reset(seed=[11, 12, 13])
    assert_same(o1, o2[0])


def test_first_reset_without_seed_draws_entropy():
    a = VBSHoverEnv().reset()[0]
    b = VBSHoverEnv().reset()[0]
    assert not np.array_equal(a, b)  # sensor biases drawn from different streams
    o, _ = VBSHoverVectorEnv(2).reset()
    assert not np.array_equal(o[0], o[1])
    # a seeded np_random gives a reproducible first draw: reset(seed) then reset() continues
    e1, e2 = VBSHoverEnv(), VBSHoverEnv()
    e1.reset(seed=3)
    e2.reset(seed=3)
    assert_same(e1.reset(), e2.reset())


def test_observations_never_share_memory():
    env = VBSHoverEnv()
    o0, _ = env.reset(seed=0)
    o1 = env.step(np.ones(2, np.float32))[0]
    assert not np.shares_memory(o0, o1)
    v = VBSHoverVectorEnv(3)
    p0, _ = v.reset(seed=0)
    p1 = v.step(np.ones((3, 2), np.float32))[0]
    p2 = v.step(np.ones((3, 2), np.float32))[0]
    assert not np.shares_memory(p0, p1) and not np.shares_memory(p1, p2)
    assert p1.dtype == np.float32 and p1.flags.writeable


def test_info_keys_and_masks():
    v = VBSHoverVectorEnv(3, **SHORT)
    _, info = v.reset(seed=0)
    _, _, _, _, info = v.step(np.zeros((3, 2), np.float32))
    for k in ("depth", "heave_velocity", "pitch", "pitch_rate", "step_energy", "depth_error"):
        assert info[k].shape == (3,) and info[k].dtype == np.float64
        assert info[f"_{k}"].dtype == np.bool_ and info[f"_{k}"].all()
    assert info["ballast"].shape == (3, 2) and info["pump_flow"].shape == (3, 2)


def test_make_and_make_vec_agree_on_truncation():
    steps = 30
    env = gym.make("VBSHover-v1", max_episode_steps=steps)
    venv = gym.make_vec("VBSHover-v1", num_envs=1, max_episode_steps=steps, autoreset_mode="Disabled")
    env.reset(seed=1)
    venv.reset(seed=1)
    for t in range(steps):
        _, r, term, trunc, _ = env.step(np.zeros(2, np.float32))
        _, rv, termv, truncv, _ = venv.step(np.zeros((1, 2), np.float32))
        assert r == rv[0] and term == termv[0] and trunc == truncv[0]
    assert trunc and truncv[0]


def test_registered_horizons_match_the_core():
    for env_id, kw in [("VBSHover-v1", {}), ("VBSBuoy-v1", {}), ("VBSBuoySea-v1", {})]:
        spec = gym.spec(env_id)
        env = gym.make(env_id, **kw)
        # Registered without a TimeLimit: the env truncates itself from its parameters.
        assert spec.max_episode_steps is None, env_id
        assert env.unwrapped.max_episode_steps == {"VBSBuoy-v1": 300}.get(env_id, 1200), env_id
        assert spec.vector_entry_point is not None
    assert gym.make("VBSBuoySea-v1").unwrapped.config.base == "buoy_sea"
    # The core itself truncates at the horizon (no TimeLimit involved).
    env = VBSBuoyEnv(max_episode_steps=5)
    env.reset(seed=0)
    flags = [env.step(np.zeros(1, np.float32))[3] for _ in range(5)]
    assert flags == [False] * 4 + [True]
    assert vbs_gym.VBSBuoyVectorEnv(2).max_episode_steps == 300


@pytest.mark.parametrize("env_id", ["VBSHover-v1", "VBSBuoy-v1", "VBSBuoySea-v1"])
def test_time_limit_and_core_truncate_on_the_same_step(env_id):
    """A TimeLimit at the core's own horizon (gym.make(..., max_episode_steps=horizon)) and the
    core truncate on the same step (the ids are registered without a TimeLimit)."""
    horizon = gym.make(env_id).unwrapped.max_episode_steps
    wrapped = gym.make(env_id, sensor_noise=False, max_episode_steps=horizon)
    bare = wrapped.unwrapped  # the core alone, no TimeLimit
    other = gym.make(env_id, sensor_noise=False).unwrapped
    tanks = wrapped.action_space.shape[0]
    wrapped.reset(seed=0)
    other.reset(seed=0)
    a = np.full(tanks, -1.0, np.float32)  # stay at the surface: no termination
    for t in range(1, horizon + 1):
        _, _, term, trunc, _ = wrapped.step(a)
        _, _, term_b, trunc_b, _ = other.step(a)
        assert not term and not term_b
        assert trunc == trunc_b == (t == horizon), (t, trunc, trunc_b)
    assert bare.max_episode_steps == horizon


def test_next_step_autoreset_ignores_the_actions_of_the_environments_it_resets():
    # As in SyncVectorEnv, whose sub-environment never sees the action of the step that resets
    # it: a NaN there is not an error, given as an array or as a list; elsewhere it is.
    n = 4
    native, sync = VBSHoverVectorEnv(n, **SHORT), _sync(VBSHoverEnv, SHORT, n, AutoresetMode.NEXT_STEP)
    assert_same(native.reset(seed=5), sync.reset(seed=5))
    actions = action_sequence(80, n, 2, seed=3, bias=[0.9, -0.9, 0.9, 0.2])
    resets = 0
    for t in range(80):
        a = actions[t].copy()
        ending = native._autoreset.copy()
        a[ending] = np.nan
        resets += int(ending.sum())
        out = native.step(a.tolist() if t % 2 else a)
        assert_same(out, sync.step(actions[t]), f"step {t}")
    assert resets > 0
    bad = actions[0].copy()
    bad[~native._autoreset] = np.nan
    with pytest.raises(vbs_gym.ActionError):
        native.step(bad)


def test_core_step_autoreset_equals_step_then_reset_and_checks_its_mask():
    n = 6
    fused, twin = vbs_gym._core.BatchEnv(num_envs=n, seed=3), vbs_gym._core.BatchEnv(num_envs=n, seed=3)
    fused.reset()
    twin.reset()
    reset = np.array([True, False, False, True, True, False])
    actions = action_sequence(1, n, 2, seed=2)[0]
    obs, reward, term, trunc, info, faults = fused.step_autoreset(actions, reset)
    t_obs, t_reward, t_term, t_trunc, t_info = twin.step(actions, ~reset)
    r_obs, r_info = twin.reset(reset)
    t_obs[reset] = r_obs[reset]
    for k in t_info:
        t_info[k][reset] = r_info[k][reset]
    t_reward[reset], t_term[reset], t_trunc[reset] = 0.0, False, False
    assert_same((obs, reward, term, trunc, info, faults), (t_obs, t_reward, t_term, t_trunc, t_info, twin.faults()))
    assert_same(fused.observations(), twin.observations())
    before = fused.snapshot()
    for mask, exc in [
        (reset[:5], vbs_gym.ShapeError),
        (reset.astype(np.int64), vbs_gym.DTypeError),
        ([1, 0, 0, 1, 1, 0], vbs_gym.DTypeError),
    ]:
        with pytest.raises(exc):
            fused.step_autoreset(actions, mask)
    assert fused.snapshot() == before


def test_core_step_autoreset_writes_into_given_arrays_and_checks_them():
    n = 5
    core, twin = vbs_gym._core.BatchEnv(num_envs=n, seed=4), vbs_gym._core.BatchEnv(num_envs=n, seed=4)
    core.reset()
    twin.reset()
    reset = np.zeros(n, np.bool_)
    actions = action_sequence(3, n, 2, seed=5)
    first = core.step_autoreset(actions[0], reset)
    twin.step_autoreset(actions[0], reset)
    out = first[:5]
    again = core.step_autoreset(actions[1], reset, out)
    # The same arrays, overwritten in place with what fresh ones would hold.
    assert all(a is b for a, b in zip(again[:4], out[:4]))
    assert all(again[4][k] is out[4][k] for k in out[4])
    assert_same(again, twin.step_autoreset(actions[1], reset))
    before = core.snapshot()

    def refused(bad, exc):
        with pytest.raises(exc):
            core.step_autoreset(actions[2], reset, bad)
        assert core.snapshot() == before

    obs, reward, term, trunc, info = out
    refused((obs.astype(np.float64), reward, term, trunc, info), vbs_gym.DTypeError)
    refused((obs[:4], reward, term, trunc, info), vbs_gym.ShapeError)
    refused((np.asfortranarray(np.zeros((n, obs.shape[1]), np.float32)[:, ::1]).T.copy().T, reward, term, trunc, info), vbs_gym.ShapeError)
    refused((obs, reward, term, trunc, {k: v for k, v in info.items() if k != "depth"}), vbs_gym.ShapeError)
    refused((obs, reward, term), vbs_gym.ShapeError)
    refused([obs, reward, term, trunc, info], vbs_gym.DTypeError)
    # The same array twice, or a read-only one: refused before anything changes.
    refused((obs, reward, term, trunc, {**info, "pitch": info["depth"]}), vbs_gym.OptionError)
    frozen = reward.copy()
    frozen.flags.writeable = False
    refused((obs, frozen, term, trunc, info), vbs_gym.OptionError)
