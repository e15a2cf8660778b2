# SAC on VBSHover-v1 (rl-zoo3 layout; see ppo.yaml for the keys of vbs_gym.tools.train).
VBSHover-v1:
  n_envs: 16
  n_timesteps: !!float 1e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': False, 'norm_reward': True}"
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.995
  tau: 0.005
  train_freq: 1              # one gradient step per batch step (16 environment steps)
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[128, 128], log_std_init=-2.0, features_extractor_class=DepthFeatures)"
  env_kwargs:
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  termination_penalty: 500.0
  stagger: true
  eval_freq: 100000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
  checkpoint_freq: 200000
