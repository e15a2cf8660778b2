"""Train PPO with torchrl on VBSHover-v1: GymWrapper over the native vector env.

    vbs-gym train --backend torchrl --out runs/torchrl --seed 0     # the packaged torchrl_ppo_mlp.yaml
    vbs-gym train --config torchrl_ppo_mlp --timesteps 1e6

The environment is ``GymWrapper(gym.make_vec("VBSHover-v1", num_envs=N,
autoreset_mode="SameStep", ...))`` (the Rust core steps the batch), with a ``RewardScaling``
and a ``StepCounter`` transform. The training envs hand torchrl only the true final observations
of the info (:class:`FinalObservationInfo`): training reads nothing else of it, and converting
the other entries at every step cost a sixth of a run's wall time.

Config keys beside the PPO hyperparameters:

- ``env_kwargs``: keywords of ``gym.make_vec`` for the training environments;
- ``reward_scale``: the ``RewardScaling`` factor;
- ``normalize_obs``: a running observation normaliser (torchrl's ``VecNormV2``, per entry
  over the batch, with its variance kept from going negative (:class:`StableVecNorm`), then
  clipped to +-10 as SB3's ``VecNormalize`` does); the saved policy
  carries the final statistics as a frozen first layer, so it takes the raw observation;
- ``normalize_obs_decay``: the normaliser's ``decay``. torchrl's default, 0.9999 per frame, is
  a moving average over the last ~10 k frames (with 64 environments, 156 steps of the batch):
  the statistics follow the current collection. 1.0 averages over every frame seen, as SB3's
  ``VecNormalize`` does, so the policy's input scale settles as training goes on;
- ``stagger``: start the environments at random points of an episode, as
  :mod:`vbs_gym.tools.train`'s ``stagger`` does for SB3 (:class:`StaggeredStart`);
- ``learning_rate``: a number, or ``lin_<x>`` for rl-zoo3's linear decay from x to 0;
- ``log_std_init``, ``ortho_init``: SB3's actor (a state-independent scale, orthogonal
  initialisation), see :func:`make_modules`;
- ``critic_loss``: ``ClipPPOLoss``'s ``loss_critic_type`` (``"smooth_l1"``, the default, or
  ``"l2"``, SB3's);
- ``action_distribution``: ``"tanh_normal"`` (the default, torchrl's tutorial: a Gaussian
  squashed by tanh, the deterministic action tanh(loc)) or ``"normal"`` (SB3's PPO: an
  unsquashed Gaussian whose samples the environment clips to [-1, 1], the log-probability
  taken on the sample; the deterministic action clip(loc, -1, 1));
- ``advantage_normalization``: ``"batch"`` (the default: ``GAE(average_gae=True)`` standardises
  the advantages over the whole collection) or ``"minibatch"`` (SB3's PPO: ``ClipPPOLoss``
  standardises them over each minibatch it is given);
- ``adam_eps``: Adam's ``eps`` (torch's default 1e-8; SB3's policies use 1e-5).

The keys after ``reward_scale`` are off by default (``normalize_obs_decay`` is then torchrl's
0.9999), and the packaged ``torchrl_ppo_mlp.yaml`` sets them all.
The policy is a ``ProbabilisticActor`` (TanhNormal or Normal) over an MLP, the critic a ``ValueOperator``; ``Collector`` (``SyncDataCollector`` before torchrl 0.14) collects ``frames_per_batch`` frames,
``GAE`` computes advantages, ``ClipPPOLoss`` is minimised over minibatches drawn without
replacement from a ``LazyTensorStorage`` replay buffer.

Writes OUT/policy.pt: a deterministic ``TensorDictSequential`` (raw observation -> the frozen
normaliser, if any -> the deterministic action, tanh(loc) or clip(loc)), saved with ``torch.save``, which ``vbs-gym eval --policy OUT/policy.pt`` runs;
OUT/checkpoint.pt (actor, critic and optimiser state dicts), OUT/eval.jsonl, OUT/run.json,
and TensorBoard scalars in OUT/tb. At each evaluation it also writes the policy evaluated, as
OUT/policies/policy_<frames>.pt (the same format as policy.pt), so that a point of the curve
can be shipped or evaluated again.

This module imports torch, torchrl and tensordict (the ``torchrl`` extra) when it is imported;
nothing else imports it.
"""

