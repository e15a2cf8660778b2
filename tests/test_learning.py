"""What makes VBSHover learnable as shipped (docs/model.md section 12): the termination cost in
the reward and its info term, the learning entries of the observation, the set-point action
modes, the pitch limit, and the evaluation of a policy that needs its own action mode."""

from __future__ import annotations

import json
import math
import os
import subprocess
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym import _core
from vbs_gym.baselines import LQR

ROOT = Path(__file__).resolve().parents[1]
AGENTS = ROOT / "agents"
VBS_GYM = [sys.executable, "-m", "vbs_gym"]


def _discounted(rewards, gamma):
    g = 0.0
    for r in reversed(rewards):
        g = r + gamma * g
    return g


def _lqr_episode(crash_after: int | None, seed: int = 3):
    """The paper's LQR on the default env; from step `crash_after` on, full flooding instead."""
    env = gym.make("VBSHover-v1")
    pol = LQR(env)
    obs, _ = env.reset(seed=seed)
    pol.reset()
    rewards, terminated, terms = [], False, []
    while True:
        a = pol(obs)
        if crash_after is not None and len(rewards) >= crash_after:
            a = np.ones(2, np.float32)
        obs, r, terminated, truncated, info = env.step(a)
        rewards.append(r)
        terms.append(info["reward_termination"])
        if terminated or truncated:
            return rewards, terminated, terms


def test_lqr_then_crash_is_worse_than_the_lqr_for_every_gamma():
    """The motivating case: with the first design, "LQR until 400 s, then sink" was worth more
    than the LQR at gamma 0.99. Now the crash costs more, undiscounted and at 0.99 and 0.999."""
    lqr, lqr_term, lqr_terms = _lqr_episode(None)
    crash, crash_term, crash_terms = _lqr_episode(400)
    assert not lqr_term and crash_term
    assert max(lqr_terms) == 0.0
    o = _core.objective_params(None, "auv")
    cost = sum(c / s for c, s in zip(o["termination_costs"], o["scales"]))  # at the default weights, all 1
    assert crash_terms[-1] == pytest.approx(cost, rel=1e-15) and sum(crash_terms) == crash_terms[-1]
    assert o["termination_costs"] == pytest.approx([1201 * b for b in o["bounds"]])
    for gamma in (0.99, 0.995, 0.999, 1.0):
        assert _discounted(crash, gamma) < _discounted(lqr, gamma), gamma


def test_the_termination_cost_follows_the_episode_length_and_can_be_set():
    short = vbs_gym.VBSHoverEnv(max_episode_steps=600)
    assert short.config.params["episode"]["max_time"] == 600.0
    o = _core.objective_params(json.dumps(short.config.params), "auv")
    assert o["termination_costs"] == pytest.approx([601 * b for b in o["bounds"]])
    env = gym.make("VBSHover-v1", params={"reward": {"termination_cost": [50.0, 60.0, 7000.0]}}, sensor_noise=False)
    env.reset(seed=0)
    for _ in range(400):
        _, r, term, trunc, info = env.step(np.ones(2, np.float32))
        if term:
            break
    # Each objective charged its own cost (over its scale, 1 s, 1 m^2 s, 500 J), on top of the step's.
    assert term and info["reward_termination"] == pytest.approx(50.0 + 60.0 + 7000.0 / 500.0)
    assert r == pytest.approx(info["vector_reward"].sum())
    assert info["vector_reward"][2] <= -14.0 and info["vector_reward"][0] <= -50.0
    with pytest.raises(vbs_gym.ParameterError, match="reward.termination_cost"):
        gym.make("VBSHover-v1", params={"reward": {"termination_cost": [0.0, -1.0, 0.0]}})


def test_the_pitch_limit_ends_the_episode_like_a_crash():
    env = gym.make("VBSHover-v1", sensor_noise=False)
    env.reset(seed=0)
    for _ in range(600):
        _, r, term, trunc, info = env.step(np.array([1.0, -1.0], np.float32))
        if term:
            break
    assert term and abs(info["pitch"]) >= math.radians(30) and info["depth"] < 100
    assert info["reward_termination"] > 2900.0
    with pytest.raises(vbs_gym.ParameterError, match="episode.pitch_limit"):
        gym.make("VBSHover-v1", params={"episode": {"pitch_limit": 0.0}})


