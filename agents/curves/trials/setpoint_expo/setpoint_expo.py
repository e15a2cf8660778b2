"""Experiment: heave/trim set-points through an odd power ("expo") map, fine near neutral.

    python agents/curves/trials/setpoint_expo/setpoint_expo.py train --out DIR [--exponent 3]
    python agents/curves/trials/setpoint_expo/setpoint_expo.py eval --out DIR

The policy's action a in [-1, 1]^2 becomes the heave and trim set-points of a
``VBSVecEnv(action_mode="heave_trim")`` as sign(a) |a|^p. The hover ballast is within a few grams
of neutral at every depth, so with p = 3 the Gaussian exploration noise of PPO (std about 0.17
in action units, late in training) moves the set-points by about 1.6 sigma^3 x 2.5 kg = 0.02 kg
near the hover, inside the ballast loop's 0.03 kg dead band: the pumps can rest while the policy
explores, and holding still has a gradient. |a| = 1 is still the whole tank.

Training reproduces vbs_gym.tools.train with agents/configs/ppo_mlp.yaml (wrapper order:
VBSVecEnv -> VecMonitor -> StaggeredReset -> Expo -> VecNormalize). Stateless, so the
observation is the env's own.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

os.environ.setdefault("OMP_NUM_THREADS", "1")
os.environ.setdefault("MKL_NUM_THREADS", "1")
os.environ.setdefault("OPENBLAS_NUM_THREADS", "1")

import numpy as np

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", ".."))
CONFIG = os.path.join(REPO, "agents", "configs", "ppo_mlp.yaml")

# The evaluation helpers (VecNormalize statistics, the pump-on fraction, the table) are the
# set-point-delta trial's, beside this one.
sys.path.insert(0, os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "setpoint_delta"))
from setpoint_delta import fmt_rows, load_stats, normalizer, run_eval  # noqa: E402


def expo(a: np.ndarray, p: float) -> np.ndarray:
    a = np.clip(np.asarray(a, dtype=np.float64), -1.0, 1.0)
    return np.sign(a) * np.abs(a) ** p


def make_wrapper():
    from stable_baselines3.common.vec_env import VecEnvWrapper

    class Expo(VecEnvWrapper):
        def __init__(self, venv, p: float):
            super().__init__(venv)
            self.p = float(p)

        def reset(self):
            return self.venv.reset()

        def step_async(self, actions):
            self.venv.step_async(expo(actions, self.p).astype(np.float32))

        def step_wait(self):
            return self.venv.step_wait()

    return Expo


# Evaluation policies (vbs_gym.evaluate's callable protocol: a class taking the env, with act/reset)


def expo_policy_class(model, norm, p):
    """A batched policy for vbs_gym.evaluate (the env is in heave_trim mode)."""

    class ExpoPolicy:
        def __init__(self, envs):
            pass

        def reset(self, mask):
            pass

        def act(self, obs):
            a, _ = model.predict(norm(obs.astype(np.float32)), deterministic=True)
            return expo(a, p).astype(np.float32)

    ExpoPolicy.__name__ = "setpoint_expo"
    return ExpoPolicy


# ---------------------------------------------------------------------------------------------


def train(args):
    import torch
    from stable_baselines3 import PPO
    from stable_baselines3.common.callbacks import BaseCallback
    from stable_baselines3.common.logger import configure
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from vbs_gym.sb3 import VBSVecEnv
    from vbs_gym.tools.train import _normalize_kwargs, _policy_kwargs, _schedule, _wrappers, load_config, rounded_timesteps

    torch.set_num_threads(1)
    out = args.out
    os.makedirs(out, exist_ok=True)
    hp = load_config(CONFIG)
    seed = args.seed
    set_random_seed(seed)
    n = int(hp["n_envs"])
    env_kwargs = dict(hp["env_kwargs"])
    env_kwargs["target_depth"] = tuple(env_kwargs["target_depth"])
    gamma = float(hp["gamma"])

    _, StaggeredReset = _wrappers()
    Expo = make_wrapper()
    venv = VBSVecEnv(n, **env_kwargs)
    venv.seed(seed)
    horizon = int(venv.venv.max_episode_steps)
    env = VecMonitor(venv)
    if hp.get("stagger"):
        env = StaggeredReset(env, horizon, seed=seed)
    env = Expo(env, args.exponent)
    norm_kw = _normalize_kwargs(hp.get("normalize"), gamma)
    env = VecNormalize(env, **norm_kw)

    ours = {"env_kwargs", "termination_penalty", "stagger", "eval_freq", "eval_episodes", "eval_scenarios",
            "checkpoint_freq", "n_envs", "n_timesteps", "policy", "normalize", "policy_kwargs"}
    kwargs = {k: v for k, v in hp.items() if k not in ours}
    for k in ("learning_rate", "clip_range"):
        if k in kwargs:
            kwargs[k] = _schedule(kwargs[k])
    for k in ("n_steps", "batch_size", "n_epochs"):
        kwargs[k] = int(float(kwargs[k]))
    model = PPO("MlpPolicy", env, seed=seed, device="cpu", verbose=1,
                policy_kwargs=_policy_kwargs(hp.get("policy_kwargs")), **kwargs)
    model.set_logger(configure(os.path.join(out, "sb3_log"), ["stdout", "csv"]))
    total = rounded_timesteps("ppo", int(float(args.timesteps or hp["n_timesteps"])), n, kwargs)
    log = open(os.path.join(out, "progress.log"), "a", buffering=1)
    print(f"config {json.dumps({'exponent': args.exponent, 'seed': seed, 'total': total, 'hp': {k: str(v) for k, v in hp.items()}})}", file=log)

    t0 = time.perf_counter()
    deadline = t0 + args.max_wall if args.max_wall else None

    class CB(BaseCallback):
        def __init__(self):
            super().__init__(0)
            self.next_at = args.eval_freq

        def evaluate_now(self):
            norm = normalizer(env)
            cls = expo_policy_class(self.model, norm, args.exponent)
            te = time.perf_counter()
            rows = run_eval([("expo", cls, {"action_mode": "heave_trim"})], ["nominal", "targets_10_60"], 16, 10_000)
            line = {"timesteps": int(self.num_timesteps), "wall_s": round(time.perf_counter() - t0, 1),
                    "eval_s": round(time.perf_counter() - te, 1)}
            for r in rows:
                for m in ("depth_rmse_m", "energy_wh", "success_rate", "pump_on_hover", "mean_return"):
                    line[f"{r['scenario']}/{m}"] = r[m]
            with open(os.path.join(out, "eval.jsonl"), "a") as f:
                f.write(json.dumps(line) + "\n")
            print("[eval] " + json.dumps(line), file=log)

        def _on_step(self):
            if self.num_timesteps >= self.next_at:
                self.next_at += args.eval_freq
                self.evaluate_now()
            if deadline is not None and time.perf_counter() > deadline:
                print(f"[stop] wall limit at {self.num_timesteps} steps", file=log)
                return False
            return True

        def _on_rollout_end(self):
            ep = [e["r"] for e in self.model.ep_info_buffer] if self.model.ep_info_buffer else []
            print(f"[roll] {self.num_timesteps} steps, {time.perf_counter() - t0:.0f} s, "
                  f"ep_rew_mean {np.mean(ep) if ep else float('nan'):.1f}", file=log)

    cb = CB()
    model.learn(total, callback=cb)
    wall = time.perf_counter() - t0
    model.save(os.path.join(out, "model.zip"))
    env.save(os.path.join(out, "vecnormalize.pkl"))
    cb.evaluate_now()
    run = {"seed": seed, "exponent": args.exponent, "timesteps": int(model.num_timesteps),
           "requested": total, "wall_s": round(wall, 1), "command": " ".join(sys.argv)}
    with open(os.path.join(out, "run.json"), "w") as f:
        json.dump(run, f, indent=2)
    print("[done] " + json.dumps(run), file=log)


def evaluate_final(args):
    import torch
    from stable_baselines3 import PPO

    torch.set_num_threads(1)
    pols = []
    for d in args.out.split(","):
        run = json.load(open(os.path.join(d, "run.json")))
        model = PPO.load(os.path.join(d, "model.zip"), device="cpu")
        norm = normalizer(load_stats(os.path.join(d, "vecnormalize.pkl")))
        cls = expo_policy_class(model, norm, run["exponent"])
        pols.append((f"expo p{run['exponent']} seed{run['seed']}", cls, {"action_mode": "heave_trim"}))
    if not args.skip_ref:
        pol_dir = os.path.join(REPO, "agents", "policies")
        pols.append(("ppo_mlp.zip (shipped)", os.path.join(pol_dir, "ppo_mlp.zip") + "@" +
                     os.path.join(pol_dir, "ppo_mlp_vecnormalize.pkl"), None))
        pols.append(("lqr (paper)", "lqr", None))
    rows = run_eval(pols, ["nominal", "targets_10_60"], args.episodes, args.seed)
    txt = fmt_rows(rows)
    print(txt)
    with open(args.report, "w") as f:
        json.dump(rows, f, indent=2)
    with open(os.path.splitext(args.report)[0] + ".txt", "w") as f:
        f.write(txt + "\n")


def main():
    p = argparse.ArgumentParser()
    p.add_argument("cmd", choices=["train", "eval"])
    p.add_argument("--out", required=True)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--exponent", type=float, default=3.0)
    p.add_argument("--timesteps", type=float, default=None)
    p.add_argument("--max-wall", type=float, default=None, help="stop training after this many seconds")
    p.add_argument("--eval-freq", type=int, default=1_000_000)
    p.add_argument("--episodes", type=int, default=16)
    p.add_argument("--report", default=None)
    p.add_argument("--skip-ref", action="store_true")
    args = p.parse_args()
    if args.cmd == "train":
        train(args)
    else:
        args.report = args.report or os.path.join(args.out.split(",")[0], "final_eval.json")
        evaluate_final(args)


if __name__ == "__main__":
    main()