from __future__ import annotations

import copy
import json
import os
import sys
import time

import gymnasium as gym
import numpy as np
import torch
from tensordict.nn import AddStateIndependentNormalScale, NormalParamExtractor, TensorDictModule, TensorDictSequential
from torch import nn
try:  # torchrl >= 0.14 names the single-process collector Collector
    from torchrl.collectors import Collector
except ImportError:  # pragma: no cover - older torchrl
    from torchrl.collectors import SyncDataCollector as Collector
from torchrl.data import LazyTensorStorage, ReplayBuffer, SamplerWithoutReplacement
from torchrl.envs import ClipTransform, GymWrapper, RewardScaling, StepCounter, TransformedEnv, VecNormV2
from torchrl.modules import MLP, IndependentNormal, ProbabilisticActor, TanhNormal, ValueOperator
from torchrl.objectives import ClipPPOLoss
from torchrl.objectives.value import GAE

from .config_files import load as load_config
from .trainer_common import check_counts, policy_env_kwargs, staggered_start

OBS_CLIP = 10.0  # the normalised observation's bound (SB3 VecNormalize's clip_obs)
DEFAULT_NORM_DECAY = 0.9999  # torchrl VecNormV2's own default: a moving average over ~10 k frames
DEFAULT_ACTION_DISTRIBUTION = "tanh_normal"  # torchrl's tutorial actor
# advantage_normalization -> standardised by GAE over the collection, or by the loss per minibatch
ADVANTAGE_NORMALIZATIONS = ("batch", "minibatch")
DEFAULT_ADVANTAGE_NORMALIZATION = "batch"  # GAE(average_gae=True), torchrl's tutorial
DEFAULT_ADAM_EPS = 1e-8  # torch.optim.Adam's own default
# action_distribution -> (distribution class, its keywords, the deterministic action's squash)
ACTION_DISTRIBUTIONS = {
    "tanh_normal": (TanhNormal, {"low": -1.0, "high": 1.0}, nn.Tanh),
    # SB3's: no squash in the distribution; the env clips the sample (VBSHover's action handling
    # clips every finite action to [-1, 1]), and the deterministic action is the clipped mean.
    "normal": (IndependentNormal, {}, lambda: nn.Hardtanh(-1.0, 1.0)),
}


def _advantage_normalization(name: str) -> str:
    if name not in ADVANTAGE_NORMALIZATIONS:
        raise ValueError(f"advantage_normalization must be one of {', '.join(ADVANTAGE_NORMALIZATIONS)}, got {name!r}")
    return name


def _action_distribution(name: str) -> str:
    if name not in ACTION_DISTRIBUTIONS:
        raise ValueError(f"action_distribution must be one of {sorted(ACTION_DISTRIBUTIONS)}, got {name!r}")
    return name


class StableVecNorm(VecNormV2):
    """torchrl's ``VecNormV2`` with a variance that cannot go negative.

    ``VecNormV2`` keeps running means of x and x^2 in float32 and takes the variance as
    E[x^2] - E[x]^2. For an entry that sits at +-1 in nearly every environment (the saturated
    ``depth_error_fine`` of vehicles still far from their targets) the two cancel, the
    difference can come out a little below zero, and its square root is NaN: every normalised
    observation, and so every action, is then NaN (``torchrl_ppo_mlp.yaml`` with seed 5 stopped
    on an ``ActionError`` after 115 k frames). After each update this keeps the running E[x^2]
    at least E[x]^2, so the scale is at least ``eps``, as for an entry that has not varied. Where
    the variance stays positive nothing changes, to the bit."""

    def _stateful_update(self, data):
        super()._stateful_update(data)  # called after the statistics are initialised
        for key in self._var.keys(True, True):
            second_moment = self._var.get(key)
            torch.maximum(second_moment, self._loc.get(key).pow(2), out=second_moment)


