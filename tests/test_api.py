"""The package surface: registration, keyword arguments, spaces, params, linearize, docs."""

from __future__ import annotations

import json
import re
import subprocess
import sys

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym import VBSBuoyEnv, VBSBuoyVectorEnv, VBSHoverEnv, VBSHoverVectorEnv


def test_make_without_prior_import():
    code = (
        "import gymnasium as gym, sys\n"
        "assert 'vbs_gym' not in sys.modules\n"
        "env = gym.make('vbs_gym:VBSHover-v1')\n"
        "obs, info = env.reset(seed=0)\n"
        "print(obs.shape, env.unwrapped.max_episode_steps)\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120)
    assert out.returncode == 0, out.stderr
    assert out.stdout.strip() == "(14,) 1200"


def test_spaces_and_registration():
    env = gym.make("VBSHover-v1")
    assert env.action_space == gym.spaces.Box(-1, 1, (2,), np.float32)
    assert env.observation_space == gym.spaces.Box(-1, 1, (14,), np.float32)
    assert np.isfinite(env.observation_space.low).all() and np.isfinite(env.observation_space.high).all()
    buoy = gym.make("VBSBuoy-v1")
    assert buoy.action_space == gym.spaces.Box(-1, 1, (1,), np.float32)
    assert buoy.observation_space.shape == (9,)
    # No registered TimeLimit: the env truncates itself at its parameters' episode.max_time.
    assert gym.spec("VBSHover-v1").max_episode_steps is None
    assert env.unwrapped.max_episode_steps == 1200
    assert buoy.unwrapped.max_episode_steps == 300
    for cls in (VBSHoverEnv, VBSBuoyEnv, VBSHoverVectorEnv, VBSBuoyVectorEnv):
        assert cls.metadata["render_modes"] == ["rgb_array", "human"]
        assert cls.metadata["render_fps"] > 0


def test_start_depth_starts_episodes_at_rest_at_a_drawn_depth():
    env = VBSHoverEnv(start_depth=(20.0, 40.0), obs_mode="state", sensor_noise=False)
    assert env.params["episode"]["start_depth_range"] == [20.0, 40.0]
    starts = set()
    for s in range(5):
        obs, info = env.reset(seed=s)
        assert 20.0 <= info["depth"] <= 40.0
        assert info["heave_velocity"] == 0.0 and info["pitch"] == 0.0
        assert obs[1] == np.float32(info["depth"] / 100.0)
        starts.add(info["depth"])
    assert len(starts) == 5
    # a number is a fixed start; the vector env and the SB3 adapter take the same keyword
    v = VBSHoverVectorEnv(3, start_depth=25.0)
    _, info = v.reset(seed=0)
    assert (info["depth"] == 25.0).all()
    from vbs_gym.sb3 import VBSVecEnv

    obs = VBSVecEnv(2, start_depth=12.5, obs_mode="state").reset()
    assert (obs[:, 1] == np.float32(12.5 / 100.0)).all()
    # the default is the surface
    _, info = VBSHoverEnv().reset(seed=0)
    assert info["depth"] == 0.0


@pytest.mark.parametrize(
    "bad, field",
    [((40.0, 20.0), "low <= high"), (100.0, "[0, 100)"), (-1.0, "[0, 100]"), (float("nan"), "finite"), ((1, 2, 3), "length 3")],
)
def test_start_depth_out_of_range_is_refused(bad, field):
    with pytest.raises(vbs_gym.ParameterError, match=re.escape(field)):
        VBSHoverEnv(start_depth=bad)


def test_buoy_defaults_are_the_tank_test_and_sea_mode():
    tank = VBSBuoyEnv().params
    assert tank["vehicle"] == "buoy" and tank["water"]["density"] == 1000.0
    assert tank["episode"]["target_depth"] == 2.0 and tank["episode"]["crush_depth"] == 2.5
    sea = VBSBuoyEnv(sea=True).params
    assert sea["water"]["density"] == 1025.0 and sea["episode"]["crush_depth"] == 100.0
    assert VBSBuoyVectorEnv(2, sea=True).params == sea


def test_keyword_arguments_reach_the_core():
    env = VBSHoverEnv(
        target_depth=(20.0, 40.0),
        sensor_noise=False,
        obs_mode="state",
        reward_weights={"energy": 0.5, "hover_error": 0.0},
        preference="fixed",
    )
    p = env.params
    assert p["episode"]["target_depth_range"] == [20.0, 40.0]
    assert p["sensors"]["enabled"] is False and p["observation"]["mode"] == "state"
    assert p["reward"]["weights"] == [1.0, 0.0, 0.5] and p["reward"]["preference"] == "fixed"
    depths = set()
    for s in range(5):
        env.reset(seed=s)
        depths.add(env.target_depth)
        assert 20.0 <= env.target_depth <= 40.0
    assert len(depths) == 5
    # state mode, no noise: the first observation is exact (surface, at rest)
    obs, _ = env.reset(seed=0)
    assert obs[1] == 0.0 and obs[2] == 0.0
    # the same keywords for the vector env
    v = VBSHoverVectorEnv(2, target_depth=30.0, sensor_noise=False)
    v.reset(seed=0)
    assert (v.target_depths == 30.0).all()


def test_params_as_dict_and_as_file(tmp_path):
    whole = vbs_gym.default_params()
    assert whole["vehicle"] == "auv" and whole["vbs"]["tank_capacity"] == 2.5
    whole["vbs"]["tank_capacity"] = 1.5
    path = tmp_path / "p.json"
    path.write_text(json.dumps(whole))
    assert VBSHoverEnv(params=str(path)).params["vbs"]["tank_capacity"] == 1.5
    assert VBSHoverEnv(params=path).params == VBSHoverEnv(params=whole).params
    part = VBSHoverEnv(params={"mass": {"cg_z": 0.02}}).params
    assert part["mass"]["cg_z"] == 0.02 and part["vbs"]["tank_capacity"] == 2.5
    assert vbs_gym.default_params("buoy")["vehicle"] == "buoy"


def test_linearize():
    a, b = vbs_gym.linearize()
    assert a.shape == (6, 6) and b.shape == (6, 2) and a.dtype == np.float64
    assert b[4, 0] == 1.0 and b[5, 1] == 1.0
    assert a[3, 0] == 1.0  # zdot = w at hover
    a2, _ = vbs_gym.linearize({"mass": {"cg_z": 0.02}}, target_depth=30.0)
    assert not np.array_equal(a, a2)
    with pytest.raises(vbs_gym.OptionError, match="target_depth"):
        vbs_gym.linearize(target_depth=-1.0)


def test_docstrings_in_classic_control_form():
    for cls in (VBSHoverEnv, VBSBuoyEnv):
        doc = cls.__doc__
        for section in (
            "## Description",
            "## Action Space",
            "## Observation Space",
            "## Rewards",
            "## Starting State",
            "## Episode End",
            "## Arguments",
        ):
            assert section in doc, (cls.__name__, section)
        for kw in ("params", "target_depth", "sensor_noise", "obs_mode", "reward_weights", "render_mode"):
            assert f"``{kw}``" in doc
    assert "``autoreset_mode``" in VBSHoverVectorEnv.__doc__ and "``num_envs``" in VBSHoverVectorEnv.__doc__


def test_stub_and_marker_ship_with_the_package():
    from pathlib import Path

    pkg = Path(vbs_gym.__file__).parent
    assert (pkg / "py.typed").exists() and (pkg / "_core.pyi").exists()
    stub = (pkg / "_core.pyi").read_text()
    for name in ("class BatchEnv", "def step", "def reset", "def snapshot", "class VBSGymError"):
        assert name in stub


def test_core_batch_env_directly():
    b = vbs_gym._core.BatchEnv(None, num_envs=3, seed=5)
    obs, info = b.reset()
    assert obs.shape == (3, 14) and obs.dtype == np.float32
    out = b.step(np.zeros((3, 2)))
    assert len(out) == 5 and out[1].dtype == np.float64 and out[2].dtype == np.bool_
    assert b.times().tolist() == [1.0, 1.0, 1.0]
    assert b.state(0).shape == (6,)
    # masked step: inactive environments keep their state and latest observation
    before = b.observations()
    out = b.step(np.zeros((3, 2)), np.array([True, False, True]))
    assert b.times().tolist() == [2.0, 1.0, 2.0]
    assert np.array_equal(out[0][1], before[1])
