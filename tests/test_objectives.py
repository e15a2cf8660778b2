"""The benchmark's objectives and the reward built from them (docs/model.md section 12): the
vector return of every episode is minus its objective metrics over their scales, the scalar
reward is the weighted vector, termination is charged in every objective, and
preference-conditioned episodes draw, take and show their weights."""

from __future__ import annotations

import warnings

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym.evaluation import run_policy, scenario_kwargs
from vbs_gym.evaluation.policies import policy_factory


def _flood(obs):
    """Floods both tanks: sinks to the seabed (terminates)."""
    return np.ones((len(obs), 2))


def _wander(obs):
    """Pumps by the sign of the depth error with a lag: arrives, overshoots, leaves the band."""
    return np.clip(-np.sign(obs[:, 0:1]) * 0.6 - 0.5 * obs[:, 2:3], -1, 1).repeat(2, axis=1)


@pytest.mark.parametrize(
    ("policy", "scenario"),
    [
        ("lqr", "nominal"),
        ("pid", "targets_10_60"),
        ("lqg_tuned", "payload_release"),
        ("lqr", "randomized"),
        (_flood, "nominal"),
        (_wander, "targets_10_60"),
    ],
)
def test_the_vector_return_is_minus_the_objective_metrics_over_their_scales(policy, scenario):
    _, factory = policy_factory(policy)
    kw = scenario_kwargs(scenario, None)
    per_ep, tr = run_policy(factory, kw, episodes=6, seed=40, max_episode_steps=500)
    scales = gym.make("VBSHover-v1").unwrapped.config.objectives["scales"]
    metrics = np.stack([per_ep[m] for m in vbs_gym.OBJECTIVES], axis=1)
    expected = -metrics / np.asarray(scales)
    np.testing.assert_allclose(per_ep["vector_return"], expected, rtol=1e-12, atol=1e-9)
    # Each objective is a cost, and the scalar return is the weighted vector (weights 1).
    assert np.all(metrics >= 0)
    np.testing.assert_allclose(per_ep["mean_return"], per_ep["vector_return"].sum(axis=1), rtol=1e-12)
    if policy is _flood:
        # Terminated: each objective carries its termination cost, (horizon + 1) x its bound.
        assert tr.terminated.all()
        o = gym.make("VBSHover-v1", params={"episode": {"max_time": 500.0}}).unwrapped.config.objectives
        assert np.all(metrics >= np.asarray(o["termination_costs"]))
        np.testing.assert_allclose(o["termination_costs"], 501 * np.asarray(o["bounds"]))


def test_the_objectives_split_at_the_first_arrival():
    env = gym.make("VBSHover-v1", target_depth=5.0, sensor_noise=False)
    env.reset(seed=0)
    arrived_at = None
    costs = np.zeros(3)
    for k in range(300):
        obs, r, term, trunc, info = env.step(np.array([0.4, 0.4]) if arrived_at is None else np.array([0.0, 0.0]))
        costs -= info["vector_reward"] * np.array([1.0, 1.0, 500.0])
        if arrived_at is None and info["arrived"]:
            arrived_at = k
            assert abs(info["depth_error"]) <= 1.0
            assert info["vector_reward"][0] == 0.0
        if arrived_at is None:
            assert info["vector_reward"][0] == -1.0 and info["vector_reward"][1] == 0.0
        else:
            assert info["arrived"] == 1.0 and info["vector_reward"][0] == 0.0
            e = min(abs(info["depth_error"]), 1.0)
            assert info["vector_reward"][1] == pytest.approx(-e * e, rel=1e-12)
    assert arrived_at is not None
    assert costs[0] == arrived_at  # seconds before the first arrival


def test_reward_weights_scale_the_vector_and_refuse_the_v0_keys():
    env = gym.make("VBSHover-v1", reward_weights={"hover_error": 3.0, "energy": 0.5})
    env.reset(seed=2)
    for _ in range(50):
        _, r, _, _, info = env.step(np.array([0.5, 0.5]))
        w = info["reward_weights"]
        assert list(w) == [1.0, 3.0, 0.5]
        v = info["vector_reward"]
        assert r == (w[0] * v[0] + w[1] * v[1]) + w[2] * v[2]
    with pytest.raises(vbs_gym.ParameterError, match="arrival_time, hover_error and energy"):
        gym.make("VBSHover-v1", reward_weights={"depth": 1.0})
    with pytest.raises(vbs_gym.ParameterError, match="reward.weights"):
        gym.make("VBSHover-v1", reward_weights={"energy": 0.0, "arrival_time": 0.0, "hover_error": 0.0})


