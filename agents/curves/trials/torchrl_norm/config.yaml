# Trial (stopped at 4 M frames, 21 min): torchrl PPO, cubic map, with observation normalisation,
# staggered starts and the linear learning-rate decay; the smooth-L1 critic loss and the
# default actor. Nominal success 0 throughout.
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
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
