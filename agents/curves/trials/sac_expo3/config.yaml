# Trial (stopped at 0.6 M steps, 19 min): sac_mlp.yaml with the cubic set-point map and 32
# environments. It idled at the surface (success 0, 2 Wh) at every evaluation.
VBSHover-v0:
  n_envs: 32
  n_timesteps: !!float 1.5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  tau: 0.005
  train_freq: 1              # one gradient step per batch step (32 environment steps)
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-1.0)"
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  stagger: true
  eval_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
