"""What a new user hit (issue 14): bad input, goal-conditioned resets, episode length, the SB3
adapter's details, the vector env's copy=False, fork safety, torchrl's GymEnv, the command
line's optional dependencies, and the project's own citations."""

from __future__ import annotations

import os
import re
import signal
import sys
import time
from pathlib import Path

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym import (
    DTypeError,
    OptionError,
    ParameterError,
    ShapeError,
    UnknownArgumentError,
    VBSBuoyVectorEnv,
    VBSHoverEnv,
    VBSHoverVectorEnv,
)

from _helpers import assert_same

ROOT = Path(__file__).resolve().parents[1]
GOOD = np.array([0.5, -0.25], np.float32)


def _stepped(env, n=3, action=GOOD):
    env.reset(seed=3)
    for _ in range(n):
        env.step(action)
    return env


# -- bad input: the clear error, and nothing changes ------------------------------------------


@pytest.mark.parametrize(
    "action",
    [np.zeros((1, 2), np.float32), np.zeros((1, 2)), np.zeros((1, 2), np.int64), [[0.1, 0.2]], ([0.1, 0.2],)],
    ids=["f32", "f64", "int", "list", "tuple"],
)
def test_single_env_refuses_a_batch_shaped_action(action):
    env, ref = _stepped(VBSHoverEnv()), _stepped(VBSHoverEnv())
    before = env._core.snapshot()
    with pytest.raises(ShapeError, match=r"shape \(2,\)"):
        env.step(action)
    assert env._core.snapshot() == before
    assert_same(env.step(GOOD), ref.step(GOOD))


def test_int_actions_are_floats_whether_list_or_array():
    """One rule: integer commands, in a list or in an int array, are taken as floats."""
    results = []
    for action in ([1, 0], np.array([1, 0]), np.array([1, 0], np.int8), np.array([1, 0], np.uint16), [1.0, 0.0]):
        results.append(_stepped(VBSHoverEnv(), action=action).step(action))
    for r in results[1:]:
        assert_same(r, results[0])
    # bools are not commands
    with pytest.raises(DTypeError):
        _stepped(VBSHoverEnv()).step(np.array([True, False]))
    # the vector env: the same rule
    outs = []
    for action in ([[1, 0], [0, -1]], np.array([[1, 0], [0, -1]]), np.array([[1.0, 0.0], [0.0, -1.0]])):
        v = VBSHoverVectorEnv(2)
        v.reset(seed=0)
        outs.append(v.step(action))
    for r in outs[1:]:
        assert_same(r, outs[0])


@pytest.mark.parametrize(
    "options,exc,match",
    [
        ("x", DTypeError, "options must be a dict or None"),
        (["target_depth"], DTypeError, "options must be a dict or None"),
        ({"target_dept": 30.0}, OptionError, "Did you mean 'target_depth'"),
        ({"reset_mask": np.array([True])}, OptionError, "unknown reset option 'reset_mask'"),
        ({"target_depth": "deep"}, DTypeError, "must be a number"),
        ({"target_depth": True}, DTypeError, "must be a number"),
        ({"target_depth": float("nan")}, OptionError, "target_depth"),
        ({"target_depth": 150.0}, OptionError, r"\[0, 100\]"),
        ({"target_depth": -1.0}, OptionError, r"\[0, 100\]"),
    ],
)
def test_single_env_bad_reset_options(options, exc, match):
    env = _stepped(VBSHoverEnv())
    before, rng = env._core.snapshot(), env.np_random.bit_generator.state
    with pytest.raises(exc, match=match):
        env.reset(seed=9, options=options)
    assert env._core.snapshot() == before
    assert env.np_random.bit_generator.state == rng


def test_vector_env_bad_reset_options():
    v = VBSHoverVectorEnv(3, autoreset_mode="disabled")
    v.reset(seed=0)
    v.step(np.zeros((3, 2)))
    before = v._core.snapshot()
    for options, exc in [
        ("x", DTypeError),
        ({"reset_mask": np.ones(3, bool), "target_dpth": 3.0}, OptionError),
        ({"target_depth": [10.0, 20.0]}, ShapeError),
        ({"target_depth": [10.0, "a", 20.0]}, DTypeError),
        ({"target_depth": [10.0, 20.0, 200.0]}, OptionError),
        ({"target_depth": float("inf")}, OptionError),
    ]:
        with pytest.raises(exc):
            v.reset(options=options)
        assert v._core.snapshot() == before