class _TrainingWrapper(gym.vector.VectorWrapper):
    """A vector wrapper that keeps the wrapped env's ``autoreset_mode`` visible."""

    @property
    def autoreset_mode(self):  # torchrl's GymWrapper reads it off the env it is given
        return self.env.autoreset_mode


class StaggeredStart(_TrainingWrapper):
    """On a full reset, step the batch with zero commands and reset environment ``i`` so that
    it ends ``k_i`` steps into a fresh episode, ``k_i`` uniform over the horizon (its own
    generator, seeded). The vehicles rest where their episodes started meanwhile (see
    :func:`vbs_gym.tools.trainer_common.staggered_start`), so this only shortens the first episode of
    each, and one collection holds dives and hovering alike. Partial resets
    (``options["reset_mask"]``) pass through."""

    def __init__(self, env: gym.vector.VectorEnv, horizon: int, seed: int | None = None):
        super().__init__(env)
        self.horizon = int(horizon)
        self.rng = np.random.default_rng(seed)

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        if options and "reset_mask" in options:
            return obs, info
        zero = np.zeros(self.action_space.shape, dtype=np.float32)
        return (
            staggered_start(
                obs,
                self.num_envs,
                self.horizon,
                self.rng,
                step_zero=lambda: self.env.step(zero)[0],
                reset_masked=lambda mask: self.env.reset(options={"reset_mask": mask})[0],
            ),
            info,
        )


class FinalObservationInfo(_TrainingWrapper):
    """Pass on only the info entries that torchrl's ``GymWrapper`` needs to train:
    ``final_obs`` and its mask (the true last observation of an episode that the same-step
    autoreset replaced). Training reads no other info entry, and torchrl's info reader
    converts every entry it is given to tensors at every step: with the env's 13 entries, their
    masks and ``final_info`` it was the largest single cost of the collection (issue 15's
    profile). The evaluation runs on its own environments, with the full info."""

    KEYS = ("final_obs", "_final_obs")

    def _keep(self, info):
        return {k: info[k] for k in self.KEYS if k in info}

    def reset(self, *, seed=None, options=None):
        obs, info = self.env.reset(seed=seed, options=options)
        return obs, self._keep(info)

    def step(self, actions):
        obs, reward, terminated, truncated, info = self.env.step(actions)
        return obs, reward, terminated, truncated, self._keep(info)


def make_env(n_envs: int, env_kwargs: dict, reward_scale: float, seed: int, *, normalize_obs: bool = False,
             normalize_obs_decay: float = DEFAULT_NORM_DECAY, stagger: bool = False):
    if normalize_obs and not 0.0 < normalize_obs_decay <= 1.0:  # before anything is built
        raise ValueError(f"normalize_obs_decay must be in (0, 1], got {normalize_obs_decay}")
    kw = dict(env_kwargs)
    if isinstance(kw.get("target_depth"), list):
        kw["target_depth"] = tuple(kw["target_depth"])
    vec = gym.make_vec("VBSHover-v1", num_envs=n_envs, autoreset_mode="SameStep", **kw)
    if stagger:
        vec = StaggeredStart(vec, vec.max_episode_steps, seed=seed)
    vec = FinalObservationInfo(vec)
    env = TransformedEnv(GymWrapper(vec), RewardScaling(loc=0.0, scale=reward_scale))
    if normalize_obs:
        env.append_transform(StableVecNorm(in_keys=["observation"], decay=normalize_obs_decay,
                                           reduce_batch_dims=True))
        # As SB3's VecNormalize: an entry that has barely varied yet cannot blow up.
        env.append_transform(ClipTransform(in_keys=["observation"], low=-OBS_CLIP, high=OBS_CLIP))
    env.append_transform(StepCounter())
    env.set_seed(seed)
    return env