def test_preference_conditioned_episodes_draw_show_and_take_their_weights():
    env = gym.make("VBSHover-v1", preference="simplex")
    assert env.observation_space.shape == (17,)
    drawn = []
    for seed in range(20):
        obs, info = env.reset(seed=seed)
        w = info["reward_weights"]
        assert w.sum() == pytest.approx(3.0) and np.all(w >= 0)
        np.testing.assert_array_equal(obs[14:], (w / 3.0).astype(np.float32))
        drawn.append(w)
    assert len({tuple(w) for w in drawn}) == 20
    # The same seed draws the same weights; given ones replace the draw and nothing else.
    a, _ = env.reset(seed=3, options={"weights": [0.0, 1.0, 1.0]})
    obs_a, r_a, *_ , step_a = env.step(np.array([0.3, 0.3]))
    b, info_b = env.reset(seed=3)
    obs_b, r_b, *_, step_b = env.step(np.array([0.3, 0.3]))
    np.testing.assert_array_equal(a[:14], b[:14])
    np.testing.assert_array_equal(obs_a[:14], obs_b[:14])
    np.testing.assert_array_equal(step_a["vector_reward"], step_b["vector_reward"])
    np.testing.assert_array_equal(obs_a[14:], np.array([0.0, 0.5, 0.5], np.float32))
    assert r_a == step_a["vector_reward"][1] + step_a["vector_reward"][2]


def test_weights_options_are_checked_before_anything_changes():
    env = gym.make("VBSHover-v1", preference="simplex")
    env.reset(seed=0)
    obs, *_ = env.step(np.array([0.2, 0.2]))
    for bad, error in (
        ([1.0, 2.0], vbs_gym.ShapeError),
        ([1.0, -1.0, 0.0], vbs_gym.OptionError),
        ([0.0, 0.0, 0.0], vbs_gym.OptionError),
        ([1.0, np.nan, 0.0], vbs_gym.OptionError),
        ("abc", vbs_gym.DTypeError),
    ):
        with pytest.raises(error):
            env.reset(options={"weights": bad})
    # Still the same episode: the next step follows the last one.
    assert env.unwrapped._core.times()[0] == 1.0
    fixed = gym.make("VBSHover-v1")
    with pytest.raises(vbs_gym.OptionError, match="preference='simplex'"):
        fixed.reset(options={"weights": [1.0, 1.0, 1.0]})
    vec = gym.make_vec("VBSHover-v1", num_envs=3, preference="simplex")
    obs, info = vec.reset(seed=0, options={"weights": [[1, 0, 0], [0, 1, 0], [0, 0, 1]]})
    np.testing.assert_array_equal(obs[:, 14:], np.eye(3, dtype=np.float32))
    with pytest.raises(vbs_gym.ShapeError):
        vec.reset(options={"weights": np.ones((2, 3))})


def test_the_mo_env_returns_the_vector_and_matches_the_scalar_env_bit_for_bit():
    mo = gym.make("mo-vbs-hover-v1")
    sc = gym.make("VBSHover-v1")
    space = mo.unwrapped.reward_space
    assert space.shape == (3,) and mo.unwrapped.reward_dim == 3
    rng = np.random.default_rng(0)
    o1, i1 = mo.reset(seed=5)
    o2, i2 = sc.reset(seed=5)
    np.testing.assert_array_equal(o1, o2)
    for _ in range(300):
        a = rng.uniform(-1, 1, 2)
        o1, v, t1, u1, i1 = mo.step(a)
        o2, r, t2, u2, i2 = sc.step(a)
        assert v.shape == (3,) and v.dtype == np.float64 and space.contains(v)
        np.testing.assert_array_equal(o1, o2)
        assert (t1, u1) == (t2, u2)
        assert set(i1) == set(i2) and all(np.array_equal(i1[k], i2[k]) for k in i1)
        assert r == pytest.approx(float(np.dot(v, np.ones(3))), rel=1e-12, abs=1e-12)
    vec = gym.make_vec("mo-vbs-hover-v1", num_envs=4)
    vec.reset(seed=0)
    _, rewards, *_ = vec.step(np.zeros((4, 2), np.float32))
    assert rewards.shape == (4, 3) and vec.reward_space.shape == (4, 3)