def test_nan_in_params_names_the_field():
    for make in (VBSHoverEnv, lambda **kw: VBSHoverVectorEnv(2, **kw)):
        with pytest.raises(ParameterError, match=r"'vbs\.max_flow'.*finite") as info:
            make(params={"vbs": {"max_flow": float("nan")}})
        assert "line" not in str(info.value) and "column" not in str(info.value)
        with pytest.raises(ParameterError, match=r"'water\.pycnocline\.density_jump'"):
            make(params={"water": {"pycnocline": {"density_jump": float("inf")}}})


def test_nan_in_a_params_file_names_the_field(tmp_path):
    path = tmp_path / "p.json"
    path.write_text('{"episode": {"max_time": NaN}}')  # Python's json reads NaN; JSON has none
    with pytest.raises(ParameterError, match=r"'episode\.max_time'"):
        VBSHoverEnv(params=str(path))


def test_unknown_keyword_reads_like_pythons_own():
    for make, name in [
        (lambda **kw: VBSHoverEnv(**kw), "VBSHoverEnv.__init__"),
        (lambda **kw: vbs_gym.VBSBuoyEnv(**kw), "VBSBuoyEnv.__init__"),
        (lambda **kw: VBSHoverVectorEnv(2, **kw), "VBSHoverVectorEnv.__init__"),
    ]:
        with pytest.raises(UnknownArgumentError) as info:
            make(frameskip=1)
        assert isinstance(info.value, TypeError)
        assert str(info.value).startswith(f"{name}() got an unexpected keyword argument 'frameskip'")
        with pytest.raises(UnknownArgumentError, match=r"unexpected keyword argument 'target_dept'\. Did you mean 'target_depth'\?"):
            make(target_dept=3.0)


# -- goal-conditioned resets ------------------------------------------------------------------


def test_single_env_dives_to_the_reset_target():
    from vbs_gym.baselines import LQR

    env = VBSHoverEnv(sensor_noise=False)
    policy = LQR(env)
    obs, info = env.reset(seed=0, options={"target_depth": 30.0})
    assert env.target_depth == 30.0 and info["depth_error"] == pytest.approx(-30.0)
    policy.reset()
    depths = []
    for _ in range(1200):
        obs, _, terminated, truncated, info = env.step(policy(obs[None])[0])
        depths.append(info["depth"])
        assert not terminated
    assert truncated
    assert abs(np.mean(depths[-200:]) - 30.0) < 0.5, np.mean(depths[-200:])
    assert max(depths) < 35.0
    # the next reset without the option draws the configured target again
    env.reset()
    assert env.target_depth == 60.0


def test_reset_target_keeps_the_draws():
    """The target replaces the drawn one after the same draws: the rest of the episode's
    randomness (sensor noise and bias) is that of the same seed."""
    a, b = VBSHoverEnv(target_depth=(10.0, 60.0)), VBSHoverEnv(target_depth=(10.0, 60.0))
    a.reset(seed=4)
    b.reset(seed=4, options={"target_depth": 25.0})
    assert b.target_depth == 25.0 and a.target_depth != 25.0
    # same noise: the measured depth minus the true depth agrees
    oa, _, _, _, ia = a.step(GOOD)
    ob, _, _, _, ib = b.step(GOOD)
    assert_same(oa[1:], ob[1:])


def test_vector_env_per_environment_targets_with_a_mask():
    v = VBSHoverVectorEnv(4, autoreset_mode="disabled")
    v.reset(seed=0, options={"target_depth": 20.0})
    assert_same(v.target_depths, np.full(4, 20.0))
    v.reset(options={"target_depth": np.array([30.0, 31.0, 32.0, 33.0]), "reset_mask": np.array([1, 0, 1, 0], bool)})
    assert_same(v.target_depths, np.array([30.0, 20.0, 32.0, 20.0]))
    v.reset(options={"target_depth": [None, 41.0, float("nan"), 43.0]})
    assert v.target_depths[1] == 41.0 and v.target_depths[3] == 43.0
    assert v.target_depths[0] == v.target_depths[2] == 60.0  # drawn as configured
    # gym.make_vec passes the options through
    envs = gym.make_vec("VBSHover-v1", num_envs=2)
    envs.reset(seed=0, options={"target_depth": [15.0, 25.0]})
    assert_same(envs.unwrapped.target_depths, np.array([15.0, 25.0]))