def observation_norm(env) -> tuple[torch.Tensor, torch.Tensor] | None:
    """The (loc, scale) of the env's running observation normaliser, or None without one."""
    for t in env.transform:
        if isinstance(t, VecNormV2):
            norm = t.to_observation_norm()
            return norm.loc.detach().clone(), norm.scale.detach().clone().clamp_min(norm.eps)
    return None


def normalised_actor(actor_net: nn.Module, loc: torch.Tensor, scale: torch.Tensor) -> nn.Module:
    """``actor_net`` behind the normaliser it was trained with, frozen: a diagonal
    ``nn.Linear`` computing (x - loc) / scale, then the clip to +-OBS_CLIP, so the module
    takes the raw observation (library classes only, for ``torch.load``)."""
    import copy

    n = loc.numel()
    affine = nn.Linear(n, n)
    with torch.no_grad():
        affine.weight.copy_(torch.diag(1.0 / scale))
        affine.bias.copy_(-loc / scale)
    return nn.Sequential(affine, nn.Hardtanh(-OBS_CLIP, OBS_CLIP), copy.deepcopy(actor_net))


def make_modules(env, hidden, *, log_std_init: float | None = None, ortho_init: bool = False,
                 action_distribution: str = DEFAULT_ACTION_DISTRIBUTION):
    """Actor (TanhNormal, or with ``action_distribution="normal"`` SB3's unsquashed Gaussian)
    and value critic, MLPs with tanh. By default the actor's last layer
    gives loc and a state-dependent scale (torchrl's tutorial). With ``log_std_init`` the
    scale is one learned parameter per action entry, exp(log_std_init) at the start (SB3's
    PPO); with ``ortho_init`` the layers start orthogonal with SB3's gains (sqrt 2 hidden,
    0.01 for the actor's output, so the untrained mean is near 0 everywhere, 1 for the
    critic's)."""
    n_obs = env.observation_spec["observation"].shape[-1]
    n_act = env.action_spec.shape[-1]
    if log_std_init is None:
        mlp = MLP(in_features=n_obs, out_features=2 * n_act, num_cells=list(hidden), activation_class=nn.Tanh)
        actor_net = nn.Sequential(mlp, NormalParamExtractor(scale_mapping="biased_softplus_0.4"))
    else:
        mlp = MLP(in_features=n_obs, out_features=n_act, num_cells=list(hidden), activation_class=nn.Tanh)
        actor_net = nn.Sequential(mlp, AddStateIndependentNormalScale(n_act, scale_mapping="exp",
                                                                      init_value=float(log_std_init)))
    critic_mlp = MLP(in_features=n_obs, out_features=1, num_cells=list(hidden), activation_class=nn.Tanh)
    if ortho_init:
        _orthogonal(mlp, 0.01)
        _orthogonal(critic_mlp, 1.0)
    dist_class, dist_kwargs, _ = ACTION_DISTRIBUTIONS[_action_distribution(action_distribution)]
    actor_module = TensorDictModule(actor_net, in_keys=["observation"], out_keys=["loc", "scale"])
    actor = ProbabilisticActor(
        actor_module,
        spec=env.action_spec,
        in_keys=["loc", "scale"],
        distribution_class=dist_class,
        distribution_kwargs=dict(dist_kwargs),
        return_log_prob=True,
    )
    critic = ValueOperator(critic_mlp, in_keys=["observation"])
    return actor_net, actor, critic


def _orthogonal(mlp: nn.Module, out_gain: float) -> None:
    """SB3's initialisation: orthogonal weights (gain sqrt 2, the last layer ``out_gain``),
    zero biases."""
    layers = [m for m in mlp.modules() if isinstance(m, nn.Linear)]
    for i, layer in enumerate(layers):
        nn.init.orthogonal_(layer.weight, gain=out_gain if i == len(layers) - 1 else np.sqrt(2))
        nn.init.zeros_(layer.bias)


