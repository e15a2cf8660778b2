"""``vbs-gym bench-train``: training throughput of each backend on the same config, seeds and
cores, and where the time goes.

    vbs-gym bench-train                         # PPO (ppo_mlp_estimate) and SAC (sac_mlp), SB3 and SBX
    vbs-gym bench-train --ppo-steps 524288 --json target/bench_train.json

Each run is :func:`vbs_gym.tools.train.train` itself (the shipped config, its VecNormalize, its
staggered starts; evaluation, checkpoints and TensorBoard off), timed by two probes that change
nothing it computes: a VecEnv wrapper around the :class:`~vbs_gym.sb3.VBSVecEnv` (the
environment: stepping, the same-step reset, the info rows) and a callback at each rollout's
start and end. Their split of the wall time:

- ``env``: inside the VBSVecEnv;
- ``rollout_other``: the rest of the collection: the policy's forward pass and sampling, the
  VecNormalize and VecMonitor wrappers, the buffer;
- ``update``: between a rollout's end and the next one's start (the gradient steps).

The first ``--warmup`` rollouts of each run (JAX compiles its functions in the first) are left
out of the rates: a run trains ``warmup + measured`` rollouts and the figures are those of the
measured ones. torchrl's PPO (``torchrl_ppo_mlp``) is timed whole, with its warm-up.
Timings are noisy on a shared machine: compare the ratios of one run.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import tempfile
import time
from typing import Any

HELP = "training env-steps/s of SB3, SBX and torchrl on the shipped configs, and the split of the time"

#: (label, backend, algorithm, config) of the runs, in the order of the table.
RUNS = (
    ("SB3 PPO", "sb3", "ppo", "ppo_mlp_estimate"),
    ("SBX PPO", "sbx", "ppo", "ppo_mlp_estimate"),
    ("torchrl PPO", "torchrl", "ppo", "torchrl_ppo_mlp"),
    ("SB3 SAC", "sb3", "sac", "sac_mlp"),
    ("SBX SAC", "sbx", "sac", "sac_mlp"),
    ("SBX CrossQ", "sbx", "crossq", "sac_mlp"),
)


def _probes():
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class EnvTimer(VecEnvWrapper):
        """Accumulates the wall time spent in the wrapped VecEnv's reset and step."""

        def __init__(self, venv):
            super().__init__(venv)
            self.seconds = 0.0

        def reset(self):
            t0 = time.perf_counter()
            obs = self.venv.reset()
            self.seconds += time.perf_counter() - t0
            return obs

        def step_wait(self):
            t0 = time.perf_counter()
            out = self.venv.step_wait()
            self.seconds += time.perf_counter() - t0
            return out

    class PhaseTimer(BaseCallback):
        """Wall time of each rollout and of the update after it, and the env time in each
        rollout, from rollout ``warmup`` on."""

        def __init__(self, env_timer: list, warmup: int):
            super().__init__(0)
            self.env_timer = env_timer
            self.warmup = int(warmup)
            self.rollouts = 0
            self.rollout_s = self.update_s = self.env_s = 0.0
            self.steps = 0
            self._t = self._env0 = None
            self._last_end = None
            self._steps0 = 0

        def _on_rollout_start(self) -> None:
            now = time.perf_counter()
            if self._last_end is not None and self.rollouts > self.warmup:
                self.update_s += now - self._last_end
            self._t, self._env0, self._steps0 = now, self.env_timer[0].seconds, self.num_timesteps

        def _on_rollout_end(self) -> None:
            now = time.perf_counter()
            self.rollouts += 1
            if self.rollouts > self.warmup:
                self.rollout_s += now - self._t
                self.env_s += self.env_timer[0].seconds - self._env0
                self.steps += self.num_timesteps - self._steps0
            self._last_end = now

        def _on_step(self) -> bool:
            return True

        def _on_training_end(self) -> None:
            if self._last_end is not None and self.rollouts > self.warmup:
                self.update_s += time.perf_counter() - self._last_end

    return EnvTimer, PhaseTimer


