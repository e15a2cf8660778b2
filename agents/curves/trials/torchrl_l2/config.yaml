# Trial (stopped at 3 M frames, 15 min): torchrl_norm plus the squared-error critic loss;
# the default actor. Nominal success 0.125 at 3 M frames.
VBSHover-v0:
  n_envs: 64
  n_timesteps: !!float 7e6
  frames_per_batch: 16384
  minibatch_size: 2048
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_epsilon: 0.2
  entropy_coeff: 0.0
  critic_coeff: 0.5
  max_grad_norm: 0.5
  reward_scale: 0.01
  hidden: [64, 64]
  normalize_obs: true
  stagger: true
  critic_loss: l2
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