def test_sb3_set_options_takes_target_depth():
    pytest.importorskip("stable_baselines3")
    from vbs_gym.sb3 import VBSVecEnv

    venv = VBSVecEnv(3)
    venv.set_options({"target_depth": 12.0})
    venv.reset()
    assert venv.get_attr("target_depth") == [12.0] * 3
    venv.set_options([{"target_depth": 10.0}, {}, {"target_depth": 30.0}])
    venv.reset()
    assert venv.get_attr("target_depth") == [10.0, 60.0, 30.0]
    venv.reset()  # options are used once
    assert venv.get_attr("target_depth") == [60.0] * 3
    venv.set_options({"target": 3.0})
    with pytest.raises(OptionError, match="target_depth"):
        venv.reset()


# -- episode length follows the parameters -----------------------------------------------------


def _episode_length(env, action):
    env.reset(seed=0)
    for t in range(1, 100_000):
        _, _, terminated, truncated, _ = env.step(action)
        if terminated or truncated:
            assert truncated and not terminated
            return t


def test_registered_horizon_follows_the_parameters():
    up = np.full(2, -1.0, np.float32)  # stay at the surface
    assert _episode_length(gym.make("VBSHover-v1", params={"episode": {"max_time": 2400}}), up) == 2400
    assert _episode_length(gym.make("VBSHover-v1", params={"episode": {"max_time": 50}}), up) == 50
    assert _episode_length(gym.make("VBSHover-v1"), up) == 1200
    # gym.make's own max_episode_steps still caps it (a TimeLimit)
    assert _episode_length(gym.make("VBSHover-v1", max_episode_steps=40), up) == 40
    assert _episode_length(gym.make("VBSBuoy-v1", params={"episode": {"max_time": 600}}), np.full(1, -1.0)) == 600
    # the vector env, native and Gymnasium's sync vectorisation
    for mode in ("vector_entry_point", "sync"):
        envs = gym.make_vec("VBSHover-v1", num_envs=2, vectorization_mode=mode, params={"episode": {"max_time": 70}})
        envs.reset(seed=0)
        flags = [envs.step(np.full((2, 2), -1.0, np.float32))[3].all() for _ in range(70)]
        assert flags == [False] * 69 + [True], mode
    assert VBSHoverVectorEnv(2, params={"episode": {"max_time": 2400}}).max_episode_steps == 2400


def test_env_checker_with_longer_episode():
    from gymnasium.utils.env_checker import check_env

    env = gym.make("VBSHover-v1", params={"episode": {"max_time": 2400}})
    check_env(env.unwrapped)
    assert env.unwrapped.max_episode_steps == 2400


# -- the SB3 adapter -----------------------------------------------------------------------------


def test_vbsvecenv_indices_autoreset_mode_and_ids():
    pytest.importorskip("stable_baselines3")
    from vbs_gym.sb3 import VBSVecEnv

    venv = VBSVecEnv(3, target_depth=(10.0, 60.0))
    venv.seed(0)
    venv.reset()
    depths = venv.venv.target_depths
    assert venv.get_attr("target_depth", indices=[2, 0]) == [depths[2], depths[0]]
    states = venv.env_method("state", indices=[1])
    assert len(states) == 1 and states[0].shape == (6,)
    new = np.array([0.0, 0.0, 0.0, 5.0, 0.0, 0.0])
    venv.env_method("set_state", new, indices=[1])
    assert venv.venv.state[1][3] == 5.0 and venv.venv.state[0][3] != 5.0
    with pytest.raises(OptionError, match="whole batch"):
        venv.set_attr("threads", 2, indices=[0])
    venv.set_attr("threads", 2, indices=[0, 1, 2])
    assert venv.get_attr("threads") == [2, 2, 2]
    with pytest.raises(OptionError, match="whole batch"):
        venv.env_method("close", indices=0)
    with pytest.raises(OptionError, match="same-step"):
        VBSVecEnv(2, autoreset_mode="same_step")
    sea = VBSVecEnv(2, env_id="VBSBuoySea-v1")
    assert sea.venv.config.base == "buoy_sea" and sea.observation_space.shape == (9,)
    sea.reset()
    sea.step(np.zeros((2, 1), np.float32))
    with pytest.raises(OptionError, match="env_id"):
        VBSVecEnv(2, env_id="CartPole-v1")


