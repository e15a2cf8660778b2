"""A newcomer's first hour: a trained policy carries what it needs, every mistake is one line
with exit code 2 (or a VBSGymError), the defaults are the recommended configs."""

from __future__ import annotations

import os
import subprocess
import sys
import warnings
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym import cli
from vbs_gym.tools import config_files

ROOT = Path(__file__).resolve().parents[1]
POLICIES = ROOT / "agents" / "policies"
VBS_GYM = [sys.executable, "-m", "vbs_gym"]


def _cli(args, cwd):
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    env.pop("VBS_GYM_TRACEBACK", None)
    return subprocess.run([*VBS_GYM, *args], cwd=cwd, capture_output=True, text=True, timeout=300, env=env)


# -- a policy carries its environment keywords --------------------------------------------------


def _tiny_ppo(tmp_path, **env_kwargs):
    from stable_baselines3 import PPO

    from vbs_gym.sb3 import VBSVecEnv

    env = VBSVecEnv(2, max_episode_steps=16, **env_kwargs)
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=32, n_epochs=1, seed=0, device="cpu").learn(32)
    path = tmp_path / "plain.zip"
    model.save(path)  # a plain model.save, not the trainer's
    return path


def test_plain_model_save_records_the_env_keywords(tmp_path):
    pytest.importorskip("stable_baselines3")
    from vbs_gym.evaluation.policies import policy_factory, sb3_env_kwargs
    from vbs_gym.sb3 import VBSVecEnv, load

    path = _tiny_ppo(tmp_path, action_mode="heave_trim", obs_estimate=True)
    kw = sb3_env_kwargs(str(path))
    assert kw["params"]["action"]["mode"] == "heave_trim"
    assert kw["params"]["observation"]["estimate"] is True
    # vbs_gym.evaluate builds the policy's environments with them, without a warning.
    with warnings.catch_warnings():
        warnings.simplefilter("error")
        _, factory = policy_factory(str(path))
    assert factory.env_kwargs["params"]["action"]["mode"] == "heave_trim"
    # sb3.load gives the model and a matching VecEnv (no statistics: a plain VecMonitor).
    model, env = load(path, num_envs=3)
    inner = env.venv
    assert isinstance(inner, VBSVecEnv) and inner.num_envs == 3
    assert inner.venv.config.params["action"]["mode"] == "heave_trim"
    assert env.observation_space.shape == model.observation_space.shape


def test_unrecorded_keywords_warn_and_say_what_is_assumed(tmp_path):
    pytest.importorskip("stable_baselines3")
    from stable_baselines3 import PPO

    from vbs_gym.evaluation.policies import policy_factory
    from vbs_gym.sb3 import VBSVecEnv

    env = VBSVecEnv(2, max_episode_steps=16)
    del env.observation_space.vbs_env_kwargs  # as a model from another environment
    model = PPO("MlpPolicy", env, n_steps=16, batch_size=32, n_epochs=1, seed=0, device="cpu")
    path = tmp_path / "bare.zip"
    model.save(path)
    with pytest.warns(UserWarning, match="records no environment keywords.*action_mode='flow'"):
        policy_factory(str(path))


def test_shipped_policy_loads_with_its_statistics_and_evaluates_as_trained():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import VecNormalize

    from vbs_gym.sb3 import load

    model, env = load(POLICIES / "ppo_mlp.zip")  # trained in heave_trim mode with VecNormalize
    assert isinstance(env, VecNormalize) and not env.training and not env.norm_reward
    mean_return, _ = evaluate_policy(model, env, n_eval_episodes=2)
    # Its own environment: about -250 on the nominal episodes (flow mode and raw observations
    # gave -12,764 before the file carried them).
    assert mean_return > -400.0


def test_evaluate_finds_the_statistics_beside_a_policy():
    pytest.importorskip("stable_baselines3")
    res = vbs_gym.evaluate([str(POLICIES / "ppo_mlp_estimate.zip")], ["nominal"], episodes=2, progress=False)
    assert res.rows[0]["success_rate"] == 1.0 and res.rows[0]["mean_return"] > -400.0


