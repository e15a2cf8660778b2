"""rl-zoo3 runs every shipped SB3 config as it is (the project's own keys sit in the `vbs-gym`
section, which rl-zoo3 does not read), and what it saves loads with its environment."""

from __future__ import annotations

import subprocess
import sys
from pathlib import Path

import pytest

from vbs_gym.tools import config_files

pytestmark = pytest.mark.slow  # trains, or runs other processes (make test-fast leaves it out)

SB3_CONFIGS = [c for c in config_files.listing() if c.backend == "sb3"]


@pytest.mark.parametrize("config", SB3_CONFIGS, ids=[c.name for c in SB3_CONFIGS])
def test_rl_zoo3_trains_the_shipped_config(config, tmp_path):
    pytest.importorskip("rl_zoo3")
    from vbs_gym.sb3 import VBSVecEnv, load
    from vbs_gym.tools.train import load_config

    cmd = [sys.executable, "-m", "rl_zoo3.train", "--algo", config.algo, "--env", "VBSHover-v1",
           "--gym-packages", "vbs_gym", "--conf-file", str(config.path), "-n", "2000", "-f", str(tmp_path),
           "--eval-freq", "-1", "--seed", "0", "--vec-env", "dummy"]
    proc = subprocess.run(cmd, capture_output=True, text=True, timeout=600, cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout[-2000:] + proc.stderr[-4000:]
    (zip_path,) = Path(tmp_path, config.algo).glob("VBSHover-v1_*/VBSHover-v1.zip")
    # The model carries its environment keywords (through its observation space), and its
    # VecNormalize statistics are found in rl-zoo3's folder beside it.
    model, env = load(zip_path)
    while not isinstance(env, VBSVecEnv):
        env = env.venv
    wanted = load_config(config.path).get("env_kwargs", {})
    params = env.venv.config.params
    assert params["action"]["mode"] == wanted.get("action_mode", "flow")
    assert params["observation"]["estimate"] is bool(wanted.get("obs_estimate", False))
    assert params["reward"]["preference"] == wanted.get("preference", "fixed")
    assert env.observation_space.shape == model.observation_space.shape
