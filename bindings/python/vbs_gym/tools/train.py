"""Training with Stable-Baselines3: ``vbs-gym train --algo ppo|sac --timesteps N --config F``.

    from vbs_gym.tools.train import default_config, train
    run = train("ppo", default_config("ppo"), timesteps=100_000, out="runs/ppo", seed=0)

The hyperparameters come from a YAML file in rl-zoo3's layout (a top-level key per env id,
``n_envs``, ``n_timesteps``, ``policy``, ``normalize``, ``policy_kwargs`` as a Python
expression, ``lin_<x>`` learning-rate schedules, the algorithm's keyword arguments), with
these keys of ours (see the packaged ``configs/*.yaml``, ``agents/configs/`` in the repository):

- ``env_kwargs``: keyword arguments of :class:`vbs_gym.sb3.VBSVecEnv` for training (e.g. a
  target-depth range and a shorter ``max_episode_steps``);
- ``termination_penalty``: added (negative) to the reward of a step that terminates the
  episode (seabed / crush depth). Every reward of the env is negative, so without it ending
  the episode early would pay;
- ``stagger``: start the environments at random points of an episode (so that one rollout
  of the synchronous batch does not hold only dives or only hovering);
- ``eval_freq``, ``eval_episodes``, ``eval_scenarios``: the evaluation callback, which runs
  :func:`vbs_gym.evaluate` (the baselines' scenario suite, standard horizon) on the current
  policy, logs its metrics to TensorBoard and keeps the best model by the mean return;
- ``checkpoint_freq``: model + VecNormalize checkpoints (environment steps).

A run writes to ``out``: ``model.zip`` and ``vecnormalize.pkl`` (final), ``best/`` (best by the
evaluation), ``checkpoints/``, ``tb/`` (TensorBoard), ``eval.jsonl`` and ``run.json`` (the
command, seed, timesteps and wall time). Evaluate with
``vbs-gym eval --policy OUT/model.zip@OUT/vecnormalize.pkl``.

The policy classes the configs name (``ResidualLQRPolicy``, ``DepthFeatures``) are in
:mod:`vbs_gym.policies`; torch and Stable-Baselines3 are imported when a run starts.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time
from collections.abc import Mapping, Sequence
from pathlib import Path
from typing import Any

import numpy as np

HELP = "train a PPO or SAC policy (Stable-Baselines3) on VBSHover-v1"
ENV_ID = "VBSHover-v1"
#: The packaged hyperparameter files (``agents/configs`` in the repository links here).
CONFIG_DIR = Path(__file__).resolve().parent / "configs"

# ---------------------------------------------------------------------------------------------
# Training wrappers (SB3 imported lazily, so that ``vbs-gym --help`` does not import torch)


def staggered_start(obs, num_envs: int, horizon: int, rng: np.random.Generator, step_zero, reset_masked):
    """Stagger a freshly reset batch: draw k_i uniform over ``[0, horizon)`` and step the batch
    with zero commands (``step_zero()``, returning the observations), resetting environment ``i``
    (``reset_masked(mask)``, returning the observations of the whole batch) so that it ends
    ``k_i`` steps into a fresh episode. Returns the batch's observations after the last step.
    The vehicles rest where their episodes started meanwhile (neutral, at rest: at the surface,
    or at an exploring start's depth), so this only shortens the first episode of each;
    one collection then holds dives and hovering alike. The SB3 trainer's ``StaggeredReset``
    and the torchrl trainer's ``StaggeredStart`` are this on their two APIs."""
    k = rng.integers(0, horizon, size=num_envs)
    last = int(k.max())
    at = last - k  # the step at which environment i gets its fresh reset
    for step in range(last):
        mask = at == step
        if mask.any():
            reset_masked(mask)
        obs = step_zero()
    mask = at == last
    if mask.any():
        obs = np.where(mask[:, None], reset_masked(mask), obs)
    return obs


def _wrappers():
    from stable_baselines3.common.vec_env import VecEnvWrapper, VecMonitor

    from ..sb3 import VBSVecEnv

    class TerminationPenalty(VecEnvWrapper):
        """Adds ``-penalty`` to the reward of a step that terminates (not truncates) an episode."""

        def __init__(self, venv, penalty: float):
            super().__init__(venv)
            self.penalty = float(penalty)

        def reset(self):
            return self.venv.reset()

        def step_wait(self):
            obs, rew, done, infos = self.venv.step_wait()
            if self.penalty and done.any():
                rew = rew.copy()
                for i in np.flatnonzero(done):
                    if not infos[i].get("TimeLimit.truncated", False):
                        rew[i] -= self.penalty
            return obs, rew, done, infos

    class StaggeredReset(VecEnvWrapper):
        """On reset, step the batch with zero commands and reset environment ``i`` so that it
        ends ``k_i`` steps into a fresh episode, ``k_i`` uniform over the horizon. The vehicle
        rests at the surface meanwhile, so this only shortens the first episode of each.

        A ``VecMonitor`` below counts each environment's episode from that environment's own
        reset: the masked resets bypass it, so they also clear its counters for those
        environments. Without that, its first episodes ran over the stagger too (an
        ``ep_len_mean`` of 700-850 with 600-step episodes early in training)."""

        def __init__(self, venv, horizon: int, seed: int | None = None):
            super().__init__(venv)
            self.horizon = int(horizon)
            self.rng = np.random.default_rng(seed)

        def reset(self):
            obs = self.venv.reset()
            inner, monitors = self.venv, []
            while not isinstance(inner, VBSVecEnv):
                if isinstance(inner, VecMonitor):
                    monitors.append(inner)
                inner = inner.venv  # down to VBSVecEnv (its .venv is the native vector env)
            zero = np.zeros((self.num_envs,) + self.action_space.shape, dtype=np.float32)

            def reset_masked(mask):
                obs = inner.venv.reset(options={"reset_mask": mask})[0]
                for m in monitors:
                    m.episode_returns[mask] = 0.0
                    m.episode_lengths[mask] = 0
                return obs

            return staggered_start(
                obs,
                self.num_envs,
                self.horizon,
                self.rng,
                step_zero=lambda: self.venv.step(zero)[0],
                reset_masked=reset_masked,
            )

        def step_wait(self):
            return self.venv.step_wait()

    return TerminationPenalty, StaggeredReset


# ---------------------------------------------------------------------------------------------
# Configuration


def load_config(path: str | os.PathLike, env_id: str = ENV_ID) -> dict[str, Any]:
    """Hyperparameters for ``env_id`` from an rl-zoo3-style YAML file."""
    import yaml

    with open(path, encoding="utf-8") as f:
        data = yaml.safe_load(f)
    if not isinstance(data, Mapping):
        raise ValueError(f"{path}: expected a mapping of env ids to hyperparameters")
    if env_id in data:
        return dict(data[env_id])
    if len(data) == 1:
        return dict(next(iter(data.values())))
    raise ValueError(f"{path}: no hyperparameters for {env_id!r} (keys: {', '.join(map(str, data))})")


def _schedule(v: Any) -> Any:
    if isinstance(v, str) and v.startswith("lin_"):
        v0 = float(v[4:])
        return lambda progress: max(progress, 0.0) * v0  # >= 0 when a rollout overshoots the total
    return float(v) if isinstance(v, str) else v


def _policy_kwargs(v: Any) -> dict[str, Any]:
    if v is None:
        return {}
    from ..policies import DepthFeatures

    if isinstance(v, str):
        import torch.nn as nn

        v = eval(v, {"nn": nn, "dict": dict, "DepthFeatures": DepthFeatures})  # noqa: S307 - rl-zoo3 style
    v = dict(v)
    if isinstance(v.get("activation_fn"), str):
        import torch.nn as nn

        v["activation_fn"] = getattr(nn, v["activation_fn"])
    if isinstance(v.get("features_extractor_class"), str):
        v["features_extractor_class"] = {"DepthFeatures": DepthFeatures}[v["features_extractor_class"]]
    return v


def _normalize_kwargs(v: Any, gamma: float) -> dict[str, Any] | None:
    if v is None or v is False:
        return None
    if v is True:
        return {"gamma": gamma}
    if isinstance(v, str):
        v = eval(v, {"dict": dict})  # noqa: S307 - rl-zoo3 writes e.g. "{'norm_obs': False}"
    out = {"gamma": gamma}
    out.update(dict(v))
    return out


# ---------------------------------------------------------------------------------------------
# Evaluation callback


def policy_env_kwargs(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The part of the training environments' keywords that a policy needs at evaluation: its
    action mode and set-point map, and the observation and action sections of ``params`` (a
    dict or a JSON file's path) where the training set them."""
    from .._config import load_params
    from ..evaluation.policies import POLICY_ENV_KEYS, POLICY_PARAM_SECTIONS

    out = {k: env_kwargs[k] for k in POLICY_ENV_KEYS if k != "params" and env_kwargs.get(k) is not None}
    params = load_params(env_kwargs.get("params"))
    sections = {k: params[k] for k in POLICY_PARAM_SECTIONS if params.get(k)}
    if sections:
        out["params"] = sections
    return out


def save_model(model: Any, path: str) -> None:
    """``model.save`` keeping ``vbs_env_kwargs`` in the zip's data."""
    extra = ["vbs_env_kwargs"] if hasattr(model, "vbs_env_kwargs") else None
    model.save(path, include=extra)


def _make_eval_callback(
    out: str, freq: int, episodes: int, scenarios: Sequence[str], verbose: int, env_kwargs: Mapping[str, Any]
):
    from stable_baselines3.common.callbacks import BaseCallback

    class SuiteEvalCallback(BaseCallback):
        """Every ``freq`` environment steps: :func:`vbs_gym.evaluate` on ``scenarios`` with the
        deterministic policy; metrics to the logger (``eval/<scenario>/<metric>``), a line per
        evaluation to ``eval.jsonl``, and the best model (by the mean return over the
        scenarios) to ``best/``."""

        def __init__(self):
            super().__init__(verbose)
            self.best = -np.inf
            self.next_at = freq
            self.started = time.perf_counter()

        def _policy(self):
            model = self.model
            venv = model.get_env()
            from stable_baselines3.common.vec_env import VecNormalize

            norm = None
            e = venv
            while e is not None:
                if isinstance(e, VecNormalize):
                    norm = e
                    break
                e = getattr(e, "venv", None)

            def act(obs: np.ndarray) -> np.ndarray:
                x = obs.astype(np.float32)
                if norm is not None and norm.norm_obs:
                    x = norm.normalize_obs(x)
                a, _ = model.predict(x, deterministic=True)
                return np.clip(a, -1.0, 1.0)

            return act, norm

        def evaluate_now(self) -> None:
            from ..evaluation import evaluate

            act, norm = self._policy()
            t0 = time.perf_counter()
            res = evaluate(
                [act], list(scenarios), episodes=episodes, seed=10_000, progress=False, env_kwargs=dict(env_kwargs)
            )
            score = float(np.mean([r["mean_return"] if r["mean_return"] is not None else -1e9 for r in res.rows]))
            line: dict[str, Any] = {"timesteps": int(self.num_timesteps), "score": score}
            for r in res.rows:
                for m in ("depth_rmse_m", "overshoot_m", "settling_time_s", "energy_wh", "success_rate", "mean_return"):
                    if r[m] is not None:
                        self.logger.record(f"eval/{r['scenario']}/{m}", r[m])
                        line[f"{r['scenario']}/{m}"] = r[m]
            self.logger.record("eval/score", score)
            line["eval_s"] = round(time.perf_counter() - t0, 2)
            line["wall_s"] = round(time.perf_counter() - self.started, 1)
            with open(os.path.join(out, "eval.jsonl"), "a", encoding="utf-8") as f:
                f.write(json.dumps(line) + "\n")
            if score > self.best:
                self.best = score
                best = os.path.join(out, "best")
                os.makedirs(best, exist_ok=True)
                save_model(self.model, os.path.join(best, "model.zip"))
                if norm is not None:
                    norm.save(os.path.join(best, "vecnormalize.pkl"))
                with open(os.path.join(best, "eval.json"), "w", encoding="utf-8") as f:
                    json.dump(line, f, indent=2)
            # The curve's progress, always (one line per evaluation).
            parts = [f"[eval] {self.num_timesteps} steps, {line['wall_s'] / 60:.1f} min:"]
            for sc in scenarios:
                rmse, wh, ok = (line.get(f"{sc}/{m}") for m in ("depth_rmse_m", "energy_wh", "success_rate"))
                parts.append(
                    f"{sc} rmse {'-' if rmse is None else f'{rmse:.3f} m'}, "
                    f"{'-' if wh is None else f'{wh:.2f} Wh'}, success {'-' if ok is None else f'{ok:.2f}'};"
                )
            print(" ".join(parts) + f" score {score:.1f}", file=sys.stderr, flush=True)

        def _on_step(self) -> bool:
            if self.num_timesteps >= self.next_at:
                self.next_at += freq
                self.evaluate_now()
            return True

        def _on_training_end(self) -> None:
            self.evaluate_now()

    return SuiteEvalCallback()


# ---------------------------------------------------------------------------------------------
# Training

_OURS = (
    "env_kwargs",
    "termination_penalty",
    "stagger",
    "eval_freq",
    "eval_episodes",
    "eval_scenarios",
    "checkpoint_freq",
    "n_envs",
    "n_timesteps",
    "policy",
    "normalize",
    "policy_kwargs",
)


def train(
    algo: str,
    config: str | os.PathLike | Mapping[str, Any],
    *,
    timesteps: int | None = None,
    out: str | os.PathLike = "runs/run",
    seed: int = 0,
    progress: bool = False,
    tensorboard: bool = True,
    threads: int = 1,
    verbose: int = 0,
    eval_freq: int | None = None,
    n_envs: int | None = None,
    hyperparams: Mapping[str, Any] | None = None,
    init_from: str | os.PathLike | None = None,
) -> dict[str, Any]:
    """Train ``algo`` (``"ppo"`` or ``"sac"``) with the hyperparameters of ``config`` (a YAML
    path or a dict); returns ``run.json``'s content (paths, seed, timesteps, wall time).
    ``init_from``: a model ``.zip`` of the same algorithm and policy whose parameters (policy
    and optimiser) the run starts from (a second training stage, e.g. with other reward
    weights); the observation statistics start from the ``vecnormalize.pkl`` beside it (if
    any), the reward's afresh."""
    import torch
    from stable_baselines3 import PPO, SAC
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.logger import HumanOutputFormat, Logger
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from ..policies import ResidualLQRPolicy
    from ..sb3 import VBSVecEnv

    algos = {"ppo": PPO, "sac": SAC}
    algo = algo.lower()
    if algo not in algos:
        raise ValueError(f"algo must be one of {sorted(algos)}, got {algo!r}")
    torch.set_num_threads(int(threads))
    hp = dict(config) if isinstance(config, Mapping) else load_config(config)
    hp.update(hyperparams or {})
    out = os.fspath(out)
    os.makedirs(out, exist_ok=True)
    set_random_seed(seed)

    n = int(n_envs or hp.get("n_envs", 1))
    total = int(float(timesteps if timesteps is not None else hp.get("n_timesteps", 100_000)))
    env_kwargs = dict(hp.get("env_kwargs") or {})
    if isinstance(env_kwargs.get("target_depth"), list):
        env_kwargs["target_depth"] = tuple(env_kwargs["target_depth"])
    gamma = float(hp.get("gamma", 0.99))

    TerminationPenalty, StaggeredReset = _wrappers()
    venv = VBSVecEnv(n, **env_kwargs)
    venv.seed(seed)
    horizon = int(venv.venv.max_episode_steps)
    env = VecMonitor(venv)
    if hp.get("termination_penalty"):
        env = TerminationPenalty(env, float(hp["termination_penalty"]))
    if hp.get("stagger"):
        env = StaggeredReset(env, horizon, seed=seed)
    norm_kw = _normalize_kwargs(hp.get("normalize"), gamma)
    if norm_kw is not None:
        env = VecNormalize(env, **norm_kw)

    kwargs = {k: v for k, v in hp.items() if k not in _OURS}
    for k in ("learning_rate", "clip_range"):
        if k in kwargs:
            kwargs[k] = _schedule(kwargs[k])
    for k in ("buffer_size", "learning_starts", "n_steps", "batch_size", "n_epochs", "gradient_steps"):
        if k in kwargs:
            kwargs[k] = int(float(kwargs[k]))
    if isinstance(kwargs.get("train_freq"), list):
        kwargs["train_freq"] = tuple(kwargs["train_freq"])
    policy = hp.get("policy", "MlpPolicy")
    if policy == "ResidualLQRPolicy":
        policy = ResidualLQRPolicy
    model = algos[algo](
        policy,
        env,
        seed=seed,
        device="cpu",
        verbose=verbose,
        tensorboard_log=os.path.join(out, "tb") if tensorboard else None,
        policy_kwargs=_policy_kwargs(hp.get("policy_kwargs")),
        **kwargs,
    )

    model.vbs_env_kwargs = policy_env_kwargs(env_kwargs)
    if not tensorboard:
        # Without TensorBoard, SB3's own logger still makes an empty folder in the temporary
        # directory (SB3-<date and time>) at every learn(): the same output (the stdout table
        # at verbose >= 1, nothing at 0) without a folder.
        model.set_logger(Logger(None, [HumanOutputFormat(sys.stdout)] if verbose >= 1 else []))
    if init_from is not None:
        model.set_parameters(os.fspath(init_from), exact_match=True, device="cpu")
        # The policy was trained on observations normalised by stage 1's statistics: start from
        # them (the reward's statistics start afresh, the reward may differ).
        stats = Path(init_from).with_name("vecnormalize.pkl")
        if norm_kw is not None and norm_kw.get("norm_obs", True) and stats.exists():
            env.obs_rms = VecNormalize.load(os.fspath(stats), venv).obs_rms.copy()

    callbacks = []
    ck = int(float(hp.get("checkpoint_freq", 0) or 0))
    if ck:
        callbacks.append(
            CheckpointCallback(
                save_freq=max(ck // n, 1),
                save_path=os.path.join(out, "checkpoints"),
                name_prefix=algo,
                save_vecnormalize=norm_kw is not None,
            )
        )
    ef = int(float(eval_freq if eval_freq is not None else hp.get("eval_freq", 0) or 0))
    if ef:
        scen = list(hp.get("eval_scenarios") or ["nominal"])
        callbacks.append(
            _make_eval_callback(out, ef, int(hp.get("eval_episodes", 8)), scen, verbose, policy_env_kwargs(env_kwargs))
        )

    # SB3 collects whole rollouts (PPO: n_steps per environment; SAC: train_freq steps of the
    # batch) and stops at the first one that reaches the total: ask for that many, so that the
    # run trains exactly the steps the progress bar (whose total is learn's) counts.
    total = rounded_timesteps(algo, total, n, kwargs)
    t0 = time.perf_counter()
    model.learn(total, callback=CallbackList(callbacks), progress_bar=progress, tb_log_name=algo)
    wall = time.perf_counter() - t0
    model_path = os.path.join(out, "model.zip")
    save_model(model, model_path)
    stats_path = None
    if norm_kw is not None:
        stats_path = os.path.join(out, "vecnormalize.pkl")
        env.save(stats_path)
    env.close()
    run = {
        "algo": algo,
        "config": os.fspath(config) if not isinstance(config, Mapping) else "dict",
        "hyperparameters": {k: (v if isinstance(v, (int, float, str, bool, list, dict, type(None))) else repr(v)) for k, v in hp.items()},
        "seed": seed,
        "timesteps": int(model.num_timesteps),
        "n_envs": n,
        "wall_s": round(wall, 1),
        "threads": threads,
        "model": model_path,
        "vecnormalize": stats_path,
        "init_from": None if init_from is None else os.fspath(init_from),
        "command": " ".join(sys.argv),
    }
    with open(os.path.join(out, "run.json"), "w", encoding="utf-8") as f:
        json.dump(run, f, indent=2)
        f.write("\n")
    return run


def rounded_timesteps(algo: str, total: int, n_envs: int, hp: Mapping[str, Any]) -> int:
    """``total`` rounded up to a whole number of SB3 rollouts: PPO collects ``n_steps`` steps of
    each of ``n_envs`` environments (default 2048), SAC ``train_freq`` steps of the batch
    (``(k, "step")`` or ``k``; an episode-based ``train_freq`` rounds to the batch only)."""
    total = max(int(total), 1)
    if algo == "ppo":
        chunk = int(hp.get("n_steps", 2048)) * n_envs
    else:
        freq = hp.get("train_freq", 1)
        if isinstance(freq, (tuple, list)):
            k, unit = int(freq[0]), str(freq[1])
        else:
            k, unit = int(freq), "step"
        chunk = n_envs * (k if unit == "step" else 1)
    return -(-total // chunk) * chunk


# ---------------------------------------------------------------------------------------------
# Command line


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--algo", choices=["ppo", "sac"], default="ppo", help="algorithm (default ppo)")
    p.add_argument("--config", default=None, help="hyperparameter YAML (default: the packaged configs/<algo>.yaml, "
                   "agents/configs/ in the repository)")
    p.add_argument(
        "--timesteps",
        type=float,
        default=None,
        help="environment steps (default: the config's n_timesteps), rounded up to a whole rollout "
        "(PPO: n_envs x n_steps)",
    )
    p.add_argument("--seed", type=int, default=0, help="random seed (default 0)")
    p.add_argument("--out", default=None, help="output directory (default runs/<algo>)")
    p.add_argument("--n-envs", type=int, default=None, help="override the config's n_envs")
    p.add_argument("--eval-freq", type=int, default=None, help="override the config's eval_freq (0: off)")
    p.add_argument(
        "--hyperparams",
        nargs="+",
        default=[],
        metavar="KEY:VALUE",
        help="override hyperparameters of the config (rl-zoo3 style, VALUE in YAML), e.g. learning_starts:500",
    )
    p.add_argument("--init-from", default=None, metavar="ZIP", help="start from this model's parameters")
    p.add_argument("--threads", type=int, default=1, help="torch threads (default 1)")
    p.add_argument("--progress", dest="progress", action="store_true", default=None, help="SB3's progress bar")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    p.add_argument("--no-tensorboard", dest="tensorboard", action="store_false", default=True)
    p.add_argument("-v", "--verbose", type=int, default=1)


def default_config(name: str) -> str:
    """The path of the packaged hyperparameter file ``configs/<name>.yaml``."""
    path = CONFIG_DIR / f"{name}.yaml"
    if not path.is_file():
        raise ValueError(f"no --config given and {path} does not exist")
    return os.fspath(path)


def _parse_hyperparams(items: Sequence[str]) -> dict[str, Any]:
    import yaml

    out = {}
    for item in items:
        key, sep, value = item.partition(":")
        if not sep or not key:
            raise ValueError(f"--hyperparams takes KEY:VALUE, got {item!r}")
        out[key] = yaml.safe_load(value)
    return out


def run(args: argparse.Namespace) -> int:
    """``vbs-gym train``: train, print the run's summary."""
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    config = args.config or default_config(args.algo)
    summary = train(
        args.algo,
        config,
        timesteps=None if args.timesteps is None else int(args.timesteps),
        out=args.out or os.path.join("runs", args.algo),
        seed=args.seed,
        progress=progress,
        tensorboard=args.tensorboard,
        threads=args.threads,
        verbose=args.verbose,
        eval_freq=args.eval_freq,
        n_envs=args.n_envs,
        hyperparams=_parse_hyperparams(args.hyperparams),
        init_from=args.init_from,
    )
    print(json.dumps({k: summary[k] for k in ("algo", "seed", "timesteps", "wall_s", "model", "vecnormalize")}, indent=2))
    return 0


def main(argv: Sequence[str] | None = None) -> int:
    p = argparse.ArgumentParser(prog="train_sb3", description="train PPO or SAC on VBSHover-v1")
    add_arguments(p)
    return run(p.parse_args(argv))