@pytest.mark.slow
def test_trainer_marks_normalised_models_and_a_missing_statistics_file_is_refused(tmp_path):
    pytest.importorskip("stable_baselines3")
    from vbs_gym.evaluation.policies import policy_factory
    from vbs_gym.tools import train

    run = train.train("ppo", train.default_config("ppo"), timesteps=16, n_envs=2, out=tmp_path / "run",
                      tensorboard=False, verbose=0, eval_freq=0,
                      hyperparams={"n_steps": 8, "batch_size": 16, "n_epochs": 1, "stagger": False})
    moved = tmp_path / "alone.zip"
    os.replace(run["model"], moved)
    with pytest.raises(vbs_gym.OptionError, match="normalised observations.*@STATS.pkl"):
        policy_factory(str(moved))


# -- one line, exit code 2 --------------------------------------------------------------------


@pytest.fixture(scope="module")
def bad_files(tmp_path_factory):
    d = tmp_path_factory.mktemp("bad")
    (d / "fake.pt").write_bytes(b"not a pickle")
    (d / "fake.zip").write_bytes(b"not a zip")
    (d / "bad.json").write_text('{"hull": {"lenght": 3}}')
    (d / "bad.yaml").write_text("VBSHover-v1: [unclosed")
    return d


CASES = [
    (["train", "--config", "ppo_mlp.yaml", "--timesteps", "-5"], "--timesteps must be a whole number"),
    (["train", "--timesteps", "0"], "--timesteps must be a whole number"),
    (["train", "--config", "no_such_config"], "no config 'no_such_config'"),
    (["train", "--config", "{d}/bad.yaml"], "not valid YAML"),
    (["train", "--algo", "sac", "--config", "ppo_mlp_estimate"], "does not fit the config"),
    (["train", "--n-envs", "0"], "--n-envs must be a whole number"),
    (["train", "--backend", "rllib"], "RLlib runs in an environment of its own"),
    (["train", "--hyperparams", "no_colon"], "KEY:VALUE"),
    (["eval", "--policy", "{d}/fake.pt", "--episodes", "1", "--scenario", "nominal"], "not a torch policy module"),
    (["eval", "--policy", "{d}/fake.zip", "--episodes", "1", "--scenario", "nominal"], "not a Stable-Baselines3 model"),
    (["eval", "--policy", str(POLICIES / "ppo_mlp.zip") + "@missing.pkl", "--episodes", "1"],
     "no such VecNormalize statistics file"),
    (["eval", "--policy", str(POLICIES / "ppo_mlp.zip") + "@{d}/bad.json", "--episodes", "1"],
     "not a VecNormalize statistics file"),
    (["eval", "--policy", "os:getcwd", "--episodes", "1", "--scenario", "nominal"], "a policy is a function"),
    (["eval", "--policy", "os:sep", "--episodes", "1", "--scenario", "nominal"], "not a function"),
    (["eval", "--policy", "no_such_module:f", "--episodes", "1"], "cannot import the policy"),
    (["eval", "--policy", "missing.zip"], "no such SB3 model file"),
    (["eval", "--params", "{d}/bad.json", "--episodes", "1", "--policy", "lqr"], "lenght"),
    (["eval", "--params", "{d}/none.json", "--episodes", "1", "--policy", "lqr"], "cannot read the parameter file"),
    (["eval", "--episodes", "0"], "episodes must be a positive"),
    (["eval", "--weights", "1,2", "--policy", "lqr", "--episodes", "1"], "weights must be 3"),
    (["front", "--policy", "{d}/fake.pt", "--episodes", "1"], "not a torch policy module"),
]


@pytest.mark.parametrize("args,message", CASES, ids=[" ".join(c[0][:3]) for c in CASES])
def test_cli_errors_are_one_line_with_exit_code_2(args, message, bad_files, tmp_path):
    args = [a.replace("{d}", str(bad_files)) for a in args]
    proc = _cli(args, cwd=tmp_path)  # outside the repository
    assert proc.returncode == 2, proc.stderr
    lines = [ln for ln in proc.stderr.splitlines() if ln.strip() and "Warning" not in ln and "warn(" not in ln]
    assert len(lines) == 1 and "Traceback" not in proc.stderr, proc.stderr
    assert message in lines[0], lines[0]


