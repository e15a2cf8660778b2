"""Ray RLlib: the env runner's env is the native vector env; a short PPO run samples and exports.

Collected only where Ray is importable: ``make test-rllib`` runs it in ``.venv-rllib`` (Ray 2.61's
rllib extra pins gymnasium 1.2.2); the main venv's pytest skips it.
"""

import json
import math
import os
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")
pytest.importorskip("ray.rllib")

import numpy as np  # noqa: E402
import yaml  # noqa: E402

import vbs_gym  # noqa: E402
from vbs_gym import rllib as vbs_rllib  # noqa: E402
from vbs_gym.vector import VBSBuoyVectorEnv, VBSHoverVectorEnv  # noqa: E402

ROOT = Path(__file__).resolve().parents[1]


def _env_runner(env_id, num_envs, **env_kwargs):
    from ray.rllib.env.single_agent_env_runner import SingleAgentEnvRunner

    config = vbs_rllib.ppo_config(env_id, num_env_runners=0, num_envs_per_env_runner=num_envs, **env_kwargs)
    return SingleAgentEnvRunner(config=config)


def test_import_vbs_gym_does_not_import_ray_module():
    # vbs_gym.rllib is opt-in: the package's import does not pull it (nor Ray) in.
    import subprocess
    import sys

    code = "import sys, vbs_gym; print('vbs_gym.rllib' in sys.modules, 'ray' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout.split()
    assert out == ["False", "False"]


@pytest.mark.parametrize("env_id, cls", [("VBSHover-v1", VBSHoverVectorEnv), ("VBSBuoy-v1", VBSBuoyVectorEnv)])
def test_env_runner_builds_the_native_vector_env(env_id, cls):
    runner = _env_runner(env_id, 8, max_episode_steps=5, sensor_noise=True)
    try:
        env = runner.env.unwrapped
        assert type(env) is cls
        assert env.num_envs == runner.num_envs == 8
        # env_config reached gym.make_vec, and the sampler's autoreset convention is next-step.
        assert env.autoreset_mode == vbs_gym.vector.AutoresetMode.NEXT_STEP
        episodes = runner.sample(num_timesteps=8 * 12, random_actions=True)
        done = [e for e in episodes if e.is_done]
        assert done and all(len(e) == 5 for e in done)
        assert all(np.isfinite(e.get_return()) for e in episodes)
    finally:
        runner.stop()


def test_make_env_single_and_vector():
    single = vbs_rllib.make_env("VBSHover-v1", {"sensor_noise": True})
    assert type(single.unwrapped).__name__ == "VBSHoverEnv"
    vec = vbs_rllib.make_env("VBSHover-v1", {"num_envs": 3, "autoreset_mode": "same_step"})
    assert isinstance(vec, VBSHoverVectorEnv) and vec.num_envs == 3
    assert vec.autoreset_mode == vbs_gym.vector.AutoresetMode.SAME_STEP


@pytest.fixture(scope="module")
def train_rllib():
    from vbs_gym.tools import train_rllib as mod

    return mod


def test_training_smoke(train_rllib, tmp_path):
    # Two iterations of tiny batches on 2 runners x 8 envs, 16-step episodes so that some end.
    with open(train_rllib._default_config()) as f:
        cfg = yaml.safe_load(f)
    cfg["VBSHover-v1"]["env_kwargs"]["max_episode_steps"] = 16
    config = tmp_path / "rllib.yaml"
    config.write_text(yaml.safe_dump(cfg))
    summary_path = tmp_path / "summary.json"
    rc = train_rllib.main([
        "--config", str(config), "--iterations", "2", "--num-env-runners", "2", "--envs-per-runner", "8",
        "--train-batch-size", "256", "--minibatch-size", "128", "--num-epochs", "1",
        "--num-cpus", "2", "--out", str(tmp_path / "run"), "--json", str(summary_path),
    ])
    assert rc == 0
    s = json.loads(summary_path.read_text())
    assert s["num_env_runners"] == 2 and s["num_envs_per_env_runner"] == 8
    assert s["vector_env_per_runner"] == ["VBSHoverVectorEnv", "VBSHoverVectorEnv"]
    assert s["num_env_steps_sampled"] >= 2 * 256
    assert s["num_episodes"] > 0 and math.isfinite(s["episode_return_mean"])
    assert s["env_steps_per_s"] > 0
    assert os.path.isdir(s["checkpoint"])
    lines = (tmp_path / "run" / "progress.jsonl").read_text().splitlines()
    assert len(lines) == 2

    # The exported policy: TorchScript, obs (n, 14) -> actions (n, 2), what `vbs-gym eval` runs.
    import torch

    from vbs_gym.evaluation.policies import policy_factory

    module = torch.jit.load(s["policy"])
    y = module(torch.zeros(5, 14))
    assert tuple(y.shape) == (5, 2) and torch.isfinite(y).all()
    name, make = policy_factory(s["policy"])
    envs = vbs_gym.VBSHoverVectorEnv(3)
    obs, _ = envs.reset(seed=0)
    act = make(envs).act(obs)
    assert act.shape == (3, 2) and np.all(np.abs(act) <= 1.0)