def test_the_classical_baselines_never_terminate_in_the_nominal_and_disturbed_scenarios():
    """The pitch limit (30 deg) and the crush depth are far from what the baselines do: their
    largest pitch over the suite is about 5 deg (the MPC's 17 deg, docs/baselines.md)."""
    from vbs_gym.evaluation.policies import policy_factory
    from vbs_gym.evaluation.scenarios import scenario_kwargs

    for scenario in ("nominal", "payload_release", "internal_wave", "targets_10_60"):
        envs = gym.make_vec("VBSHover-v1", num_envs=4, **scenario_kwargs(scenario))
        for spec in ("lqr", "pid", "lqg_tuned"):
            _, make = policy_factory(spec)
            pol = make(envs)
            obs, _ = envs.reset(seed=5)
            pol.reset(np.ones(4, bool))
            worst = 0.0
            for _ in range(envs.max_episode_steps):
                obs, _, term, _, info = envs.step(pol.act(obs).astype(np.float32))
                assert not term.any(), (scenario, spec)
                worst = max(worst, float(np.abs(info["pitch"]).max()))
            assert worst < math.radians(10), (scenario, spec, math.degrees(worst))


def test_the_observation_layout_keeps_the_measured_prefix_and_adds_the_learning_entries():
    names = list(_core.AUV_OBS_NAMES)
    assert names[:9] == [
        "depth_error", "depth", "heave_velocity", "pitch", "pitch_rate",
        "ballast1", "ballast2", "pump_flow1", "pump_flow2",
    ]
    assert names[9:] == [
        "depth_error_fine", "heave_velocity_fine", "last_command1", "last_command2", "depth_error_integral",
    ]
    assert list(_core.BUOY_OBS_NAMES)[5:] == [
        "depth_error_fine", "heave_velocity_fine", "last_command1", "depth_error_integral",
    ]
    scales = _core.observation_scales()
    assert scales["depth_error_fine"] == 1.0 and scales["heave_velocity_fine"] == 0.05
    assert scales["depth_error_integral"] == 100.0


def test_the_learning_entries_by_hand_in_state_mode():
    """In state mode the entries come from the true state: check them against the info."""
    env = gym.make("VBSHover-v1", obs_mode="state", target_depth=2.0)
    obs, _ = env.reset(seed=1)
    idx = {n: i for i, n in enumerate(_core.AUV_OBS_NAMES)}
    integral = 0.0
    for k in range(60):
        a = np.array([0.8, 0.6] if k < 20 else [-0.2, -0.1], np.float32)
        obs, _, _, _, info = env.step(a)
        e = info["depth_error"]
        if abs(e) < 3.0:
            integral = float(np.clip(integral + e, -100, 100))
        assert obs[idx["depth_error_fine"]] == np.float32(math.tanh(e / 1.0))
        assert obs[idx["heave_velocity_fine"]] == np.float32(math.tanh(info["heave_velocity"] / 0.05))
        assert obs[idx["last_command1"]] == a[0] and obs[idx["last_command2"]] == a[1]
        assert obs[idx["depth_error_integral"]] == pytest.approx(integral / 100.0, abs=1e-6)
    assert integral != 0.0


@pytest.mark.parametrize("mode", ["ballast", "heave_trim"])
def test_set_point_modes_track_through_gym_make(mode):
    env = gym.make("VBSHover-v1", action_mode=mode, sensor_noise=False, target_depth=0.0)
    env.reset(seed=0)
    a = np.array([0.4, 0.4] if mode == "ballast" else [0.4, 0.0], np.float32)
    for _ in range(40):
        _, _, term, _, info = env.step(a)
    assert not term
    np.testing.assert_allclose(info["ballast"], [1.0, 1.0], atol=0.03 + 1e-9)