def test_vbsvecenv_is_success_at_episode_end():
    pytest.importorskip("stable_baselines3")
    from vbs_gym.baselines import LQR
    from vbs_gym.sb3 import VBSVecEnv

    # env 0 hovers at its 5 m target by LQR, env 1 stays at the surface (far from 5 m)
    venv = VBSVecEnv(2, target_depth=5.0, sensor_noise=False, max_episode_steps=400)
    policy = LQR(num_envs=2, target_depth=5.0, sensor_noise=False)
    obs = venv.reset()
    ended = None
    for _ in range(400):
        act = policy(obs)
        act[1] = -1.0
        obs, _, dones, infos = venv.step(act)
        if dones.any():
            ended = infos
            break
        assert all("is_success" not in i for i in infos)
    assert ended is not None and ended[0]["is_success"] is True and ended[1]["is_success"] is False
    # terminated (crushed): no success even if the depth is near the target
    crush = VBSVecEnv(1, params={"episode": {"crush_depth": 1.0}}, target_depth=0.9)
    crush.reset()
    for _ in range(300):
        _, _, dones, infos = crush.step(np.ones((1, 2), np.float32))
        if dones[0]:
            assert infos[0]["TimeLimit.truncated"] is False and infos[0]["is_success"] is False
            break
    else:
        pytest.fail("never terminated")


def test_evaluate_policy_with_vecmonitor():
    pytest.importorskip("stable_baselines3")
    from stable_baselines3.common.evaluation import evaluate_policy
    from stable_baselines3.common.vec_env import VecMonitor

    from vbs_gym.baselines import LQR
    from vbs_gym.sb3 import VBSVecEnv

    env = VecMonitor(VBSVecEnv(2, sensor_noise=False, max_episode_steps=50))
    mean, std = evaluate_policy(LQR(num_envs=2, sensor_noise=False), env, n_eval_episodes=2, warn=False)
    assert np.isfinite(mean)


# -- copy=False ----------------------------------------------------------------------------------


@pytest.mark.parametrize("mode", ["next_step", "same_step", "disabled"])
def test_vector_env_copy_false_reuses_buffers(mode):
    kw = dict(params={"episode": {"crush_depth": 1.2}}, target_depth=0.6, max_episode_steps=6, autoreset_mode=mode)
    fresh, views = VBSHoverVectorEnv(3, **kw), VBSHoverVectorEnv(3, copy=False, **kw)
    a, _ = fresh.reset(seed=1)
    b, info_b = views.reset(seed=1)
    assert_same(a, b)
    first_obs = b
    first_depth = info_b["depth"]
    rng = np.random.default_rng(0)
    for t in range(14):
        act = rng.uniform(-1, 1, (3, 2)).astype(np.float32)
        if mode == "disabled" and t in (6, 13):
            mask = np.ones(3, bool)
            r1, r2 = fresh.reset(options={"reset_mask": mask}), views.reset(options={"reset_mask": mask})
            assert_same(r1[0], r2[0])
            assert r2[0] is first_obs
            continue
        r1 = fresh.step(act)
        r2 = views.step(act)
        assert_same(r1[0], r2[0])
        assert_same(r1[1:4], r2[1:4])
        assert set(r1[4]) == set(r2[4])
        for k in r1[4]:
            if k not in ("final_obs", "final_info"):
                assert_same(r1[4][k], r2[4][k])
        assert r2[0] is first_obs and r2[4]["depth"] is first_depth  # the same buffers every step
    # with the default copy=True the arrays are independent from step to step
    o1 = fresh.step(np.zeros((3, 2)))[0]
    keep = o1.copy()
    o2 = fresh.step(np.ones((3, 2)))[0]
    assert o1 is not o2 and not np.shares_memory(o1, o2)
    assert_same(o1, keep)
    with pytest.raises(OptionError, match="copy"):
        VBSHoverVectorEnv(2, copy="no")


