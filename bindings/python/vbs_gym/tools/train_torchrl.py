"""Train PPO with torchrl on VBSHover-v0: GymWrapper over the native vector env.

    python agents/train_torchrl.py --config agents/configs/torchrl_ppo.yaml --out runs/torchrl --seed 0
    python -m vbs_gym.tools.train_torchrl --timesteps 1e6     # the packaged configs/torchrl_ppo.yaml

The environment is ``GymWrapper(gym.make_vec("VBSHover-v0", num_envs=N,
autoreset_mode="SameStep", ...))`` (the Rust core steps the batch), with a ``RewardScaling``
and a ``StepCounter`` transform. The policy is a TanhNormal ``ProbabilisticActor`` over an MLP,
the critic a ``ValueOperator``; ``Collector`` (``SyncDataCollector`` before torchrl 0.14) collects ``frames_per_batch`` frames,
``GAE`` computes advantages, ``ClipPPOLoss`` is minimised over minibatches drawn without
replacement from a ``LazyTensorStorage`` replay buffer.

Writes OUT/policy.pt: a deterministic ``TensorDictSequential`` (observation -> tanh(loc) =
action), saved with ``torch.save``, which ``vbs-gym eval --policy OUT/policy.pt`` runs;
OUT/checkpoint.pt (actor, critic and optimiser state dicts), OUT/eval.jsonl, OUT/run.json,
and TensorBoard scalars in OUT/tb.

This module imports torch, torchrl and tensordict (the ``torchrl`` extra) when it is imported;
nothing else imports it.
"""

from __future__ import annotations

import argparse
import json
import os
import sys
import time

import gymnasium as gym
import numpy as np
import torch
from tensordict.nn import NormalParamExtractor, TensorDictModule, TensorDictSequential
from torch import nn
try:  # torchrl >= 0.14 names the single-process collector Collector
    from torchrl.collectors import Collector
except ImportError:  # pragma: no cover - older torchrl
    from torchrl.collectors import SyncDataCollector as Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs import GymWrapper, RewardScaling, StepCounter, TransformedEnv
from torchrl.modules import MLP, ProbabilisticActor, TanhNormal, ValueOperator
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from .train import default_config, load_config, policy_env_kwargs


def make_env(n_envs: int, env_kwargs: dict, reward_scale: float, seed: int):
    kw = dict(env_kwargs)
    if isinstance(kw.get("target_depth"), list):
        kw["target_depth"] = tuple(kw["target_depth"])
    base = GymWrapper(gym.make_vec("VBSHover-v0", num_envs=n_envs, autoreset_mode="SameStep", **kw))
    env = TransformedEnv(base, RewardScaling(loc=0.0, scale=reward_scale))
    env.append_transform(StepCounter())
    env.set_seed(seed)
    return env


def make_modules(env, hidden):
    n_obs = env.observation_spec["observation"].shape[-1]
    n_act = env.action_spec.shape[-1]
    actor_net = nn.Sequential(
        MLP(in_features=n_obs, out_features=2 * n_act, num_cells=list(hidden), activation_class=nn.Tanh),
        NormalParamExtractor(scale_mapping="biased_softplus_0.4"),
    )
    actor_module = TensorDictModule(actor_net, in_keys=["observation"], out_keys=["loc", "scale"])
    actor = ProbabilisticActor(
        actor_module,
        spec=env.action_spec,
        in_keys=["loc", "scale"],
        distribution_class=TanhNormal,
        distribution_kwargs={"low": -1.0, "high": 1.0},
        return_log_prob=True,
    )
    critic = ValueOperator(
        MLP(in_features=n_obs, out_features=1, num_cells=list(hidden), activation_class=nn.Tanh),
        in_keys=["observation"],
    )
    return actor_net, actor, critic


