"""`vbs-gym train --resume OUT`: a run killed mid-way (SIGKILL), or stopped with Ctrl-C,
continues from its last checkpoint and loses nothing: the step count, the curve, the
statistics, the replay buffer."""

from __future__ import annotations

import json
import os
import signal
import subprocess
import sys
import time
from pathlib import Path

import pytest

pytestmark = pytest.mark.slow  # trains, or runs other processes (make test-fast leaves it out)

pytest.importorskip("stable_baselines3")

VBS_GYM = [sys.executable, "-m", "vbs_gym", "train"]
ENV = dict(os.environ, OMP_NUM_THREADS="1")


def _start(out: Path, extra: list[str]) -> subprocess.Popen:
    return subprocess.Popen([*VBS_GYM, "--out", str(out), "--no-progress", "-v", "0", "--no-tensorboard", *extra],
                            stdout=subprocess.PIPE, stderr=subprocess.PIPE, text=True, env=ENV)


def _wait_for_checkpoint(proc: subprocess.Popen, out: Path, steps: int, timeout: float = 300) -> int:
    state = out / "checkpoints" / "latest" / "state.json"
    t0 = time.monotonic()
    while time.monotonic() - t0 < timeout:
        if state.is_file():
            try:
                done = json.loads(state.read_text())["timesteps"]
            except (ValueError, OSError):
                done = 0
            if done >= steps:
                return done
        assert proc.poll() is None, proc.communicate()
        time.sleep(0.1)
    raise AssertionError("no checkpoint came")


PPO = ["--config", "ppo_mlp_estimate", "--timesteps", "16384", "--n-envs", "8", "--seed", "3",
       "--hyperparams", "n_steps:64", "batch_size:256", "n_epochs:1", "eval_freq:2048", "eval_episodes:1",
       "checkpoint_freq:1024", "max_grad_norm:0.5"]


def test_killed_ppo_run_resumes_to_its_total(tmp_path):
    out = tmp_path / "run"
    proc = _start(out, PPO)
    at = _wait_for_checkpoint(proc, out, 4096)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    assert not (out / "run.json").exists()  # it did not finish
    done = subprocess.run([*VBS_GYM, "--resume", str(out), "--no-progress"], capture_output=True, text=True,
                          env=ENV, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    run = json.loads((out / "run.json").read_text())
    assert run["timesteps"] == 16384
    # The curve: one line per evaluation, every 2048 steps, none twice, none lost.
    steps = [json.loads(s)["timesteps"] for s in (out / "eval.jsonl").read_text().splitlines()]
    assert steps == sorted(set(steps)) and steps[0] == 2048 and steps[-1] == 16384, steps
    assert all(b - a <= 2048 for a, b in zip(steps, steps[1:])), steps
    assert at >= 4096
    from vbs_gym.evaluation.policies import load_sb3_model

    model = load_sb3_model(str(out / "model.zip"))
    assert model.num_timesteps == 16384 and (out / "vecnormalize.pkl").is_file()


def test_ctrl_c_writes_a_checkpoint_and_says_how_to_resume(tmp_path):
    out = tmp_path / "run"
    proc = _start(out, PPO)
    _wait_for_checkpoint(proc, out, 2048)
    proc.send_signal(signal.SIGINT)
    _, err = proc.communicate(timeout=120)
    assert proc.returncode == 130, err
    assert f"--resume {out}" in err
    state = json.loads((out / "checkpoints" / "latest" / "state.json").read_text())
    assert state["timesteps"] >= 2048 and (out / "checkpoints" / "latest" / "vecnormalize.pkl").is_file()


def test_sac_resume_keeps_the_replay_buffer(tmp_path):
    out = tmp_path / "sac"
    args = ["--algo", "sac", "--timesteps", "1600", "--n-envs", "4", "--seed", "1", "--eval-freq", "0",
            "--hyperparams", "learning_starts:200", "batch_size:32", "buffer_size:4000", "checkpoint_freq:400"]
    proc = _start(out, args)
    _wait_for_checkpoint(proc, out, 800)
    proc.send_signal(signal.SIGKILL)
    proc.wait()
    ck = out / "checkpoints" / "latest"
    assert (ck / "replay_buffer.pkl").is_file()
    saved = json.loads((ck / "state.json").read_text())["timesteps"]
    done = subprocess.run([*VBS_GYM, "--resume", str(out), "--no-progress"], capture_output=True, text=True,
                          env=ENV, timeout=600)
    assert done.returncode == 0, done.stderr[-3000:]
    from vbs_gym.evaluation.policies import load_sb3_model

    model = load_sb3_model(str(out / "model.zip"))
    assert model.num_timesteps == 1600
    # The buffer went on from the checkpoint's: the last checkpoint's buffer holds every step
    # since the start (4 environments per step), not only those after the resume.
    last = json.loads((ck / "state.json").read_text())["timesteps"]
    model.load_replay_buffer(str(ck / "replay_buffer.pkl"))
    held = model.replay_buffer.size() * 4
    assert last > saved and held > last - saved + 16 and held >= last - 16, (held, saved, last)


def test_resume_refuses_a_folder_that_is_not_a_run(tmp_path):
    proc = subprocess.run([*VBS_GYM, "--resume", str(tmp_path)], capture_output=True, text=True, env=ENV)
    assert proc.returncode == 2 and "run_args.json" in proc.stderr and proc.stderr.count("\n") == 1
