# PPO with torchrl on VBSHover-v1 (GymWrapper over the native vector env, same-step autoreset),
# a plain MLP actor and critic (no feature extractor, no LQR structure), with the environment
# settings of ppo_mlp.yaml: heave/trim ballast set-points through the cubic map. The trainer keys
# (vbs_gym.tools.train_torchrl) make it the recipe SB3's PPO runs: a running observation
# normaliser averaged over every frame seen, staggered starts, a linearly decaying learning
# rate, the squared-error critic loss, a state-independent exploration scale, SB3's
# orthogonal initialisation and SB3's unsquashed Gaussian. Without the normaliser, the schedule,
# the loss and SB3's initialisation this trainer did not learn through the cubic map in 7 M
# frames (docs/agents.md, "Per seed").
VBSHover-v1:
  n_envs: 64
  # 9.01 M frames with its evaluations: 12-14 min with two runs sharing two cores. At 7 M frames
  # every seed held too, but no final policy met the 10-60 m error.
  n_timesteps: !!float 9e6
  frames_per_batch: 16384    # per collection, over all environments (256 steps each)
  minibatch_size: 2048
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_epsilon: 0.2
  entropy_coeff: 0.0
  critic_coeff: 0.5
  max_grad_norm: 0.5
  reward_scale: 0.01         # RewardScaling(loc=0, scale): hover steps ~1e-3, a crash ~63
  hidden: [64, 64]
  normalize_obs: true
  # The average over the whole run, as SB3's VecNormalize. torchrl's default decay (0.9999 per
  # frame) follows the last ~10 k frames, and with it three seeds of five lost the target or
  # never held it.
  normalize_obs_decay: 1.0
  critic_loss: l2
  # SB3's Gaussian: the env clips the sample, the deterministic action is clip(loc). With
  # torchrl's TanhNormal one seed of six did not hold the 10-60 m targets and the others were
  # 0.41-0.86 m off there.
  action_distribution: normal
  # Left at the trainer's defaults: advantage_normalization (batch: over the whole collection)
  # and adam_eps (1e-8). SB3's values (minibatch, 1e-5) were tried on eight seeds: closer at
  # 10-60 m on five seeds, further on three, and one seed of eight no longer held the 10-60 m
  # targets.
  log_std_init: -1.0
  ortho_init: true
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600

# This project's keys (vbs_gym.tools.config_files): what the config is, and the trainer's
# options that rl-zoo3 does not have.
vbs-gym:
  backend: torchrl
  algo: ppo
  status: recommended
  summary: "the default torchrl PPO config: ppo_mlp's recipe on torchrl"
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
