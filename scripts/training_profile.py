"""Where training time goes: SB3 PPO (the shipped policy's config) and torchrl PPO, each on the
native batch, split into env stepping, policy inference (with the rest of the rollout loop) and
the update, by wall-clock timers wrapped around the libraries' own methods:

- SB3: ``VBSVecEnv.step_wait`` (the env), ``OnPolicyAlgorithm.collect_rollouts`` (the rollout:
  env + inference + buffer), ``PPO.train`` (the update: minibatches, backward, optimiser).
- torchrl: ``GymWrapper._step`` and ``_reset`` (the env, with torchrl's NumPy-to-tensor
  conversion), ``Collector.rollout`` (the rollout), the rest of the training loop (GAE, the
  replay buffer, ``ClipPPOLoss``, backward, optimiser) as the update.

Each run is short (a few rollouts) and is made at the default physics step and at the old 0.1 s,
so the end-to-end effect of the env's speed shows beside its share. Evaluation callbacks and
TensorBoard are off. Timings move with the machine's load: compare within one run.

    .venv/bin/python scripts/training_profile.py [--rollouts N] [--json FILE]
"""

from __future__ import annotations

import argparse
import contextlib
import json
import sys
import tempfile
import time
from collections import defaultdict

TIMES: dict[str, float] = defaultdict(float)


def timed(cls, name: str, key: str):
    """Wrap ``cls.name`` so that its wall time adds up in TIMES[key]; returns the undo."""
    original = getattr(cls, name)

    def wrapper(*args, **kwargs):
        t0 = time.perf_counter()
        try:
            return original(*args, **kwargs)
        finally:
            TIMES[key] += time.perf_counter() - t0

    setattr(cls, name, wrapper)
    return lambda: setattr(cls, name, original)


def physics(step: float) -> dict:
    return {"params": {"timing": {"physics_step": step}}}


def sb3_run(rollouts: int, step: float) -> dict:
    from stable_baselines3 import PPO
    from stable_baselines3.common.on_policy_algorithm import OnPolicyAlgorithm

    from vbs_gym.sb3 import VBSVecEnv
    from vbs_gym.tools import train as sb3_train

    cfg = sb3_train.load_config(sb3_train.default_config("ppo_mlp_estimate"))
    cfg["env_kwargs"] = {**(cfg.get("env_kwargs") or {}), **physics(step)}
    steps = rollouts * int(cfg["n_envs"]) * int(cfg["n_steps"])
    TIMES.clear()
    undo = [
        timed(VBSVecEnv, "step_wait", "env"),
        timed(OnPolicyAlgorithm, "collect_rollouts", "rollout"),
        timed(PPO, "train", "update"),
    ]
    try:
        with tempfile.TemporaryDirectory() as out:
            t0 = time.perf_counter()
            sb3_train.train("ppo", cfg, timesteps=steps, out=out, tensorboard=False, eval_freq=10**12)
            wall = time.perf_counter() - t0
    finally:
        for u in undo:
            u()
    return split("SB3 PPO (ppo_mlp_estimate.yaml)", step, steps, wall, dict(TIMES))


def torchrl_run(rollouts: int, step: float) -> dict:
    import yaml
    from torchrl.envs.libs.gym import GymWrapper

    from vbs_gym.tools import train_torchrl as trl

    from vbs_gym.tools.train import default_config

    with open(default_config("torchrl_ppo_mlp")) as f:
        cfg = yaml.safe_load(f)
    hp = cfg["VBSHover-v1"]
    hp["env_kwargs"] = {**(hp.get("env_kwargs") or {}), **physics(step)}
    cfg.get("vbs-gym", {}).pop("eval_freq", None)
    hp["eval_freq"] = 0
    steps = rollouts * int(float(hp["frames_per_batch"]))
    TIMES.clear()
    undo = [
        timed(GymWrapper, "_step", "env"),
        timed(GymWrapper, "_reset", "env"),
        timed(trl.Collector, "rollout", "rollout"),
    ]
    try:
        with tempfile.TemporaryDirectory() as out:
            path = f"{out}/config.yaml"
            with open(path, "w") as f:
                yaml.safe_dump(cfg, f)
            t0 = time.perf_counter()
            with contextlib.redirect_stdout(sys.stderr):
                trl.train(path, timesteps=steps, out=out)
            wall = time.perf_counter() - t0
    finally:
        for u in undo:
            u()
    times = dict(TIMES)
    # The update is everything of the loop that is not the rollout (GAE, buffer, loss, optimiser).
    times["update"] = max(0.0, wall - times.get("rollout", 0.0))
    return split("torchrl PPO (torchrl_ppo_mlp.yaml)", step, steps, wall, times)


def split(name: str, step: float, steps: int, wall: float, t: dict) -> dict:
    env, rollout, update = t.get("env", 0.0), t.get("rollout", 0.0), t.get("update", 0.0)
    inference = max(0.0, rollout - env)
    other = max(0.0, wall - rollout - update)
    return {
        "trainer": name,
        "physics_step_s": step,
        "env_steps": steps,
        "wall_s": wall,
        # Over the training loop (rollouts and updates): setup (model, buffers) is "other".
        "steps_per_s": steps / max(rollout + update, 1e-9),
        "env_s": env,
        "inference_s": inference,
        "update_s": update,
        "other_s": other,
    }


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--rollouts", type=int, default=4, help="rollouts (collections) per run")
    ap.add_argument("--json", help="write the rows here")
    args = ap.parse_args(argv)
    rows = []
    for run in (sb3_run, torchrl_run):
        run(1, 0.2)  # warm-up: imports, first-call costs; discarded
        for step in (0.2, 0.1):
            rows.append(run(args.rollouts, step))
            r = rows[-1]
            print(f"{r['trainer']} at {step} s: {r['steps_per_s']:.0f} steps/s", file=sys.stderr)
    print("| trainer | physics step (s) | env steps | wall (s) | training steps/s | env | inference + rollout loop | update | setup and other |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        w = r["wall_s"]
        pct = lambda k: f"{r[k]:.1f} s ({100 * r[k] / w:.0f} %)"  # noqa: E731
        print(
            f"| {r['trainer']} | {r['physics_step_s']} | {r['env_steps']} | {w:.1f} | {r['steps_per_s']:.0f} | "
            f"{pct('env_s')} | {pct('inference_s')} | {pct('update_s')} | {pct('other_s')} |"
        )
    if args.json:
        with open(args.json, "w") as f:
            json.dump(rows, f, indent=1)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
