"""The training scripts (SB3 PPO and SAC, torchrl PPO) for a few thousand steps, and the shipped
policy through ``vbs-gym eval``."""

from __future__ import annotations

import json
import os
import subprocess
import sys
from pathlib import Path

import numpy as np
import pytest

ROOT = Path(__file__).resolve().parents[1]
AGENTS = ROOT / "agents"
POLICY = AGENTS / "policies" / "ppo_lqg_residual.zip"
STATS = AGENTS / "policies" / "ppo_lqg_residual_vecnormalize.pkl"
VBS_GYM = [sys.executable, "-m", "vbs_gym"]

pytest.importorskip("stable_baselines3")


def _run(cmd, timeout=240, cwd=ROOT):
    env = dict(os.environ, OMP_NUM_THREADS="1", MKL_NUM_THREADS="1")
    p = subprocess.run(cmd, cwd=cwd, capture_output=True, text=True, timeout=timeout, env=env)
    assert p.returncode == 0, f"{cmd} failed ({p.returncode}):\n{p.stdout[-3000:]}\n{p.stderr[-3000:]}"
    return p


def test_configs_have_one_home_in_the_package():
    """The hyperparameter files are package data (vbs_gym/tools/configs); agents/configs links there."""
    from vbs_gym.tools.train import CONFIG_DIR, default_config

    names = sorted(p.name for p in CONFIG_DIR.glob("*.yaml"))
    assert {"ppo_mlp_estimate.yaml", "sac_mlp.yaml", "torchrl_ppo_mlp.yaml", "ppo_lqg_residual.yaml"} <= set(names)
    assert (AGENTS / "configs").resolve() == CONFIG_DIR.resolve()
    # Without --config, each algorithm's recommended config.
    assert Path(default_config("sac")) == CONFIG_DIR / "sac_mlp.yaml"
    assert Path(default_config("ppo")) == CONFIG_DIR / "ppo_mlp_estimate.yaml"


@pytest.mark.slow
def test_train_ppo_cli(tmp_path):
    """`vbs-gym train --algo ppo` (the subcommand), run outside the repository with the packaged
    default config, writes a model, statistics, an evaluation and a checkpoint, and the model
    loads and acts."""
    out = tmp_path / "ppo"
    _run(VBS_GYM + [
        "train", "--algo", "ppo", "--timesteps", "2048",
        "--n-envs", "8", "--out", str(out), "--seed", "3", "--no-progress", "-v", "0",
        "--hyperparams", "n_steps:128", "batch_size:256", "n_epochs:2", "eval_freq:1024", "eval_episodes:2",
        "checkpoint_freq:1024",
    ], cwd=tmp_path)
    from stable_baselines3 import PPO

    model = PPO.load(out / "model.zip", device="cpu")
    a, _ = model.predict(np.zeros((3, *model.observation_space.shape), dtype=np.float32), deterministic=True)
    assert a.shape == (3, 2)
    assert (out / "vecnormalize.pkl").exists()
    assert (out / "best" / "model.zip").exists()
    assert list((out / "checkpoints").glob("ppo_*_steps.zip"))
    lines = [json.loads(s) for s in (out / "eval.jsonl").read_text().splitlines()]
    assert lines and "nominal/energy_wh" in lines[-1]
    run = json.loads((out / "run.json").read_text())
    assert run["seed"] == 3 and run["timesteps"] >= 2048 and run["algo"] == "ppo"
    assert Path(run["config"]).name == "ppo_mlp_estimate.yaml" and Path(run["config"]).is_file()
    assert list((out / "tb").rglob("events.out.tfevents.*"))


@pytest.mark.slow
def test_train_sac_script(tmp_path):
    """agents/train_sb3.py --algo sac: gradient steps run (learning_starts lowered) and the
    model loads."""
    out = tmp_path / "sac"
    _run([
        sys.executable, str(AGENTS / "train_sb3.py"), "--algo", "sac", "--config", "sac_mlp",
        "--timesteps", "2000", "--n-envs", "8", "--out", str(out), "--no-progress", "-v", "0", "--eval-freq", "0",
        "--no-tensorboard", "--hyperparams", "learning_starts:400", "batch_size:64", "buffer_size:10000",
    ])
    from stable_baselines3 import SAC

    model = SAC.load(out / "model.zip", device="cpu")
    assert model.num_timesteps >= 2000
    a, _ = model.predict(np.zeros((2, 14), dtype=np.float32), deterministic=True)
    assert a.shape == (2, 2) and np.all(np.abs(a) <= 1)


