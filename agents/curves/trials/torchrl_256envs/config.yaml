# Trial: torchrl_ppo_mlp.yaml with 256 environments instead of 64 (the same 16384 frames per
# collection, so 64 steps per environment and rollout instead of 256), to spread torchrl's
# per-call costs (normaliser, policy forward, GymWrapper) over four times the frames. Seeds 1
# and 3, two runs at a time: 7.01 M frames in 926.9 and 925.1 s (15.4 min, against 27.3 min
# with 64 environments). It learns worse: neither seed holds both scenarios at any evaluation;
# at the end seed 1 holds the nominal target (0.754 m, success 1.0) but not 10-60 m (4.92 m,
# 0.19), seed 3 the reverse (nominal success 0; 10-60 m 0.671 m, 0.81).
VBSHover-v0:
  n_envs: 256
  n_timesteps: !!float 7e6
  frames_per_batch: 16384    # per collection, over all environments (64 steps each)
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
  stagger: true
  critic_loss: l2
  log_std_init: -1.0
  ortho_init: true
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