def deterministic_policy(actor_net: nn.Module,
                         action_distribution: str = DEFAULT_ACTION_DISTRIBUTION) -> TensorDictSequential:
    """observation -> the distribution's deterministic action: tanh(loc) for the TanhNormal,
    clip(loc, -1, 1) for SB3's Gaussian; a module of library classes only (so ``torch.load``
    needs no code from this script)."""
    squash = ACTION_DISTRIBUTIONS[_action_distribution(action_distribution)][2]
    return TensorDictSequential(
        TensorDictModule(actor_net, in_keys=["observation"], out_keys=["loc", "scale"]),
        TensorDictModule(squash(), in_keys=["loc"], out_keys=["action"]),
    )


def evaluate_policy(actor_net, scenarios, episodes, env_kwargs=None, action_distribution=DEFAULT_ACTION_DISTRIBUTION):
    from ..evaluation import evaluate

    pol = deterministic_policy(actor_net, action_distribution)

    def act(obs):
        from tensordict import TensorDict

        with torch.no_grad():
            td = TensorDict({"observation": torch.as_tensor(obs, dtype=torch.float32)}, batch_size=[obs.shape[0]])
            return pol(td)["action"].numpy()

    return evaluate([act], list(scenarios), episodes=episodes, seed=10_000, progress=False,
                    env_kwargs=dict(env_kwargs or {}))


def raw_observation_actor(actor_net: nn.Module, env) -> nn.Module:
    """The actor network as it acts on the raw observation (the normaliser folded in)."""
    norm = observation_norm(env)
    return actor_net if norm is None else normalised_actor(actor_net, *norm)


def make_loss(actor, critic, hp: dict) -> tuple[GAE, ClipPPOLoss]:
    """The advantage estimator and PPO loss of the config ``hp``. With ``advantage_normalization:
    minibatch`` the loss standardises the advantages of each minibatch (SB3's PPO); with
    ``batch``, the default, ``GAE`` standardises them over the whole collection."""
    per_minibatch = _advantage_normalization(str(hp.get("advantage_normalization", DEFAULT_ADVANTAGE_NORMALIZATION))) == "minibatch"
    advantage = GAE(gamma=float(hp["gamma"]), lmbda=float(hp["gae_lambda"]), value_network=critic,
                    average_gae=not per_minibatch)
    loss_module = ClipPPOLoss(
        actor_network=actor,
        critic_network=critic,
        clip_epsilon=float(hp.get("clip_epsilon", 0.2)),
        entropy_bonus=float(hp.get("entropy_coeff", 0.0)) > 0,
        entropy_coeff=float(hp.get("entropy_coeff", 0.0)),
        critic_coeff=float(hp.get("critic_coeff", 0.5)),
        loss_critic_type=str(hp.get("critic_loss", "smooth_l1")),
        normalize_advantage=per_minibatch,
    )
    return advantage, loss_module


def save_policy(actor_net: nn.Module, action_distribution: str, env_kwargs: dict, path: str) -> None:
    """Save the deterministic policy of ``actor_net`` with ``torch.save``, as ``vbs-gym eval
    --policy`` loads it; its ``vbs_env_kwargs`` are what it needs of the environments (its action
    mode). The module is a copy: training goes on changing ``actor_net``."""
    policy = deterministic_policy(copy.deepcopy(actor_net), action_distribution)
    policy.vbs_env_kwargs = env_kwargs
    os.makedirs(os.path.dirname(path) or ".", exist_ok=True)
    torch.save(policy, path)


def _learning_rate(value) -> tuple[float, bool]:
    """(initial rate, linear decay?) from a number or rl-zoo3's ``lin_<x>``."""
    if isinstance(value, str) and value.startswith("lin_"):
        return float(value[4:]), True
    return float(value), False