def test_the_setpoint_exponent_cubes_the_set_points():
    """setpoint_exponent=3: heave and trim set-points sign(a)|a|^3, summed per tank."""
    env = gym.make("VBSHover-v1", action_mode="heave_trim", setpoint_exponent=3, sensor_noise=False, target_depth=0.0)
    env.reset(seed=0)
    a = np.array([0.9, -0.5], np.float32)
    for _ in range(60):
        obs, _, term, _, info = env.step(a)
    assert not term
    h, t = float(a[0]) ** 3, -(0.5**3)
    np.testing.assert_allclose(info["ballast"], [2.5 * (h + t), 2.5 * (h - t)], atol=0.03 + 1e-9)
    idx = {n: i for i, n in enumerate(_core.AUV_OBS_NAMES)}
    # The observation's last command is the action as given, not the shaped set-point.
    assert obs[idx["last_command1"]] == a[0] and obs[idx["last_command2"]] == a[1]
    # The vector env takes the same keyword and gives the same bits.
    venv = gym.make_vec("VBSHover-v1", num_envs=2, action_mode="heave_trim",
                        setpoint_exponent=3, sensor_noise=False, target_depth=0.0)
    venv.reset(seed=0)
    for _ in range(60):
        vobs, *_, vinfo = venv.step(np.stack([a, a]))
    np.testing.assert_array_equal(vobs[0], obs)


@pytest.mark.parametrize("kwargs,match", [
    ({"action_mode": "heave_trim", "setpoint_exponent": 0}, r"action\.setpoint_exponent.*\[1, 5\]"),
    ({"action_mode": "ballast", "setpoint_exponent": 6}, r"\[1, 5\]"),
    ({"action_mode": "heave_trim", "setpoint_exponent": 3.0}, "must be an integer"),
    ({"action_mode": "heave_trim", "setpoint_exponent": True}, "must be an integer"),
    ({"setpoint_exponent": 3}, "flow"),
])
def test_setpoint_exponent_errors_are_clear(kwargs, match):
    with pytest.raises(vbs_gym.ParameterError, match=match):
        gym.make("VBSHover-v1", **kwargs)


def test_the_command_weight_smooths_the_observed_command_in_both_env_kinds():
    """params action.command_weight w: the command in effect c = c + w (a - c), observed."""
    params = {"action": {"command_weight": 0.5}}
    env = gym.make("VBSHover-v1", action_mode="heave_trim", setpoint_exponent=3, sensor_noise=False, params=params)
    venv = gym.make_vec("VBSHover-v1", num_envs=3, action_mode="heave_trim", setpoint_exponent=3,
                        sensor_noise=False, params=params)
    env.reset(seed=0)
    venv.reset(seed=0)
    idx = [_core.AUV_OBS_NAMES.index("last_command1"), _core.AUV_OBS_NAMES.index("last_command2")]
    c = np.zeros(2)
    for a in ([0.8, -0.4], [0.8, -0.4], [2.0, 0.0]):
        obs, *_ = env.step(np.array(a, np.float32))
        vobs, *_ = venv.step(np.tile(np.array(a, np.float32), (3, 1)))
        c = c + 0.5 * (np.clip(np.array(a, np.float32).astype(np.float64), -1, 1) - c)
        np.testing.assert_array_equal(obs[idx], c.astype(np.float32))
        np.testing.assert_array_equal(vobs[0], obs)
    np.testing.assert_allclose(obs[idx], [0.8, -0.15], rtol=1e-6)  # 0.4, 0.6, 0.8 and -0.2, -0.3, -0.15


@pytest.mark.parametrize("weight", [0.0, 1.5, float("nan"), "0.3"])
def test_command_weight_errors_are_clear(weight):
    with pytest.raises(vbs_gym.ParameterError, match=r"action\.command_weight"):
        gym.make("VBSHover-v1", params={"action": {"command_weight": weight}})