def deterministic_policy(actor_net: nn.Module) -> TensorDictSequential:
    """observation -> action = tanh(loc): the TanhNormal's deterministic action, as a module of
    library classes only (so ``torch.load`` needs no code from this script)."""
    return TensorDictSequential(
        TensorDictModule(actor_net, in_keys=["observation"], out_keys=["loc", "scale"]),
        TensorDictModule(nn.Tanh(), in_keys=["loc"], out_keys=["action"]),
    )


def evaluate_policy(actor_net, scenarios, episodes, env_kwargs=None):
    from ..evaluation import evaluate

    pol = deterministic_policy(actor_net)

    def act(obs):
        from tensordict import TensorDict

        with torch.no_grad():
            td = TensorDict({"observation": torch.as_tensor(obs, dtype=torch.float32)}, batch_size=[obs.shape[0]])
            return pol(td)["action"].numpy()

    return evaluate([act], list(scenarios), episodes=episodes, seed=10_000, progress=False,
                    env_kwargs=dict(env_kwargs or {}))


def train(config: str, *, timesteps=None, out="runs/torchrl", seed=0, threads=1, progress=False, n_envs=None,
          eval_freq=None):
    torch.set_num_threads(threads)
    torch.manual_seed(seed)
    np.random.seed(seed)
    hp = load_config(config)
    total = int(float(timesteps if timesteps is not None else hp.get("n_timesteps", 1e6)))
    n = int(n_envs or hp.get("n_envs", 16))
    fpb = int(float(hp.get("frames_per_batch", 16384)))
    fpb = min(fpb, max(total, n))
    fpb = max(n, fpb - fpb % n)  # whole steps of the batch
    total = max(fpb, total)
    os.makedirs(out, exist_ok=True)
    env_kwargs = dict(hp.get("env_kwargs") or {})
    policy_env = policy_env_kwargs(env_kwargs)
    env = make_env(n, env_kwargs, float(hp.get("reward_scale", 1.0)), seed)
    actor_net, actor, critic = make_modules(env, hp.get("hidden", [64, 64]))
    actor(env.reset())  # initialise lazy shapes
    critic(env.reset())

    advantage = GAE(gamma=float(hp["gamma"]), lmbda=float(hp["gae_lambda"]), value_network=critic, average_gae=True)
    loss_module = ClipPPOLoss(
        actor_network=actor,
        critic_network=critic,
        clip_epsilon=float(hp.get("clip_epsilon", 0.2)),
        entropy_bonus=float(hp.get("entropy_coeff", 0.0)) > 0,
        entropy_coeff=float(hp.get("entropy_coeff", 0.0)),
        critic_coeff=float(hp.get("critic_coeff", 0.5)),
        loss_critic_type="smooth_l1",
    )
    optim = torch.optim.Adam(loss_module.parameters(), lr=float(hp.get("learning_rate", 3e-4)))
    ckw = {}
    try:  # torchrl 0.14 warns unless told whether to append the policy's transforms (none here)
        import inspect

        if "auto_register_policy_transforms" in inspect.signature(Collector.__init__).parameters:
            ckw["auto_register_policy_transforms"] = False
    except (TypeError, ValueError):  # pragma: no cover
        pass
    collector = Collector(env, actor, frames_per_batch=fpb, total_frames=total, device="cpu", **ckw)
    buffer = ReplayBuffer(storage=LazyTensorStorage(fpb), sampler=SamplerWithoutReplacement(),
                          batch_size=int(hp.get("minibatch_size", 2048)))
    writer = None
    try:
        from torch.utils.tensorboard import SummaryWriter

        writer = SummaryWriter(os.path.join(out, "tb"))
    except ImportError:  # pragma: no cover
        pass
    bar = None
    if progress:
        from tqdm import tqdm

        bar = tqdm(total=total, unit="step", file=sys.stderr)
    ef = int(float(eval_freq if eval_freq is not None else hp.get("eval_freq", 0) or 0))
    next_eval = ef
    frames = 0
    t0 = time.perf_counter()
    epochs = int(hp.get("n_epochs", 10))
    mb = int(hp.get("minibatch_size", 2048))
    grad_clip = float(hp.get("max_grad_norm", 0.5))
    for data in collector:
        frames += data.numel()
        with torch.no_grad():
            advantage(data)
        buffer.extend(data.reshape(-1))
        for _ in range(epochs):
            for _ in range(max(1, fpb // mb)):
                batch = buffer.sample()
                losses = loss_module(batch)
                loss = losses["loss_objective"] + losses["loss_critic"] + losses.get("loss_entropy", torch.zeros(()))
                optim.zero_grad()
                loss.backward()
                torch.nn.utils.clip_grad_norm_(loss_module.parameters(), grad_clip)
                optim.step()
        collector.update_policy_weights_()
        reward = float(data["next", "reward"].mean())
        if writer is not None:
            writer.add_scalar("train/reward", reward, frames)
            writer.add_scalar("train/loss_objective", float(losses["loss_objective"].detach()), frames)
            writer.add_scalar("train/loss_critic", float(losses["loss_critic"].detach()), frames)
        if bar is not None:
            bar.update(data.numel())
            bar.set_postfix(reward=f"{reward:.3f}")
        if ef and frames >= next_eval:
            next_eval += ef
            res = evaluate_policy(actor_net, hp.get("eval_scenarios") or ["nominal"], int(hp.get("eval_episodes", 8)),
                                  policy_env)
            line = {"timesteps": frames, "wall_s": round(time.perf_counter() - t0, 1)}
            for r in res.rows:
                for m in ("depth_rmse_m", "energy_wh", "success_rate", "mean_return"):
                    line[f"{r['scenario']}/{m}"] = r[m]
                    if writer is not None and r[m] is not None:
                        writer.add_scalar(f"eval/{r['scenario']}/{m}", r[m], frames)
            with open(os.path.join(out, "eval.jsonl"), "a", encoding="utf-8") as f:
                f.write(json.dumps(line) + "\n")
            print(f"[eval] {frames} steps: {line}", file=sys.stderr, flush=True)
    wall = time.perf_counter() - t0
    collector.shutdown()
    if bar is not None:
        bar.close()
    if writer is not None:
        writer.close()
    policy_path = os.path.join(out, "policy.pt")
    policy = deterministic_policy(actor_net)
    # What the policy needs of the environments (its action mode), for `vbs-gym eval`.
    policy.vbs_env_kwargs = policy_env
    torch.save(policy, policy_path)
    torch.save({"actor": actor.state_dict(), "critic": critic.state_dict(), "optim": optim.state_dict()},
               os.path.join(out, "checkpoint.pt"))
    run = {"algo": "torchrl-ppo", "config": config, "seed": seed, "timesteps": frames, "n_envs": n,
           "wall_s": round(wall, 1), "policy": policy_path, "command": " ".join(sys.argv)}
    with open(os.path.join(out, "run.json"), "w", encoding="utf-8") as f:
        json.dump(run, f, indent=2)
        f.write("\n")
    env.close()
    return run


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description="PPO (torchrl) on VBSHover-v0")
    p.add_argument("--config", default=None, help="hyperparameter YAML (default: the packaged configs/torchrl_ppo.yaml)")
    p.add_argument("--timesteps", type=float, default=None)
    p.add_argument("--out", default="runs/torchrl")
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--n-envs", type=int, default=None)
    p.add_argument("--eval-freq", type=int, default=None)
    p.add_argument("--threads", type=int, default=1)
    p.add_argument("--progress", action="store_true")
    a = p.parse_args(argv)
    run = train(a.config or default_config("torchrl_ppo"), timesteps=a.timesteps, out=a.out, seed=a.seed,
                threads=a.threads, progress=a.progress, n_envs=a.n_envs, eval_freq=a.eval_freq)
    print(json.dumps(run, indent=2))
    return 0


if __name__ == "__main__":
    sys.exit(main())