def train(config: str, *, timesteps=None, out="runs/torchrl", seed=0, threads=1, progress=False, n_envs=None,
          eval_freq=None):
    check_counts(timesteps=timesteps, n_envs=n_envs, threads=threads, eval_freq=eval_freq)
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
    distribution = _action_distribution(str(hp.get("action_distribution", DEFAULT_ACTION_DISTRIBUTION)))
    _advantage_normalization(str(hp.get("advantage_normalization", DEFAULT_ADVANTAGE_NORMALIZATION)))  # before anything is built
    adam_eps = float(hp.get("adam_eps", DEFAULT_ADAM_EPS))
    if not adam_eps > 0.0:
        raise ValueError(f"adam_eps must be a positive number, got {hp.get('adam_eps')!r}")
    os.makedirs(out, exist_ok=True)
    env_kwargs = dict(hp.get("env_kwargs") or {})
    policy_env = policy_env_kwargs(env_kwargs)
    env = make_env(n, env_kwargs, float(hp.get("reward_scale", 1.0)), seed,
                   normalize_obs=bool(hp.get("normalize_obs", False)),
                   normalize_obs_decay=float(hp.get("normalize_obs_decay", DEFAULT_NORM_DECAY)),
                   stagger=bool(hp.get("stagger", False)))
    actor_net, actor, critic = make_modules(env, hp.get("hidden", [64, 64]), log_std_init=hp.get("log_std_init"),
                                            ortho_init=bool(hp.get("ortho_init", False)),
                                            action_distribution=distribution)
    actor(env.reset())  # initialise lazy shapes
    critic(env.reset())

    advantage, loss_module = make_loss(actor, critic, hp)
    lr, lr_decay = _learning_rate(hp.get("learning_rate", 3e-4))
    optim = torch.optim.Adam(loss_module.parameters(), lr=lr, eps=adam_eps)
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
        if lr_decay:  # rl-zoo3's lin_<x>: x times the fraction of the run still to come
            for group in optim.param_groups:
                group["lr"] = lr * max(0.0, 1.0 - (frames - data.numel()) / total)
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
                grad_norm = torch.nn.utils.clip_grad_norm_(loss_module.parameters(), grad_clip)
                optim.step()
        collector.update_policy_weights_()
        reward = float(data["next", "reward"].mean())
        if writer is not None:
            writer.add_scalar("train/reward", reward, frames)
            writer.add_scalar("train/loss_objective", float(losses["loss_objective"].detach()), frames)
            writer.add_scalar("train/loss_critic", float(losses["loss_critic"].detach()), frames)
            writer.add_scalar("train/grad_norm", float(grad_norm), frames)  # the last update's, before the clip
        if bar is not None:
            bar.update(data.numel())
            bar.set_postfix(reward=f"{reward:.3f}")
        if ef and frames >= next_eval:
            next_eval += ef
            evaluated = raw_observation_actor(actor_net, env)
            res = evaluate_policy(evaluated, hp.get("eval_scenarios") or ["nominal"],
                                  int(hp.get("eval_episodes", 8)), policy_env, distribution)
            save_policy(evaluated, distribution, policy_env, os.path.join(out, "policies", f"policy_{frames}.pt"))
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
    save_policy(raw_observation_actor(actor_net, env), distribution, policy_env, policy_path)
    norm = observation_norm(env)
    torch.save({"actor": actor.state_dict(), "critic": critic.state_dict(), "optim": optim.state_dict(),
                "observation_norm": None if norm is None else {"loc": norm[0], "scale": norm[1]}},
               os.path.join(out, "checkpoint.pt"))
    run = {"algo": "torchrl-ppo", "config": config, "seed": seed, "timesteps": frames, "n_envs": n,
           "wall_s": round(wall, 1), "policy": policy_path, "command": " ".join(sys.argv)}
    with open(os.path.join(out, "run.json"), "w", encoding="utf-8") as f:
        json.dump(run, f, indent=2)
        f.write("\n")
    env.close()
    return run
