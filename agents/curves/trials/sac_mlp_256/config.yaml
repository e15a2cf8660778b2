# The earlier sac_mlp.yaml (until this trial set replaced it): a 256x256 network, the linear
# set-point map, 1-step returns, surface starts. Seeds 1 and 2 were stopped by hand at 0.5 M
# steps (19 min) and 0.25 M (10 min), about 450 env steps/s, gradient-bound; neither held a
# depth (docs/agents.md).
VBSHover-v0:
  n_envs: 16
  n_timesteps: !!float 3e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  tau: 0.005
  train_freq: 1              # one gradient step per batch step (16 environment steps)
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[256, 256], log_std_init=-1.0)"
  env_kwargs:
    action_mode: heave_trim
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  stagger: true
  eval_freq: 250000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