@pytest.mark.slow
@pytest.mark.parametrize("config,env_kwargs", [
    # The recommended plain-MLP config (docs/agents.md): the module keeps its action mode, and
    # the evaluation callback writes the curve.
    ("torchrl_ppo_mlp.yaml", {"action_mode": "heave_trim", "setpoint_exponent": 3}),
])
def test_train_torchrl_script(tmp_path, config, env_kwargs):
    """agents/train_torchrl.py: a few thousand frames; the saved deterministic module loads and
    `vbs_gym.evaluate` runs it."""
    pytest.importorskip("torchrl")
    import yaml

    out = tmp_path / "trl"
    # The config as shipped, but with two collections of 2048 frames, so that two evaluations
    # fall inside the run.
    hp = yaml.safe_load((AGENTS / "configs" / config).read_text())
    hp["VBSHover-v1"].update(frames_per_batch=2048, minibatch_size=512)
    (tmp_path / config).write_text(yaml.safe_dump(hp))
    _run([
        sys.executable, str(AGENTS / "train_torchrl.py"), "--config", str(tmp_path / config),
        "--timesteps", "4096", "--n-envs", "16", "--out", str(out), "--eval-freq", "2048" if env_kwargs else "0",
    ])
    import torch

    module = torch.load(out / "policy.pt", map_location="cpu", weights_only=False)
    assert list(module.in_keys) == ["observation"]
    assert module.vbs_env_kwargs == (env_kwargs or {})
    if env_kwargs:
        lines = [json.loads(s) for s in (out / "eval.jsonl").read_text().splitlines()]
        assert lines and "targets_10_60/success_rate" in lines[0]
        # Each evaluation leaves the policy it evaluated; the last one is the final policy.
        snapshots = sorted((out / "policies").iterdir(), key=lambda p: int(p.stem.split("_")[1]))
        assert [p.name for p in snapshots] == [f"policy_{line['timesteps']}.pt" for line in lines]
        from tensordict import TensorDict

        obs = torch.randn(8, 14)  # the default observation's 14 entries
        last = torch.load(snapshots[-1], map_location="cpu", weights_only=False)
        first = torch.load(snapshots[0], map_location="cpu", weights_only=False)
        act = lambda m: m(TensorDict({"observation": obs}, batch_size=[8]))["action"]  # noqa: E731
        torch.testing.assert_close(act(last), act(module), rtol=0, atol=0)
        assert not torch.equal(act(first), act(module))  # a copy, not the module training went on changing
        assert last.vbs_env_kwargs == env_kwargs
    import vbs_gym

    res = vbs_gym.evaluate([str(out / "policy.pt")], ["nominal"], episodes=2, max_episode_steps=50)
    assert res.rows[0]["energy_wh"] is not None
    assert json.loads((out / "run.json").read_text())["timesteps"] >= 4096


def test_residual_policy_starts_as_the_lqr():
    """lqr_obs_gain is the LQR baseline on the observation, and an untrained ResidualLQRPolicy
    acts as the LQR."""
    import torch
    from stable_baselines3 import PPO

    from vbs_gym.baselines import LQR
    from vbs_gym.sb3 import VBSVecEnv
    from vbs_gym.sb3_policies import DepthFeatures, ResidualLQRPolicy, lqr_obs_gain

    torch.set_num_threads(1)
    rng = np.random.default_rng(0)
    obs = rng.uniform(-0.01, 0.01, size=(16, 14))
    obs[:, 1] = rng.uniform(0.1, 0.6, size=16)
    obs[:4, 0] = [-0.6, 0.3, -0.002, 0.001]  # saturated and unsaturated commands
    g = lqr_obs_gain()
    lqr = LQR(num_envs=16)
    np.testing.assert_allclose(np.clip(obs @ g.T, -1, 1), lqr(obs), atol=1e-5)
    model = PPO(ResidualLQRPolicy, VBSVecEnv(2), n_steps=8, batch_size=16, device="cpu",
                policy_kwargs=dict(features_extractor_class=DepthFeatures))
    a, _ = model.predict(obs.astype(np.float32), deterministic=True)
    np.testing.assert_allclose(a, lqr(obs), atol=0.05)  # the residual head starts near zero


def test_the_policy_classes_keep_their_former_import_paths():
    """Models saved earlier pickled vbs_gym.train.ResidualLQRPolicy, or vbs_gym.policies'
    classes (renamed vbs_gym.sb3_policies): those paths still name the same classes, the
    second with a DeprecationWarning."""
    import importlib
    import sys

    import vbs_gym.sb3_policies
    import vbs_gym.train

    assert vbs_gym.train.ResidualLQRPolicy is vbs_gym.sb3_policies.ResidualLQRPolicy
    sys.modules.pop("vbs_gym.policies", None)
    with pytest.warns(DeprecationWarning, match="vbs_gym.sb3_policies"):
        old = importlib.import_module("vbs_gym.policies")
    assert old.DepthFeatures is vbs_gym.sb3_policies.DepthFeatures


def test_shipped_policy_eval():
    """The shipped structured policy (agents/policies: PPO residual over the tuned LQG) through
    `vbs-gym eval` on one scenario: it carries its action mode and observation option."""
    import zipfile

    kwargs = json.loads(zipfile.ZipFile(POLICY).read("data"))["vbs_env_kwargs"]
    assert kwargs["action_mode"] == "residual" and kwargs["obs_estimate"] is True
    assert POLICY.exists() and STATS.exists(), "agents/policies/ must hold the shipped policy"
    p = _run(VBS_GYM + ["eval", "--policy", f"{POLICY}@{STATS}", "--policy", "lqr", "--scenario", "nominal",
                        "--episodes", "4", "--no-progress", "--json", os.devnull])
    rows = [line.split() for line in p.stdout.splitlines() if line.startswith((POLICY.name, "lqr "))]
    assert [r[0] for r in rows] == [POLICY.name, "lqr"], p.stdout
    ours = rows[0]
    assert ours[1] == "nominal" and ours[2] != "-"  # arrived: an RMSE
    assert float(ours[7]) == 1.0  # every episode ends within 1 m of the target