# -- fork safety ---------------------------------------------------------------------------------


def _wait_child(pid: int, timeout: float = 60.0) -> int:
    deadline = time.monotonic() + timeout
    while time.monotonic() < deadline:
        done, status = os.waitpid(pid, os.WNOHANG)
        if done:
            return os.waitstatus_to_exitcode(status)
        time.sleep(0.05)
    os.kill(pid, signal.SIGKILL)
    os.waitpid(pid, 0)
    pytest.fail("the forked child hung")


@pytest.mark.skipif(not hasattr(os, "fork"), reason="needs os.fork")
@pytest.mark.parametrize("kind", ["single", "vector"])
def test_env_created_before_fork_steps_in_the_child(kind):
    def make():
        if kind == "single":
            env = VBSHoverEnv()
            env._core.threads = 2  # the single env's core has the same pool
            return env, GOOD
        return VBSHoverVectorEnv(64, threads=2), np.tile(GOOD, (64, 1))

    env, action = make()
    ref, _ = make()
    for e in (env, ref):
        e.reset(seed=0)
        e.step(action)  # the pool has run in the parent
    expected = [ref.step(action)[0].copy() for _ in range(5)]
    pid = os.fork()
    if pid == 0:  # the child: step, compare with the reference, exit without pytest
        code = 1
        try:
            got = [env.step(action)[0].copy() for _ in range(5)]
            code = 0 if all(np.array_equal(g, e) for g, e in zip(got, expected)) else 3
        finally:
            os._exit(code)
    assert _wait_child(pid) == 0
    # and the parent's env is unharmed by the child
    assert all(np.array_equal(env.step(action)[0], e) for e in expected)


# -- torchrl's GymEnv ------------------------------------------------------------------------


def test_torchrl_gymenv_single_and_vector():
    pytest.importorskip("torchrl")
    from torchrl.envs import GymEnv
    from torchrl.envs.utils import check_env_specs

    env = GymEnv("VBSHover-v1")  # passes frameskip=1 and retries without it on our TypeError
    check_env_specs(env)
    td = env.rollout(5)
    assert td["next", "observation"].shape == (5, 14)
    env.close()
    venv = GymEnv("vbs_gym:VBSHover-v1", num_envs=2, max_episode_steps=3)  # AsyncVectorEnv: its spawned workers import vbs_gym by the id
    td = venv.rollout(8, break_when_any_done=False)
    assert td.batch_size == (2, 8) and td["next", "done"].any()
    venv.close()


# -- the command line ------------------------------------------------------------------------


def test_version(capsys):
    from vbs_gym.cli import main

    with pytest.raises(SystemExit) as info:
        main(["--version"])
    assert info.value.code == 0
    assert capsys.readouterr().out.strip() == f"vbs-gym {vbs_gym.__version__}"


@pytest.mark.parametrize(
    "argv,module,message",
    [
        (["eval", "--plots", "DIR", "--episodes", "1"], "matplotlib", "vbs-gym eval --plots needs matplotlib: pip install 'vbs-gym[plots]'"),
        (["reproduce", "--out", "DIR"], "matplotlib", "vbs-gym reproduce needs matplotlib: pip install 'vbs-gym[plots]'"),
        (["train", "--timesteps", "10"], "stable_baselines3", "vbs-gym train needs stable_baselines3: pip install 'vbs-gym[sb3]'"),
        (["train", "--timesteps", "10"], "yaml", "vbs-gym train needs yaml: pip install 'vbs-gym[sb3]'"),
        (["eval", "--policy", "m.zip"], "stable_baselines3", "vbs-gym eval --policy MODEL.zip needs stable_baselines3: pip install 'vbs-gym[sb3]'"),
        (["eval", "--policy", "mpc"], "osqp", "vbs-gym eval --policy mpc needs osqp: pip install 'vbs-gym[mpc]'"),
        (["front", "--plots", "DIR"], "matplotlib", "vbs-gym front --plots needs matplotlib: pip install 'vbs-gym[plots]'"),
        (["front", "--policy", "mpc"], "osqp", "vbs-gym front --policy mpc needs osqp: pip install 'vbs-gym[mpc]'"),
        (["bench", "--smoke"], "stable_baselines3", "vbs-gym bench (the sb3 kind) needs stable_baselines3: pip install 'vbs-gym[sb3]'"),
    ],
)
def test_missing_extra_is_one_line_before_running(argv, module, message, monkeypatch, tmp_path, capsys):
    from vbs_gym import cli

    argv = [str(tmp_path / "out") if a == "DIR" else a for a in argv]
    monkeypatch.setitem(sys.modules, module, None)  # `import module` fails
    ran = []
    monkeypatch.setattr(cli.COMMANDS[argv[0]], "run", lambda args: ran.append(args) or 0)
    assert cli.main(argv) == 2
    out = capsys.readouterr()
    assert out.err == message + "\n" and out.out == ""
    assert ran == []  # checked before the command ran
    assert not (tmp_path / "out").exists()