def measure_sb3(backend: str, algo: str, config: str, rollouts: int, warmup: int, seed: int, threads: int,
                hyperparams: dict[str, Any] | None = None) -> dict[str, Any]:
    """One SB3-API run (SB3 or SBX) of ``warmup + rollouts`` rollouts; its rates and split."""
    from . import config_files
    from .train import load_config, train

    EnvTimer, PhaseTimer = _probes()
    path = config_files.find(config)
    hp = load_config(path)
    hp.update(hyperparams or {})
    n = int(hp.get("n_envs", 1))
    if algo == "ppo":
        per_rollout = n * int(hp.get("n_steps", 2048))
    else:
        per_rollout = n * int(hp.get("train_freq", 1))
        # The measured rollouts come after the replay buffer's warm-up, so that every one trains.
        warmup = max(warmup, -(-int(float(hp.get("learning_starts", 100))) // per_rollout) + 1)
    timer: list = []

    def wrap(venv):
        timer.append(EnvTimer(venv))
        return timer[0]

    phases = PhaseTimer(timer, warmup)
    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        train(algo, hp, timesteps=(warmup + rollouts) * per_rollout, out=out, seed=seed, tensorboard=False,
              threads=threads, verbose=0, eval_freq=0, backend=backend, callbacks=[phases], wrap_env=wrap)
        wall = time.perf_counter() - t0
    measured = phases.rollout_s + phases.update_s
    return {
        "steps": phases.steps,
        "measured_s": round(measured, 3),
        "steps_per_s": phases.steps / measured if measured else None,
        "env_s": round(phases.env_s, 3),
        "rollout_other_s": round(phases.rollout_s - phases.env_s, 3),
        "update_s": round(phases.update_s, 3),
        "warmup_rollouts": warmup,
        "wall_s_with_warmup": round(wall, 2),
        "n_envs": n,
    }


def measure_torchrl(config: str, frames: int, seed: int, threads: int) -> dict[str, Any]:
    """One torchrl PPO run of ``frames`` frames, timed whole (eval off)."""
    from . import config_files
    from .train_torchrl import train as train_torchrl

    with tempfile.TemporaryDirectory() as out:
        t0 = time.perf_counter()
        run = train_torchrl(os.fspath(config_files.find(config)), timesteps=frames, out=out, seed=seed,
                            threads=threads, eval_freq=0)
        wall = time.perf_counter() - t0
    return {"steps": run["timesteps"], "measured_s": round(wall, 3), "steps_per_s": run["timesteps"] / wall,
            "env_s": None, "rollout_other_s": None, "update_s": None, "warmup_rollouts": 0,
            "wall_s_with_warmup": round(wall, 2)}


def table(rows: list[dict[str, Any]]) -> str:
    head = f"{'run':<12} {'config':<17} {'steps':>8} {'env-steps/s':>11} {'x SB3':>6} {'env':>6} {'policy+':>8} {'update':>7}"
    lines = [head, "-" * len(head)]
    base = {r["algo_family"]: r["steps_per_s"] for r in rows if r["backend"] == "sb3" and r["steps_per_s"]}
    for r in rows:
        tot = r["measured_s"] or 1.0
        frac = lambda k: "-" if r[k] is None else f"{100 * r[k] / tot:.0f} %"  # noqa: E731
        ratio = r["steps_per_s"] / base[r["algo_family"]] if r["algo_family"] in base else None
        lines.append(
            f"{r['label']:<12} {r['config']:<17} {r['steps']:>8} {r['steps_per_s']:>11.0f} "
            f"{'-' if ratio is None else f'{ratio:.2f}':>6} {frac('env_s'):>6} {frac('rollout_other_s'):>8} "
            f"{frac('update_s'):>7}"
        )
    lines.append("env: inside VBSVecEnv; policy+: the rest of the collection (policy, wrappers, buffer); "
                 "update: the gradient steps. x SB3: against SB3's same algorithm (SAC for CrossQ).")
    return "\n".join(lines)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--runs", default=",".join(label.replace(" ", "-").lower() for label, *_ in RUNS),
                   help="which runs, comma-separated (default: all): " + ", ".join(
                       label.replace(" ", "-").lower() for label, *_ in RUNS))
    p.add_argument("--ppo-rollouts", type=int, default=16, help="measured PPO rollouts (16384 steps each; default 16)")
    p.add_argument("--sac-rollouts", type=int, default=1500, help="measured SAC/CrossQ rollouts (one batch step of "
                   "16 environments and its gradient step each; default 1500)")
    p.add_argument("--warmup", type=int, default=1, help="rollouts left out of the rates (default 1)")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--threads", type=int, default=1, help="torch / XLA threads (default 1)")
    p.add_argument("--json", default=None, metavar="PATH", help="also write the results as JSON")


def run(args: argparse.Namespace) -> int:
    from .._core import OptionError
    from .trainer_common import check_counts

    check_counts(ppo_rollouts=args.ppo_rollouts, sac_rollouts=args.sac_rollouts, threads=args.threads)
    known = {label.replace(" ", "-").lower(): (label, b, a, c) for label, b, a, c in RUNS}
    wanted = [w.strip() for w in args.runs.split(",") if w.strip()]
    unknown = [w for w in wanted if w not in known]
    if unknown:
        raise OptionError(f"--runs: unknown {unknown}; the runs are {', '.join(known)}")
    rows = []
    for key in wanted:
        label, backend, algo, config = known[key]
        print(f"[bench-train] {label} ({config}) ...", file=sys.stderr, flush=True)
        if backend == "torchrl":
            r = measure_torchrl(config, (args.warmup + args.ppo_rollouts) * 16384, args.seed, args.threads)
        else:
            rollouts = args.ppo_rollouts if algo == "ppo" else args.sac_rollouts
            r = measure_sb3(backend, algo, config, rollouts, args.warmup, args.seed, args.threads)
        rows.append({"label": label, "backend": backend, "algo": algo, "config": config,
                     "algo_family": "ppo" if algo == "ppo" else "sac", **r})
    print(table(rows))
    if args.json:
        import platform

        meta = {"machine": platform.machine(), "cpus": os.cpu_count(), "python": sys.version.split()[0],
                "threads": args.threads, "seed": args.seed}
        with open(args.json, "w", encoding="utf-8") as f:
            json.dump({"meta": meta, "runs": rows}, f, indent=2)
            f.write("\n")
    return 0
