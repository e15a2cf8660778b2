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
:mod:`vbs_gym.sb3_policies`; torch and Stable-Baselines3 are imported when a run starts.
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

from .._core import OptionError
from . import checkpoints, config_files
from .checkpoints import save_model
from .trainer_common import check_counts, policy_env_kwargs, staggered_start

HELP = "train a PPO or SAC policy (Stable-Baselines3) on VBSHover-v1"
ENV_ID = "VBSHover-v1"
#: The packaged hyperparameter files (``agents/configs`` in the repository links here).
CONFIG_DIR = config_files.CONFIG_DIR

# ---------------------------------------------------------------------------------------------
# Training wrappers (SB3 imported lazily, so that ``vbs-gym --help`` does not import torch)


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
    """Hyperparameters for ``env_id`` from a config (:func:`vbs_gym.tools.config_files.load`:
    the env id's rl-zoo3 section with the trainer's options of the ``vbs-gym`` section)."""
    return config_files.load(path, env_id)


def _schedule(v: Any) -> Any:
    if isinstance(v, str) and v.startswith("lin_"):
        v0 = float(v[4:])
        return lambda progress: max(progress, 0.0) * v0  # >= 0 when a rollout overshoots the total
    return float(v) if isinstance(v, str) else v


def _policy_kwargs(v: Any, backend: str = "sb3") -> dict[str, Any]:
    """The config's ``policy_kwargs`` (a dict, or rl-zoo3's Python expression) for ``backend``:
    ``nn`` is torch.nn for SB3 and flax.linen for SBX (``activation_fn="tanh"`` either way)."""
    if v is None:
        return {}
    if backend == "sbx":
        import flax.linen as nn

        names: dict[str, Any] = {"nn": nn, "dict": dict}
    else:
        import torch.nn as nn

        from ..sb3_policies import DepthFeatures

        names = {"nn": nn, "dict": dict, "DepthFeatures": DepthFeatures}
    if isinstance(v, str):
        v = eval(v, names)  # noqa: S307 - rl-zoo3 style
    v = dict(v)
    if isinstance(v.get("activation_fn"), str):
        name = v["activation_fn"]
        v["activation_fn"] = getattr(nn, name.lower() if backend == "sbx" else name)
    if isinstance(v.get("features_extractor_class"), str):
        v["features_extractor_class"] = names[v["features_extractor_class"]]
    return v


#: The algorithms of each backend (``vbs-gym train --backend``, ``--algo``).
ALGORITHMS = {"sb3": ("ppo", "sac"), "sbx": ("ppo", "sac", "crossq", "tqc")}
#: The off-policy algorithms (SAC's hyperparameters serve CrossQ and TQC).
OFF_POLICY = ("sac", "crossq", "tqc")


def _algorithm(backend: str, algo: str, threads: int) -> type:
    """The class of ``algo`` on ``backend``; OptionError for a pair that does not exist."""
    if backend not in ALGORITHMS:
        raise OptionError(f"backend must be one of {sorted(ALGORITHMS)} here, got {backend!r}")
    if algo not in ALGORITHMS[backend]:
        raise OptionError(f"algo must be one of {ALGORITHMS[backend]} on the {backend} backend, got {algo!r}")
    if backend == "sb3":
        import stable_baselines3 as sb3

        return {"ppo": sb3.PPO, "sac": sb3.SAC}[algo]
    if "jax" not in sys.modules:
        # XLA's CPU client: as many threads as asked (the torch runs' --threads), set before
        # JAX starts.
        flags = os.environ.get("XLA_FLAGS", "")
        if "intra_op_parallelism_threads" not in flags:
            os.environ["XLA_FLAGS"] = (
                f"{flags} --xla_cpu_multi_thread_eigen={'true' if threads > 1 else 'false'} "
                f"intra_op_parallelism_threads={int(threads)}"
            ).strip()
    try:
        import sbx
    except ImportError as e:
        raise ImportError(f"vbs-gym train --backend sbx needs sbx-rl: pip install 'vbs-gym[sbx]' ({e})") from e
    return {"ppo": sbx.PPO, "sac": sbx.SAC, "crossq": sbx.CrossQ, "tqc": sbx.TQC}[algo]