def test_action_mode_errors_are_clear_and_the_baselines_refuse_set_points():
    with pytest.raises(vbs_gym.ParameterError, match="did you mean 'ballast'"):
        gym.make("VBSHover-v1", action_mode="balast")
    with pytest.raises(vbs_gym.ParameterError, match="two tanks"):
        gym.make("VBSBuoy-v1", action_mode="heave_trim")
    buoy = gym.make("VBSBuoy-v1", action_mode="ballast")
    assert buoy.action_space.shape == (1,)
    with pytest.raises(vbs_gym.OptionError, match="action_mode='flow'"):
        LQR(action_mode="ballast")


def test_the_evaluation_builds_a_policy_its_own_action_mode(tmp_path):
    """A model saved by the trainer carries its action mode; `evaluate` builds that policy's
    environments with it, beside a baseline on flow commands."""
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from vbs_gym.evaluation.policies import policy_factory
    from vbs_gym.sb3 import VBSVecEnv
    from vbs_gym.tools.train import save_model

    kw = {"action_mode": "heave_trim", "setpoint_exponent": 3}
    model = PPO("MlpPolicy", VBSVecEnv(2, **kw), n_steps=8, batch_size=16, device="cpu")
    model.vbs_env_kwargs = kw
    path = tmp_path / "m.zip"
    save_model(model, str(path))
    _, make = policy_factory(str(path))
    assert make.env_kwargs == kw
    # The parameter sections a policy carries survive the zip's JSON.
    model.vbs_env_kwargs = {**kw, "params": {"action": {"ballast_gain": 0.25}}}
    save_model(model, str(tmp_path / "g.zip"))
    assert policy_factory(str(tmp_path / "g.zip"))[1].env_kwargs == model.vbs_env_kwargs
    res = vbs_gym.evaluate([str(path), "lqr"], ["nominal"], episodes=2, max_episode_steps=30)
    assert [r["policy"] for r in res.rows] == ["m.zip", "lqr"]
    assert all(r["energy_wh"] is not None for r in res.rows)


def test_a_policy_carries_its_observation_and_action_parameters(tmp_path):
    """A policy trained with a non-default ballast loop (``params.action``) keeps that section
    in its file, and the evaluation lays it over each scenario's parameters: the scenario's
    water and plant stay, the policy's action section is the one trained on."""
    from vbs_gym.evaluation import scenario_kwargs
    from vbs_gym.evaluation.policies import _with_env_kwargs, policy_kwargs_over
    from vbs_gym.tools.train import policy_env_kwargs

    gain = {"action": {"ballast_gain": 0.25}, "reward": {"energy_weight": 0.3}}
    path = tmp_path / "gain.json"
    path.write_text(json.dumps(gain))
    for params in (gain, str(path)):
        kw = policy_env_kwargs({"action_mode": "heave_trim", "setpoint_exponent": 3, "params": params,
                                "target_depth": [10.0, 62.0]})
        # Only what the policy's inputs and outputs mean travels; the reward is the training's.
        assert kw == {"action_mode": "heave_trim", "setpoint_exponent": 3,
                      "params": {"action": {"ballast_gain": 0.25}}}
    assert policy_env_kwargs({"action_mode": "ballast"}) == {"action_mode": "ballast"}
    merged = policy_kwargs_over(scenario_kwargs("pycnocline"), kw)
    assert merged["params"]["water"]["pycnocline"]["enabled"] is True
    assert merged["params"]["action"]["ballast_gain"] == 0.25 and merged["action_mode"] == "heave_trim"
    env = gym.make_vec("VBSHover-v1", num_envs=1, **merged)
    assert env.params["action"]["ballast_gain"] == 0.25 and env.params["water"]["pycnocline"]["enabled"]
    env.close()
    with pytest.raises(vbs_gym.OptionError, match="only the sections"):
        _with_env_kwargs(lambda envs: None, {"params": {"reward": {"energy_weight": 1.0}}})


def _run(cmd, timeout=300, **env_vars):
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1", **env_vars)
    p = subprocess.run(cmd, cwd=ROOT, capture_output=True, text=True, timeout=timeout, env=env)
    assert p.returncode == 0, f"{cmd} failed ({p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return p