def test_missing_extra_in_a_subprocess(tmp_path):
    import subprocess

    code = "import sys; sys.modules['matplotlib'] = None; from vbs_gym.cli import main; sys.exit(main())"
    out = subprocess.run(
        [sys.executable, "-c", code, "eval", "--plots", str(tmp_path / "p"), "--episodes", "1"],
        capture_output=True, text=True, timeout=120, cwd=tmp_path,
    )
    assert out.returncode == 2
    assert out.stderr == "vbs-gym eval --plots needs matplotlib: pip install 'vbs-gym[plots]'\n"
    assert "Traceback" not in out.stderr and not (tmp_path / "p").exists()


def test_train_timesteps_round_up_to_one_rollout_and_the_bar_agrees(tmp_path, monkeypatch):
    pytest.importorskip("stable_baselines3")
    pytest.importorskip("tqdm")
    pytest.importorskip("rich")
    from stable_baselines3.common.callbacks import ProgressBarCallback

    from vbs_gym.tools import train

    assert train.rounded_timesteps("ppo", 100, 2, {"n_steps": 16}) == 128
    assert train.rounded_timesteps("ppo", 128, 2, {"n_steps": 16}) == 128
    assert train.rounded_timesteps("sac", 101, 4, {"train_freq": 1}) == 104
    assert train.rounded_timesteps("sac", 101, 4, {"train_freq": [2, "step"]}) == 104
    bars = []
    end = ProgressBarCallback._on_training_end

    def record(self):
        bars.append((self.pbar.total, self.pbar.n))
        end(self)

    monkeypatch.setattr(ProgressBarCallback, "_on_training_end", record)
    config = {
        "n_envs": 2, "n_steps": 16, "batch_size": 32, "n_epochs": 1, "policy": "MlpPolicy",
        "policy_kwargs": "dict(net_arch=[8])", "env_kwargs": {"max_episode_steps": 20},
    }
    run = train.train("ppo", config, timesteps=100, out=tmp_path, progress=True, tensorboard=False)
    assert run["timesteps"] == 128
    assert bars == [(128, 128)]


# -- the project's own documents ---------------------------------------------------------------


def _slug(heading: str) -> str:
    return re.sub(r"[^\w\- ]", "", heading.strip().lower()).replace(" ", "-")


def test_model_citations_resolve():
    model = (ROOT / "docs" / "model.md").read_text(encoding="utf-8")
    anchors = {_slug(line.lstrip("#")) for line in model.splitlines() if line.startswith("#")}
    sections = {int(m.group(1)) for m in re.finditer(r"^## (\d+)\. ", model, re.M)}
    files = [ROOT / "README.md", ROOT / "BENCHMARKS.md", *sorted((ROOT / "docs").rglob("*.md"))]
    files += sorted((ROOT / "bindings" / "python").rglob("*.py")) + sorted((ROOT / "tests").glob("*.py"))
    files += sorted((ROOT / "scripts").rglob("*.py")) + sorted((ROOT / "agents").rglob("*.md"))
    cited = 0
    for path in files:
        text = path.read_text(encoding="utf-8")
        for old in ("MODEL" + ".md", "shared" + "/"):  # the specification outside the project
            assert old not in text, (path, old)
        for m in re.finditer(r"model\.md#([\w\-]+)", text):
            assert m.group(1) in anchors, (path, m.group(1))
            cited += 1
        for m in re.finditer(r"docs/model\.md`*,? sections? (\d+)", text):
            assert int(m.group(1)) in sections, (path, m.group(0))
            cited += 1
    assert cited > 10