def test_unexpected_errors_are_one_line_unless_asked(monkeypatch, capsys):
    def boom(args):
        raise KeyError("x")

    monkeypatch.setitem(cli.COMMANDS, "bench", type("T", (), {"HELP": "", "add_arguments": staticmethod(lambda p: None),
                                                               "run": staticmethod(boom)}))
    assert cli.main(["bench"]) == 1
    err = capsys.readouterr().err
    assert err.count("\n") == 1 and "unexpected error: KeyError" in err and "VBS_GYM_TRACEBACK" in err
    monkeypatch.setenv("VBS_GYM_TRACEBACK", "1")
    with pytest.raises(KeyError):
        cli.main(["bench"])


def test_missing_extras_name_the_right_extra():
    args = cli.build_parser().parse_args(["eval", "--policy", "x.pt"])
    assert ("vbs-gym eval --policy MODULE.pt", "torch", "torchrl") in cli.requirements(args)
    args = cli.build_parser().parse_args(["train", "--backend", "torchrl"])
    assert {extra for _, _, extra in cli.requirements(args)} == {"torchrl"}
    args = cli.build_parser().parse_args(["train", "--config", "torchrl_ppo_mlp"])
    assert {extra for _, _, extra in cli.requirements(args)} == {"torchrl"}


def test_check_env_passes_without_pygame():
    code = (
        "import sys, warnings; sys.modules['pygame'] = None\n"
        "import gymnasium as gym, vbs_gym\n"
        "from gymnasium.utils.env_checker import check_env\n"
        "for i in ('VBSHover-v1', 'VBSBuoy-v1', 'VBSBuoySea-v1'):\n"
        "    check_env(gym.make(i).unwrapped)\n"
        "env = gym.make('VBSHover-v1', render_mode='human')\n"
        "with warnings.catch_warnings(record=True) as w:\n"
        "    warnings.simplefilter('always')\n"
        "    env.reset(seed=0); env.step(env.action_space.sample()); env.render()\n"
        "msgs = [str(x.message) for x in w if 'pygame' in str(x.message)]\n"
        "assert len(msgs) == 1 and \"pip install 'vbs-gym[render]'\" in msgs[0], msgs\n"
    )
    env = {**os.environ, "SDL_VIDEODRIVER": "dummy"}
    proc = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, timeout=120, env=env)
    assert proc.returncode == 0, proc.stderr


# -- one family -------------------------------------------------------------------------------


def test_reset_needed_is_both_ours_and_gymnasiums():
    assert issubclass(vbs_gym.ResetNeeded, vbs_gym.VBSGymError)
    assert issubclass(vbs_gym.ResetNeeded, gym.error.ResetNeeded)
    for make in (lambda: gym.make("VBSHover-v1"), lambda: gym.make("mo-vbs-hover-v1"), lambda: vbs_gym.VBSHoverEnv()):
        env = make()
        with pytest.raises(vbs_gym.ResetNeeded):
            env.step(np.zeros(2, np.float32))
        with pytest.raises(gym.error.ResetNeeded):
            env.step(np.zeros(2, np.float32))
    venv = gym.make_vec("VBSHover-v1", num_envs=2)
    with pytest.raises(gym.error.ResetNeeded):
        venv.step(np.zeros((2, 2), np.float32))


def test_state_is_one_spelling():
    env = gym.make("VBSHover-v1")
    env.reset(seed=0)
    venv = gym.make_vec("VBSHover-v1", num_envs=3, start_depth=[0.0, 20.0])
    venv.reset(seed=[0, 1, 2])
    assert env.unwrapped.state.shape == (6,)
    states = venv.state
    assert states.shape == (3, 6) and np.array_equal(states[0], venv.unwrapped._core.state(0))
    assert not np.array_equal(states[1], states[2])
    with pytest.warns(DeprecationWarning, match="state is a property"):
        row = venv.state(1)
    assert np.array_equal(row, states[1])


# -- defaults ---------------------------------------------------------------------------------


def test_configs_found_by_name_from_anywhere(tmp_path, monkeypatch):
    monkeypatch.chdir(tmp_path)
    for name in config_files.packaged():
        assert config_files.find(name) == config_files.CONFIG_DIR / f"{name}.yaml"
        assert config_files.find(f"{name}.yaml") == config_files.CONFIG_DIR / f"{name}.yaml"
    own = tmp_path / "ppo_mlp.yaml"  # a file of the user's wins over the packaged one
    own.write_text("VBSHover-v1: {n_envs: 2}\n")
    assert config_files.find("ppo_mlp.yaml") == Path("ppo_mlp.yaml")
    with pytest.raises(vbs_gym.OptionError, match="vbs-gym train --list-configs"):
        config_files.find("sub/ppo_mlp.yaml")


