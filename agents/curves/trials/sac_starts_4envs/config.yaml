# Trial (stopped at 0.17 M steps, 16 min, one core, beside trial sac_starts): sac_starts with
# 4 envs, one gradient step per 4 env steps (four times the updates per sample). About 250 env
# steps/s. Nominal return -5,232 at 60 k steps, -6,028 at 120 k; success 0.
VBSHover-v0:
  n_envs: 4
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
    params: {episode: {start_depth_range: [0.0, 62.0]}}
  stagger: true
  eval_freq: 60000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
