#!/usr/bin/env python
"""Train PPO with Ray RLlib (new API stack) on VBSHover-v1, the native vector env in each runner.

    .venv-rllib/bin/python -m vbs_gym.tools.train_rllib --iterations 2 --num-env-runners 2 --envs-per-runner 64 --json out.json

Needs the ``rllib`` extra (``ray[rllib]==2.61.0`` pins ``gymnasium==1.2.2``: ``make test-rllib``
builds ``.venv-rllib`` with it). Hyperparameters: ``agents/configs/rllib_ppo.yaml`` (the packaged
``vbs_gym/tools/configs/rllib_ppo.yaml``); the options below override it. Each env runner builds
``gym.make_vec(ENV, num_envs=E, vectorization_mode="vector_entry_point", **env_kwargs)``
(:mod:`vbs_gym.rllib`): one ``VBSHoverVectorEnv`` of E vehicles, one Rust call per step.

Writes OUT/checkpoint (``Algorithm.save_to_path``, every ``checkpoint_freq`` iterations and at
the end), OUT/policy.pt (the RL module's deterministic forward pass as TorchScript:
``vbs-gym eval --policy OUT/policy.pt``), OUT/progress.jsonl (one line per iteration) and, with
``--json FILE``, a summary. On a cluster (``ray job submit``, or ``--address``/``RAY_ADDRESS``)
it joins the running Ray instead of starting a local one; only ``--num-env-runners`` changes.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import sys
import time
from pathlib import Path
from typing import Any


def _default_config() -> Path:
    from .config_files import CONFIG_DIR

    return CONFIG_DIR / "rllib_ppo.yaml"


def _num(x: Any) -> float | None:
    try:
        x = float(x)
    except (TypeError, ValueError):
        return None
    return x if math.isfinite(x) else None


def _parse(argv: list[str] | None) -> argparse.Namespace:
    p = argparse.ArgumentParser(description=__doc__.split("\n\n")[0], formatter_class=argparse.RawDescriptionHelpFormatter)
    p.add_argument("--config", default=None, help="hyperparameter YAML (default: the packaged configs/rllib_ppo.yaml)")
    p.add_argument("--env", default="VBSHover-v1", help="env id, a key of the YAML (default VBSHover-v1)")
    p.add_argument("--iterations", type=int, default=None, help="training iterations (algo.train() calls)")
    p.add_argument("--num-env-runners", type=int, default=None, help="remote env runners (Ray actors)")
    p.add_argument("--envs-per-runner", type=int, default=None, help="vehicles in each runner's native vector env")
    p.add_argument("--train-batch-size", type=int, default=None, help="env steps per iteration, all runners")
    p.add_argument("--minibatch-size", type=int, default=None)
    p.add_argument("--num-epochs", type=int, default=None)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--out", default="runs/rllib", help="checkpoints, policy.pt, progress.jsonl (default runs/rllib)")
    p.add_argument("--json", default=None, help="write the run's summary to this file")
    p.add_argument("--num-cpus", type=int, default=None,
                   help="CPUs of the local Ray instance (default: max(2, runners)); ignored on a cluster")
    p.add_argument("--address", default=None,
                   help="join a running Ray cluster (default: RAY_ADDRESS if set, else a local instance)")
    p.add_argument("--no-export", action="store_true", help="skip writing OUT/policy.pt")
    return p.parse_args(argv)


def _runner_fractions(er: dict, steps: float, runners: int, envs: int) -> dict[str, float | None]:
    """Shares of a runner's sample() time: the env's step (the native batch and RLlib's
    DictInfoToList), the RL module's forward pass, from RLlib's own timers (means per call)."""
    sample_s = _num(er.get("sample"))
    step_s = _num(er.get("env_step_timer"))
    infer_s = _num(er.get("rlmodule_inference_timer"))
    if not sample_s or not steps:
        return {"env_step_fraction": None, "inference_fraction": None}
    vector_steps = steps / max(runners, 1) / envs  # vector steps per runner per sample() call
    return {
        "env_step_fraction": None if step_s is None else step_s * vector_steps / sample_s,
        "inference_fraction": None if infer_s is None else infer_s * vector_steps / sample_s,
    }


def main(argv: list[str] | None = None) -> int:
    args = _parse(argv)
    import yaml

    with open(args.config or _default_config()) as f:
        cfg = yaml.safe_load(f)[args.env]
    runners = args.num_env_runners if args.num_env_runners is not None else int(cfg["num_env_runners"])
    envs = args.envs_per_runner if args.envs_per_runner is not None else int(cfg["num_envs_per_env_runner"])
    iterations = args.iterations if args.iterations is not None else int(cfg["iterations"])
    batch = args.train_batch_size or int(cfg["train_batch_size"])
    minibatch = min(args.minibatch_size or int(cfg["minibatch_size"]), batch)
    epochs = args.num_epochs or int(cfg["num_epochs"])
    env_kwargs = {k: (tuple(v) if isinstance(v, list) else v) for k, v in (cfg.get("env_kwargs") or {}).items()}

    import ray
    from ray.rllib.core.rl_module.default_model_config import DefaultModelConfig

    from vbs_gym import rllib as vbs_rllib

    address = args.address or os.environ.get("RAY_ADDRESS")
    if address:
        ray.init(address=address, log_to_driver=False)
    else:
        ray.init(num_cpus=args.num_cpus or max(2, runners), include_dashboard=False, log_to_driver=False)

    config = (
        vbs_rllib.ppo_config(args.env, num_env_runners=runners, num_envs_per_env_runner=envs, **env_kwargs)
        .training(
            train_batch_size_per_learner=batch,
            minibatch_size=minibatch,
            num_epochs=epochs,
            lr=float(cfg["lr"]),
            gamma=float(cfg["gamma"]),
            lambda_=float(cfg["lambda"]),
            clip_param=float(cfg["clip_param"]),
            vf_clip_param=float(cfg["vf_clip_param"]),
            entropy_coeff=float(cfg["entropy_coeff"]),
            vf_loss_coeff=float(cfg["vf_loss_coeff"]),
            grad_clip=float(cfg["grad_clip"]),
        )
        .rl_module(model_config=DefaultModelConfig(
            fcnet_hiddens=list(cfg["hidden"]), fcnet_activation=cfg.get("activation", "tanh"),
        ))
        .debugging(seed=args.seed)
    )
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    t0 = time.perf_counter()
    algo = config.build_algo()
    build_s = time.perf_counter() - t0
    vec_names = vbs_rllib.vector_env_class_names(algo)
    print(f"{runners} env runner(s) x {envs} envs of {sorted(set(vec_names))} (built in {build_s:.1f} s)", flush=True)

    ckpt_freq = int(cfg.get("checkpoint_freq", 10))
    checkpoint = str((out / "checkpoint").resolve())
    train_s = 0.0
    sample_s_total = 0.0
    last: dict = {}
    return_mean = None
    fractions: dict = {}
    with open(out / "progress.jsonl", "w") as progress:
        for it in range(1, iterations + 1):
            t = time.perf_counter()
            result = algo.train()
            dt = time.perf_counter() - t
            train_s += dt
            er = result.get("env_runners", {})
            steps = float(er.get("num_env_steps_sampled") or 0.0)
            sample_s = _num(result.get("timers", {}).get("env_runner_sampling_timer"))
            sample_s_total += sample_s or 0.0
            r = _num(er.get("episode_return_mean"))
            return_mean = r if r is not None else return_mean
            fractions = _runner_fractions(er, steps, runners, envs)
            row = {
                "iteration": it,
                "num_env_steps_sampled": steps,
                "num_env_steps_sampled_lifetime": _num(er.get("num_env_steps_sampled_lifetime")),
                "episode_return_mean": r,
                "num_episodes_lifetime": _num(er.get("num_episodes_lifetime")),
                "env_steps_per_s": steps / dt if dt else None,
                "sampling_env_steps_per_s": steps / sample_s if sample_s else None,
                "time_s": dt,
                **fractions,
            }
            progress.write(json.dumps(row) + "\n")
            progress.flush()
            env_pct = "-" if fractions["env_step_fraction"] is None else f"{100 * fractions['env_step_fraction']:.0f} %"
            print(
                f"iter {it:4d}  steps {steps:7.0f} (total {row['num_env_steps_sampled_lifetime'] or 0:9.0f})  "
                f"return_mean {'-' if r is None else f'{r:9.1f}'}  steps/s {row['env_steps_per_s']:7.0f} "
                f"(sampling {row['sampling_env_steps_per_s'] or 0:7.0f}; env {env_pct} of runner time)",
                flush=True,
            )
            last = row
            if it % ckpt_freq == 0 or it == iterations:
                algo.save_to_path(checkpoint)
    policy_path = None
    if not args.no_export:
        module = algo.get_module()
        policy_path = vbs_rllib.export_torchscript(
            module, str(out / "policy.pt"), int(module.observation_space.shape[0])
        )
    total_steps = last.get("num_env_steps_sampled_lifetime") or 0.0
    import gymnasium
    import torch

    summary = {
        "env": args.env,
        "iterations": iterations,
        "num_env_runners": runners,
        "num_envs_per_env_runner": envs,
        "vector_env": sorted(set(vec_names))[0] if len(set(vec_names)) == 1 else sorted(set(vec_names)),
        "vector_env_per_runner": vec_names,
        "num_env_steps_sampled": total_steps,
        "episode_return_mean": return_mean,
        "num_episodes": last.get("num_episodes_lifetime"),
        "env_steps_per_s": total_steps / train_s if train_s else None,
        "sampling_env_steps_per_s": total_steps / sample_s_total if sample_s_total else None,
        **fractions,
        "train_batch_size": batch,
        "env_kwargs": {k: list(v) if isinstance(v, tuple) else v for k, v in env_kwargs.items()},
        "train_time_s": train_s,
        "build_time_s": build_s,
        "checkpoint": checkpoint,
        "policy": policy_path,
        "versions": {"ray": ray.__version__, "gymnasium": gymnasium.__version__, "torch": torch.__version__},
    }
    if policy_path:
        print(f"policy: {policy_path} (vbs-gym eval --policy {policy_path}); checkpoint: {checkpoint}")
    if args.json:
        with open(args.json, "w") as f:
            json.dump(summary, f, indent=2)
            f.write("\n")
    algo.stop()
    ray.shutdown()
    return 0


if __name__ == "__main__":
    sys.exit(main())