def test_every_packaged_config_says_what_it_is():
    infos = config_files.listing()
    assert {c.name for c in infos} == set(config_files.packaged())
    for c in infos:
        assert c.backend in config_files.BACKENDS and c.status in config_files.STATUSES and c.summary, c
        header = c.path.read_text().splitlines()[0]
        assert (c.status == "experiment") == header.startswith("# EXPERIMENT"), (c.name, header)
    # The defaults are the recommended configs, of their own backend and algorithm.
    for (backend, algo), name in config_files.DEFAULTS.items():
        c = config_files.info(config_files.CONFIG_DIR / f"{name}.yaml")
        assert (c.backend, c.algo, c.status) == (backend, algo, "recommended")


def test_list_configs_marks_defaults_and_experiments(tmp_path):
    proc = _cli(["train", "--list-configs"], cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    lines = {ln.split()[0]: ln for ln in proc.stdout.splitlines()[1:-1]}
    assert set(lines) == set(config_files.packaged())
    assert "(default)" in lines["ppo_mlp_estimate"] and "(default)" in lines["sac_mlp"]
    assert "experiment" in lines["ppo_lqg_residual_disturbed"]


def test_timesteps_refused_in_the_api(tmp_path):
    pytest.importorskip("stable_baselines3")
    from vbs_gym.tools import train

    for bad in (0, -5, 2.5):
        with pytest.raises(vbs_gym.OptionError, match="--timesteps"):
            train.train("ppo", train.default_config("ppo"), timesteps=bad, out=tmp_path, tensorboard=False)
    assert not any(tmp_path.iterdir())  # refused before anything was written


@pytest.mark.slow
def test_train_runs_torchrl_from_the_one_command(tmp_path):
    pytest.importorskip("torchrl")
    proc = _cli(["train", "--backend", "torchrl", "--timesteps", "256", "--n-envs", "4", "--eval-freq", "0",
                 "--out", str(tmp_path / "t")], cwd=tmp_path)
    assert proc.returncode == 0, proc.stderr
    assert (tmp_path / "t" / "policy.pt").is_file()


@pytest.mark.slow
def test_selftest_passes(tmp_path):
    proc = _cli(["selftest"], cwd=tmp_path)
    assert proc.returncode == 0, proc.stdout + proc.stderr
    assert "all checks passed" in proc.stdout and "FAIL" not in proc.stdout


def test_the_sb3_adapter_steps_the_same_bits_as_the_native_same_step_env():
    # VBSVecEnv's own path (the core's arrays, its same-step reset) against the native vector
    # env's SAME_STEP autoreset: the same observations, rewards, dones and terminal observations.
    pytest.importorskip("stable_baselines3")
    from vbs_gym.sb3 import VBSVecEnv

    n, kw = 6, dict(sensor_noise=True, max_episode_steps=25, target_depth=(5.0, 30.0))
    adapter = VBSVecEnv(n, **kw)
    adapter.seed(11)
    native = gym.make_vec("VBSHover-v1", num_envs=n, autoreset_mode="same_step", **kw)
    a_obs = adapter.reset()
    n_obs, _ = native.reset(seed=[11 + i for i in range(n)])
    np.testing.assert_array_equal(a_obs, n_obs)
    rng = np.random.default_rng(3)
    ends = 0
    for _ in range(80):
        act = rng.uniform(-1, 1, (n, 2)).astype(np.float32)
        adapter.step_async(act)
        a_obs, a_rew, a_done, a_infos = adapter.step_wait()
        n_obs, n_rew, n_term, n_trunc, n_info = native.step(act)
        np.testing.assert_array_equal(a_obs, n_obs)
        np.testing.assert_array_equal(a_rew, n_rew.astype(np.float32))
        np.testing.assert_array_equal(a_done, n_term | n_trunc)
        for i in np.flatnonzero(a_done):
            ends += 1
            np.testing.assert_array_equal(a_infos[i]["terminal_observation"], n_info["final_obs"][i])
            assert a_infos[i]["TimeLimit.truncated"] == bool(n_trunc[i] and not n_term[i])
    assert ends >= n  # every environment ended at least once
