"""SBX (Stable-Baselines3's JAX port) as a backend of `vbs-gym train`: the same configs, the
same outputs, and policy files that the evaluation loads."""

from __future__ import annotations

import json
import os
import subprocess
import sys

import numpy as np
import pytest

pytestmark = pytest.mark.slow  # trains, or runs other processes (make test-fast leaves it out)

pytest.importorskip("sbx")

VBS_GYM = [sys.executable, "-m", "vbs_gym"]


def _train(args, tmp_path):
    env = dict(os.environ, OMP_NUM_THREADS="1")
    proc = subprocess.run([*VBS_GYM, "train", "--backend", "sbx", "--no-progress", "-v", "0", *args],
                          cwd=tmp_path, capture_output=True, text=True, timeout=600, env=env)
    assert proc.returncode == 0, proc.stderr[-4000:]
    return proc


def test_sbx_ppo_same_outputs_as_sb3(tmp_path):
    import vbs_gym
    from vbs_gym.evaluation.policies import sb3_env_kwargs

    out = tmp_path / "ppo"
    # The recommended PPO config (heave/trim, the estimate observed, VecNormalize), two rollouts
    # of a small batch, an evaluation after each.
    _train(["--timesteps", "4096", "--n-envs", "8", "--out", str(out), "--eval-freq", "2048",
            "--hyperparams", "n_steps:256", "batch_size:512", "eval_episodes:2"], tmp_path)
    for name in ("model.zip", "vecnormalize.pkl", "eval.jsonl", "run.json", "best/model.zip"):
        assert (out / name).is_file(), name
    run = json.loads((out / "run.json").read_text())
    assert run["backend"] == "sbx" and run["algo"] == "ppo" and run["timesteps"] == 4096
    lines = [json.loads(s) for s in (out / "eval.jsonl").read_text().splitlines()]
    assert [line["timesteps"] for line in lines[:2]] == [2048, 4096]
    kw = sb3_env_kwargs(str(out / "model.zip"))
    assert kw["action_mode"] == "heave_trim" and kw["obs_estimate"] is True
    # The evaluation loads it (the SBX class from the file) with its statistics and keywords.
    res = vbs_gym.evaluate([str(out / "model.zip")], ["nominal"], episodes=2, max_episode_steps=50, progress=False)
    assert res.rows[0]["episodes"] == 2
    from vbs_gym.sb3 import load

    model, env = load(out / "model.zip")
    assert type(model).__module__.startswith("sbx")
    obs = env.reset()
    action, _ = model.predict(obs, deterministic=True)
    assert action.shape == (1, 2) and np.all(np.isfinite(action))


def test_sbx_ppo_is_deterministic_for_a_seed(tmp_path):
    outs = []
    for k in range(2):
        out = tmp_path / f"run{k}"
        _train(["--timesteps", "1024", "--n-envs", "4", "--out", str(out), "--eval-freq", "0", "--seed", "5",
                "--hyperparams", "n_steps:256", "batch_size:256", "stagger:false"], tmp_path)
        outs.append(out)
    from vbs_gym.evaluation.policies import load_sb3_model

    a, b = (load_sb3_model(str(o / "model.zip")) for o in outs)
    x = np.random.default_rng(0).standard_normal((16, *a.observation_space.shape)).astype(np.float32)
    assert np.array_equal(a.predict(x, deterministic=True)[0], b.predict(x, deterministic=True)[0])


@pytest.mark.parametrize("algo", ["sac", "crossq"])
def test_sbx_off_policy_from_the_sac_config(algo, tmp_path):
    out = tmp_path / algo
    proc = _train(["--algo", algo, "--timesteps", "600", "--n-envs", "4", "--out", str(out), "--eval-freq", "0",
                   "--hyperparams", "learning_starts:200", "batch_size:64", "buffer_size:5000"], tmp_path)
    if algo == "crossq":
        assert "takes no tau" in proc.stderr  # CrossQ has no target network: said, not silent
    from vbs_gym.evaluation.policies import load_sb3_model

    model = load_sb3_model(str(out / "model.zip"))
    assert type(model).__name__.lower() == algo and model.num_timesteps >= 600