def test_v0_ids_build_v1_with_a_deprecation_warning():
    with warnings.catch_warnings(record=True) as caught:
        warnings.simplefilter("always")
        env = gym.make("VBSHover-v0")
        vec = gym.make_vec("VBSBuoySea-v0", num_envs=2)
    assert any(issubclass(w.category, DeprecationWarning) and "VBSHover-v1" in str(w.message) for w in caught)
    assert isinstance(env.unwrapped, vbs_gym.VBSHoverEnv)
    assert vec.config.base == "buoy_sea"


def test_the_residual_mode_with_a_zero_action_is_the_tuned_lqg():
    """The LQG runs beside the step: a zero residual follows the tuned LQG baseline's trajectory
    (which applies its commands through the float32 action space: they differ by that rounding,
    some 1e-8 m)."""
    from vbs_gym.baselines import LQG, PAPER_R

    for kw in ({}, {"target_depth": (10.0, 60.0)}, {"params": {"randomization": {"enabled": True}}}):
        base = gym.make_vec("VBSHover-v1", num_envs=4, **kw)
        res = gym.make_vec("VBSHover-v1", num_envs=4, action_mode="residual", **kw)
        lqg = LQG(base, r=[x * 300.0 for x in PAPER_R])
        ob, _ = base.reset(seed=11)
        orr, _ = res.reset(seed=11)
        lqg.reset()
        worst = 0.0
        for _ in range(600):
            ob, _, _, _, ib = base.step(lqg(ob))
            orr, _, _, _, ir = res.step(np.zeros((4, 2)))
            worst = max(worst, float(np.abs(ib["depth"] - ir["depth"]).max()))
        assert worst < 1e-6, kw
        assert np.abs(ib["depth_error"]).max() < 3.0  # and it is near the target
    # A residual moves the pumps: full flooding on top of the LQG sinks faster.
    res.reset(seed=0)
    for _ in range(30):
        _, _, _, _, info = res.step(np.ones((4, 2)))
    assert np.all(info["ballast"] > 0.5)


def test_the_estimate_observation_is_the_lqg_information_state():
    env = gym.make("VBSHover-v1", obs_estimate=True, action_mode="residual", target_depth=20.0)
    names = env.unwrapped.config.obs_names
    assert env.observation_space.shape == (20,) and names[14:] == (
        "estimate_heave_velocity", "estimate_pitch_rate", "estimate_pitch", "estimate_depth_error",
        "estimate_ballast1", "estimate_ballast2")
    obs, _ = env.reset(seed=4)
    # At the reset the estimate is the measurement: the depth error on its fine scale (1 m), clipped.
    assert obs[17] == -1.0
    errors = []
    for _ in range(600):  # the LQG (a zero residual) dives and holds 20 m
        obs, _, term, trunc, info = env.step(np.zeros(2))
        errors.append((obs[17], info["depth_error"]))
    # In the hover the filtered depth error follows the true one within the sensor's noise.
    est, true = np.array(errors[-200:]).T
    assert np.all(np.abs(true) < 1.0) and np.abs(est - true).max() < 0.05
    # Refused where there is no LQG, and an explicit estimator is checked.
    with pytest.raises(vbs_gym.ParameterError, match="buoy"):
        gym.make("VBSBuoy-v1", obs_estimate=True)
    with pytest.raises(vbs_gym.ParameterError, match="buoy"):
        gym.make("VBSBuoy-v1", action_mode="residual")
    bad = env.unwrapped.params
    bad["estimator"]["gain"][0][0] = float("inf")
    with pytest.raises(vbs_gym.ParameterError):
        gym.make("VBSHover-v1", params=bad)