@pytest.mark.slow
@pytest.mark.parametrize("algo,config,hp,env_kwargs", [
    ("ppo", "ppo_mlp.yaml", ["n_steps:64", "batch_size:512"], {"action_mode": "heave_trim", "setpoint_exponent": 3}),
    ("sac", "sac_mlp.yaml", ["learning_starts:500", "batch_size:64", "buffer_size:10000"],
     {"action_mode": "heave_trim", "setpoint_exponent": 3,
      "params": {"action": {"ballast_gain": 0.25, "command_weight": 0.5}}}),
    ("ppo", "ppo_mlp_estimate.yaml", ["n_steps:64", "batch_size:512"],
     {"action_mode": "heave_trim", "setpoint_exponent": 3, "obs_estimate": True}),
    ("ppo", "ppo_lqg_residual.yaml", ["n_steps:64", "batch_size:512"], {"action_mode": "residual", "obs_estimate": True}),
    ("ppo", "ppo_preference.yaml", ["n_steps:64", "batch_size:512"],
     {"action_mode": "heave_trim", "setpoint_exponent": 3, "preference": "depth_energy", "obs_estimate": True}),
])
def test_recommended_sb3_configs_train_a_few_thousand_steps(tmp_path, algo, config, hp, env_kwargs):
    """Each recommended config trains for a few thousand steps with its own settings (plain
    MlpPolicy, heave/trim set-points), evaluates, and saves a model that `vbs-gym eval` runs in
    its action mode."""
    pytest.importorskip("stable_baselines3")
    out = tmp_path / algo
    scratch = tmp_path / "tmpdir"
    scratch.mkdir()
    _run(VBS_GYM + [
        "train", "--algo", algo, "--config", str(AGENTS / "configs" / config), "--timesteps", "4096",
        "--out", str(out), "--seed", "1", "--no-progress", "-v", "0", "--no-tensorboard",
        "--hyperparams", *hp, "eval_freq:2048", "eval_episodes:2",
    ], TMPDIR=str(scratch))
    # Without TensorBoard no SB3-<date> folder is left in the temporary directory.
    assert not list(scratch.glob("SB3-*")), sorted(p.name for p in scratch.iterdir())
    data = json.loads(__import__("zipfile").ZipFile(out / "model.zip").read("data"))
    assert data["policy_class"]["__module__"].endswith("policies")
    assert data["vbs_env_kwargs"] == env_kwargs
    lines = [json.loads(s) for s in (out / "eval.jsonl").read_text().splitlines()]
    assert lines and all("nominal/mean_return" in d and "wall_s" in d for d in lines)
    p = _run(VBS_GYM + ["eval", "--policy", f"{out / 'model.zip'}@{out / 'vecnormalize.pkl'}", "--episodes", "2",
                        "--scenario", "nominal", "--max-episode-steps", "40", "--json", str(tmp_path / "e.json")])
    rows = json.loads((tmp_path / "e.json").read_text())["results"]
    assert rows[0]["energy_wh"] is not None, p.stdout
    # Loading a model trained with n-step returns does not print SB3's spurious warning.
    assert "is ignored because a custom" not in p.stderr, p.stderr[-2000:]


@pytest.mark.parametrize("spec", [
    "agents/policies/ppo_mlp.zip@agents/policies/ppo_mlp_vecnormalize.pkl",
    "agents/policies/ppo_mlp_estimate.zip",
    "agents/policies/torchrl_ppo_mlp.pt",
])
def test_the_shipped_plain_mlp_policies_reach_and_hold_the_target(spec):
    """The shipped plain-MLP policies (docs/agents.md) run in their own action mode and, on
    seeds they were not selected on, reach and hold the nominal and a 10-60 m target."""
    pytest.importorskip("stable_baselines3")
    if spec.endswith(".pt"):
        pytest.importorskip("torchrl")
    path = spec.split("@")[0]
    assert (ROOT / path).exists(), f"{path} must be shipped"
    spec = "@".join(str(ROOT / p) for p in spec.split("@"))
    res = vbs_gym.evaluate([spec], ["nominal", "targets_10_60"], episodes=8, seed=500)
    for row in res.rows:
        assert row["success_rate"] == 1.0, row
        assert row["depth_rmse_m"] < 0.6, row