def _accepted(cls: type, kwargs: dict[str, Any], policy_kwargs: dict[str, Any]) -> tuple[dict, dict, list[str]]:
    """The keyword arguments ``cls`` and its MlpPolicy take, and the names of those they do not
    (SAC's ``tau`` for CrossQ, which has no target network, or ``log_std_init``)."""
    import inspect

    takes = set(inspect.signature(cls.__init__).parameters)
    policy_cls = getattr(cls, "policy_aliases", {}).get("MlpPolicy")
    policy_takes = set(inspect.signature(policy_cls.__init__).parameters) if policy_cls is not None else None
    dropped = [k for k in kwargs if k not in takes]
    dropped_policy = [k for k in policy_kwargs if policy_takes is not None and k not in policy_takes]
    return (
        {k: v for k, v in kwargs.items() if k in takes},
        {k: v for k, v in policy_kwargs.items() if k not in dropped_policy},
        dropped + [f"policy_kwargs.{k}" for k in dropped_policy],
    )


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
            self.last_at: int | None = None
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
            self.last_at = int(self.num_timesteps)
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
            # The final policy, unless the last evaluation was of it already.
            if self.last_at != self.num_timesteps:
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
    backend: str = "sb3",
    callbacks: Sequence[Any] = (),
    wrap_env: Any = None,
    _resume: bool = False,
) -> dict[str, Any]:
    """Train ``algo`` (``"ppo"`` or ``"sac"``; on SBX also ``"crossq"`` and ``"tqc"``, with the
    SAC config's hyperparameters where they apply) with the hyperparameters of ``config`` (a
    YAML path or a dict) on ``backend`` (``"sb3"``, Stable-Baselines3 on torch, or ``"sbx"``,
    its JAX port); returns ``run.json``'s content (paths, seed, timesteps, wall time). Both
    backends write the same outputs (the model zip, its VecNormalize statistics, the curve),
    and the evaluation loads either. ``init_from`` (SB3 only): a model ``.zip`` of the same
    algorithm and policy whose parameters (policy and optimiser) the run starts from (a second
    training stage, e.g. with other reward weights); the observation statistics start from the
    ``vecnormalize.pkl`` beside it (if any), the reward's afresh. ``callbacks`` (SB3 callbacks)
    run beside the run's own, and ``wrap_env`` (a function of a VecEnv) wraps the
    :class:`~vbs_gym.sb3.VBSVecEnv` under the monitor and the normaliser: the training
    benchmark (:mod:`vbs_gym.tools.bench_train`) times the phases with them."""
    algo = algo.lower()
    check_counts(timesteps=timesteps, n_envs=n_envs, threads=threads, eval_freq=eval_freq)
    if init_from is not None and backend != "sb3":
        raise OptionError("--init-from: only on the sb3 backend")
    algo_cls = _algorithm(backend, algo, int(threads))

    import torch
    from stable_baselines3.common.callbacks import CallbackList, CheckpointCallback
    from stable_baselines3.common.logger import HumanOutputFormat, Logger
    from stable_baselines3.common.utils import set_random_seed
    from stable_baselines3.common.vec_env import VecMonitor, VecNormalize

    from ..sb3 import VBSVecEnv

    torch.set_num_threads(int(threads))
    hp = dict(config) if isinstance(config, Mapping) else load_config(config)
    hp.update(hyperparams or {})
    out = os.fspath(out)
    os.makedirs(out, exist_ok=True)
    if not _resume:
        checkpoints.write_args(out, {
            "algo": algo, "backend": backend, "config": dict(config) if isinstance(config, Mapping) else os.fspath(config),
            "timesteps": timesteps, "seed": seed, "threads": threads, "verbose": verbose, "eval_freq": eval_freq,
            "n_envs": n_envs, "hyperparams": dict(hyperparams or {}), "tensorboard": tensorboard,
            "init_from": None if init_from is None else os.fspath(init_from),
        })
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
    env = VecMonitor(venv if wrap_env is None else wrap_env(venv))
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
        if backend != "sb3":
            raise OptionError("ResidualLQRPolicy is a torch policy: only on the sb3 backend")
        from ..sb3_policies import ResidualLQRPolicy

        policy = ResidualLQRPolicy
    policy_kwargs = _policy_kwargs(hp.get("policy_kwargs"), backend)
    if backend != "sb3":
        kwargs, policy_kwargs, dropped = _accepted(algo_cls, kwargs, policy_kwargs)
        if dropped:
            print(f"vbs-gym train: {backend} {algo} takes no {', '.join(dropped)} (left out)", file=sys.stderr)
    if _resume:
        # The checkpoint's model (policy, optimiser, step counter) on these environments, with
        # the checkpoint's statistics; fresh episodes (the next learn resets the batch).
        ck_dir = checkpoints.folder(out)
        model = algo_cls.load(os.path.join(ck_dir, "model.zip"), env=env, device="cpu")
        model._last_obs = None
        if norm_kw is not None and os.path.isfile(os.path.join(ck_dir, "vecnormalize.pkl")):
            saved = VecNormalize.load(os.path.join(ck_dir, "vecnormalize.pkl"), venv)
            env.obs_rms, env.ret_rms = saved.obs_rms, saved.ret_rms
        if os.path.isfile(os.path.join(ck_dir, "replay_buffer.pkl")):
            model.load_replay_buffer(os.path.join(ck_dir, "replay_buffer.pkl"))
    else:
        model = algo_cls(
            policy,
            env,
            seed=seed,
            device="cpu",
            verbose=verbose,
            tensorboard_log=os.path.join(out, "tb") if tensorboard else None,
            policy_kwargs=policy_kwargs,
            **kwargs,
        )

    model.vbs_env_kwargs = policy_env_kwargs(env_kwargs)
    model.vbs_vecnormalize = bool(norm_kw is not None and norm_kw.get("norm_obs", True))
    if not tensorboard:
        # Without TensorBoard, SB3's own logger still makes an empty folder in the temporary
        # directory (SB3-<date and time>) at every learn(): the same output (the stdout table
        # at verbose >= 1, nothing at 0) without a folder.
        model.set_logger(Logger(None, [HumanOutputFormat(sys.stdout)] if verbose >= 1 else []))
    if init_from is not None and not _resume:
        model.set_parameters(os.fspath(init_from), exact_match=True, device="cpu")
        # The policy was trained on observations normalised by stage 1's statistics: start from
        # them (the reward's statistics start afresh, the reward may differ).
        from ..evaluation.policies import find_vecnormalize

        stats = find_vecnormalize(os.fspath(init_from))
        if norm_kw is not None and norm_kw.get("norm_obs", True) and stats is not None:
            env.obs_rms = VecNormalize.load(stats, venv).obs_rms.copy()

    callbacks = list(callbacks)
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
    eval_cb = None
    if ef:
        scen = list(hp.get("eval_scenarios") or ["nominal"])
        eval_cb = _make_eval_callback(out, ef, int(hp.get("eval_episodes", 8)), scen, verbose,
                                      policy_env_kwargs(env_kwargs))
        callbacks.append(eval_cb)
    resume_every = ck or ef or checkpoints.DEFAULT_RESUME_FREQ
    resume_cb = checkpoints.make_callback(out, resume_every, env, eval_cb)
    callbacks.append(resume_cb)

    # SB3 collects whole rollouts (PPO: n_steps per environment; SAC: train_freq steps of the
    # batch) and stops at the first one that reaches the total: ask for that many, so that the
    # run trains exactly the steps the progress bar (whose total is learn's) counts.
    total = rounded_timesteps(algo, total, n, kwargs)
    done = 0
    if _resume:
        ck_state = checkpoints.state(out)
        done = int(ck_state["timesteps"])
        checkpoints.trim_curve(out, done)
        if eval_cb is not None:
            eval_cb.best = float(ck_state.get("best_score", -np.inf))
            eval_cb.next_at = int(ck_state.get("next_eval_at", (done // ef + 1) * ef))
    t0 = time.perf_counter()
    try:
        model.learn(max(total - done, 1), callback=CallbackList(callbacks), progress_bar=progress, tb_log_name=algo,
                    reset_num_timesteps=not _resume)
    except KeyboardInterrupt:
        # Ctrl-C: the run so far, as a checkpoint that --resume continues from.
        resume_cb.write()
        print(f"vbs-gym train: interrupted at {model.num_timesteps} steps; vbs-gym train --resume {out} continues",
              file=sys.stderr)
        raise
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
        "backend": backend,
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


def resume(out: str | os.PathLike, *, progress: bool = False) -> dict[str, Any]:
    """Continue the run in ``out`` (stopped by Ctrl-C, killed, or a full disk) from its last
    checkpoint to its total (:mod:`vbs_gym.tools.checkpoints`); returns ``run.json``'s content."""
    out = os.fspath(out)
    args = checkpoints.read_args(out)
    if args.get("backend", "sb3") not in ALGORITHMS:
        raise OptionError(f"--resume: the {args.get('backend')} backend does not resume")
    return train(args["algo"], args["config"], timesteps=args["timesteps"], out=out, seed=args["seed"],
                 progress=progress, tensorboard=args["tensorboard"], threads=args["threads"], verbose=args["verbose"],
                 eval_freq=args["eval_freq"], n_envs=args["n_envs"], hyperparams=args["hyperparams"],
                 init_from=args["init_from"], backend=args["backend"], _resume=True)


def rounded_timesteps(algo: str, total: int, n_envs: int, hp: Mapping[str, Any]) -> int:
    """``total`` rounded up to a whole number of SB3 rollouts: PPO collects ``n_steps`` steps of
    each of ``n_envs`` environments (default 2048), SAC ``train_freq`` steps of the batch
    (``(k, "step")`` or ``k``; an episode-based ``train_freq`` rounds to the batch only)."""
    total = max(int(total), 1)
    if algo not in OFF_POLICY:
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
    p.add_argument("--algo", choices=["ppo", "sac", "crossq", "tqc"], default=None,
                   help="algorithm (default: the config's, else ppo); crossq and tqc on the sbx backend, with a SAC "
                   "config's hyperparameters")
    p.add_argument("--backend", choices=list(CLI_BACKENDS), default=None,
                   help="trainer (default: the config's, else sb3): sb3 (Stable-Baselines3), sbx (its JAX port, the "
                   "same SB3 configs), torchrl; rllib runs in its own environment (python -m vbs_gym.tools.train_rllib)")
    p.add_argument("--config", default=None, metavar="NAME|PATH",
                   help="a packaged config by name (vbs-gym train --list-configs) or a YAML path (default: the "
                   "recommended config of the algorithm and backend: ppo_mlp_estimate, sac_mlp, torchrl_ppo_mlp)")
    p.add_argument("--list-configs", action="store_true", help="list the packaged configs and exit")
    p.add_argument("--resume", default=None, metavar="OUT",
                   help="continue the run in OUT (stopped, killed or out of disk) from its last checkpoint")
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
    p.add_argument("--progress", dest="progress", action="store_true", default=None, help="a progress bar")
    p.add_argument("--no-progress", dest="progress", action="store_false")
    p.add_argument("--no-tensorboard", dest="tensorboard", action="store_false", default=True)
    p.add_argument("-v", "--verbose", type=int, default=1)


def default_config(name: str) -> str:
    """The path of a packaged config: for ``"ppo"`` or ``"sac"`` the recommended one of that
    algorithm (:data:`vbs_gym.tools.config_files.DEFAULTS`), else the config of that name."""
    if name in ("ppo", "sac"):
        return os.fspath(config_files.default("sb3", name))
    return os.fspath(config_files.find(name))


def _parse_hyperparams(items: Sequence[str]) -> dict[str, Any]:
    import yaml

    out = {}
    for item in items:
        key, sep, value = item.partition(":")
        if not sep or not key:
            raise OptionError(f"--hyperparams takes KEY:VALUE, got {item!r}")
        try:
            out[key] = yaml.safe_load(value)
        except yaml.YAMLError:
            raise OptionError(f"--hyperparams {item!r}: the value is not YAML") from None
    return out


def list_configs() -> str:
    """The table of ``vbs-gym train --list-configs``."""
    rows = [(c.name, f"{c.backend}/{c.algo}", c.status, c.summary) for c in config_files.listing()]
    width = [max(len(r[i]) for r in rows) for i in range(3)]
    lines = [f"{'config':<{width[0]}}  {'trainer':<{width[1]}}  {'status':<{width[2]}}  what"]
    for r in rows:
        default = any(config_files.DEFAULTS.get(k) == r[0] for k in config_files.DEFAULTS)
        lines.append(f"{r[0]:<{width[0]}}  {r[1]:<{width[1]}}  {r[2]:<{width[2]}}  {r[3]}{' (default)' if default else ''}")
    lines.append(f"(packaged in {config_files.CONFIG_DIR}; vbs-gym train --config NAME)")
    return "\n".join(lines)


#: ``vbs-gym train --backend``: the configs' backends, and SBX, which runs the SB3 configs.
CLI_BACKENDS = ("sb3", "sbx", "torchrl", "rllib")


def _fits(config_backend: str, config_algo: str, backend: str, algo: str) -> bool:
    """Whether a config of (config_backend, config_algo) runs as (backend, algo): itself, an SB3
    config on SBX, and a SAC config for SBX's CrossQ or TQC."""
    if backend == "sbx" and config_backend == "sb3":
        return algo == config_algo or (config_algo == "sac" and algo in OFF_POLICY)
    return (backend, algo) == (config_backend, config_algo)


def resolve_run(args: argparse.Namespace) -> tuple[str, str, Path]:
    """(backend, algorithm, config path) of a ``vbs-gym train`` command line: the flags where
    given, else the config's ``vbs-gym`` section, else sb3 and ppo; a flag that does not fit
    the config is an OptionError."""
    if args.config is not None:
        path = config_files.find(args.config)
        meta = config_files.info(path)
        backend, algo = args.backend or meta.backend, args.algo or meta.algo
        if not _fits(meta.backend, meta.algo, backend, algo):
            flag = "--algo" if backend == meta.backend or (backend == "sbx" and meta.backend == "sb3") else "--backend"
            raise OptionError(
                f"{flag} {algo if flag == '--algo' else backend} does not fit the config {path.name}, which is for "
                f"{meta.backend} {meta.algo}"
            )
        return backend, algo, path
    backend, algo = args.backend or "sb3", args.algo or "ppo"
    own = "sb3" if backend == "sbx" else backend
    own_algo = "sac" if backend == "sbx" and algo in OFF_POLICY else algo
    return backend, algo, config_files.default(own, own_algo)


def run(args: argparse.Namespace) -> int:
    """``vbs-gym train``: train, print the run's summary."""
    if args.list_configs:
        print(list_configs())
        return 0
    if args.resume is not None:
        progress = sys.stderr.isatty() if args.progress is None else args.progress
        summary = resume(args.resume, progress=progress)
        print(json.dumps({k: summary[k] for k in ("algo", "backend", "seed", "timesteps", "wall_s", "model")}, indent=2))
        return 0
    backend, algo, config = resolve_run(args)
    check_counts(timesteps=args.timesteps, n_envs=args.n_envs, threads=args.threads, eval_freq=args.eval_freq)
    progress = sys.stderr.isatty() if args.progress is None else args.progress
    out = args.out or os.path.join("runs", algo if backend == "sb3" else backend)
    timesteps = None if args.timesteps is None else int(args.timesteps)
    if backend == "rllib":
        raise OptionError(
            "RLlib runs in an environment of its own (ray[rllib] 2.61 pins gymnasium 1.2.2): install "
            "'vbs-gym[rllib]' in a separate venv (make test-rllib builds .venv-rllib) and run "
            f"python -m vbs_gym.tools.train_rllib --config {config}"
        )
    if backend == "torchrl":
        unused = [f for f, v in (("--hyperparams", args.hyperparams), ("--init-from", args.init_from)) if v]
        if unused:
            raise OptionError(f"{' and '.join(unused)}: not supported by the torchrl backend")
        from .train_torchrl import train as train_torchrl

        summary = train_torchrl(os.fspath(config), timesteps=timesteps, out=out, seed=args.seed, threads=args.threads,
                                progress=progress, n_envs=args.n_envs, eval_freq=args.eval_freq)
        print(json.dumps({k: summary.get(k) for k in ("algo", "seed", "timesteps", "wall_s", "policy")}, indent=2))
        return 0
    summary = train(
        algo,
        config,
        timesteps=timesteps,
        out=out,
        seed=args.seed,
        progress=progress,
        tensorboard=args.tensorboard,
        threads=args.threads,
        verbose=args.verbose,
        eval_freq=args.eval_freq,
        n_envs=args.n_envs,
        hyperparams=_parse_hyperparams(args.hyperparams),
        init_from=args.init_from,
        backend=backend,
    )
    print(json.dumps({k: summary[k] for k in ("algo", "backend", "seed", "timesteps", "wall_s", "model", "vecnormalize")},
                     indent=2))
    return 0