@pytest.mark.parametrize("mode", ["next_step", "same_step", "disabled"])
def test_the_observation_history_stacks_the_last_rows_in_every_autoreset_mode(mode):
    k = 3
    single = gym.make("VBSHover-v1", obs_history=k, params={"episode": {"max_time": 5.0}})
    plain = gym.make("VBSHover-v1", params={"episode": {"max_time": 5.0}})
    assert single.observation_space.shape == (14 * k,)
    assert single.unwrapped.config.obs_names[:2] == ("depth_error@-2", "depth@-2")
    o, _ = single.reset(seed=1)
    p, _ = plain.reset(seed=1)
    rows = [p] * k  # an episode's first row pads the history
    np.testing.assert_array_equal(o, np.concatenate(rows))
    for _ in range(4):
        o, *_ = single.step(np.array([0.5, -0.2]))
        p, *_ = plain.step(np.array([0.5, -0.2]))
        rows = rows[1:] + [p]
        np.testing.assert_array_equal(o, np.concatenate(rows))
    # The vector env gives each environment the single env's stacked rows, across autoresets.
    n = 3
    vec = gym.make_vec("VBSHover-v1", num_envs=n, obs_history=k, autoreset_mode=mode,
                       params={"episode": {"max_time": 5.0}})
    singles = [gym.make("VBSHover-v1", obs_history=k, params={"episode": {"max_time": 5.0}}) for _ in range(n)]
    ov, _ = vec.reset(seed=7)
    os_ = [e.reset(seed=7 + i)[0] for i, e in enumerate(singles)]
    np.testing.assert_array_equal(ov, np.stack(os_))
    final = [None] * n
    for step in range(5):  # the episodes end at step 5
        a = np.full((n, 2), 0.3)
        ov, _, term, trunc, info = vec.step(a)
        for i, e in enumerate(singles):
            os_[i], _, t, u, _ = e.step(a[i])
            if (t or u) and mode == "same_step":
                final[i], (os_[i], _) = os_[i], e.reset()
        np.testing.assert_array_equal(ov, np.stack(os_), err_msg=f"step {step}")
    if mode == "same_step":
        # The final observation is the ended episode's stacked rows; the returned one a new history.
        for i in range(n):
            np.testing.assert_array_equal(info["final_obs"][i], final[i])
    if mode == "next_step":
        ov, *_ = vec.step(np.zeros((n, 2)))
        np.testing.assert_array_equal(ov, np.stack([e.reset()[0] for e in singles]))
    if mode == "disabled":
        ov, _ = vec.reset(options={"reset_mask": np.array([True, False, False])})
        first, _ = singles[0].reset()
        np.testing.assert_array_equal(ov[0], first)
        np.testing.assert_array_equal(ov[1], os_[1])
    with pytest.raises(vbs_gym.OptionError):
        gym.make("VBSHover-v1", obs_history=0)


def test_depth_energy_preferences_draw_on_their_line():
    env = gym.make("VBSHover-v1", preference="depth_energy")
    a = []
    for seed in range(200):
        obs, info = env.reset(seed=seed)
        w = info["reward_weights"]
        assert w[0] == w[1] and w.sum() == pytest.approx(3.0)
        np.testing.assert_array_equal(obs[14:], (w / w.sum()).astype(np.float32))
        a.append(w[0] / 1.5)
    # a uniform in [1/3, 1], centred on the default weights (a = 2/3): half the draws below.
    assert 1 / 3 <= min(a) < 0.38 and max(a) > 0.95 and abs(np.mean(np.array(a) < 2 / 3) - 0.5) < 0.1
    from vbs_gym.evaluation.front import weight_grid

    grid = weight_grid(3, "depth_energy")
    assert len(grid) == 7 and (1.0, 1.0, 1.0) in [tuple(round(x, 12) for x in w) for w in grid]


def test_evaluate_scores_every_return_at_the_given_weights():
    w = [0.5, 2.0, 1.0]
    r = vbs_gym.evaluate(["pid"], ["nominal"], episodes=3, max_episode_steps=300, weights=w)
    (row,) = r.rows
    expected = -(0.5 * row["arrival_time_s"] / 1.0 + 2.0 * row["hover_error_m2s"] / 1.0 + row["energy_j"] / 500.0)
    assert row["mean_return"] == pytest.approx(expected, rel=1e-9) and r.settings["weights"] == w
    with pytest.raises(vbs_gym.OptionError):
        vbs_gym.evaluate(["pid"], ["nominal"], episodes=1, max_episode_steps=5, weights=[1.0, 1.0])
