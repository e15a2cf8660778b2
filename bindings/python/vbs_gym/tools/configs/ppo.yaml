# PPO on VBSHover-v1 (rl-zoo3 layout; the keys below n_timesteps..policy_kwargs are rl-zoo3's,
# env_kwargs / termination_penalty / stagger / eval_* / checkpoint_freq are vbs_gym.tools.train's).
# A plain MLP policy. Tried with seed 0 and stopped at 2.5 M steps (7.8 min): at 2 M steps it
# dived part of the way (nominal return -3940; the LQR's is -690) and had not reached 60 m.
VBSHover-v1:
  n_envs: 128                # one native batch (VBSVecEnv), stepped together by the Rust core
  n_timesteps: !!float 1.2e7
  policy: 'MlpPolicy'
  # Observations are already scaled to [-1, 1] by the env; DepthFeatures adds fine-scale
  # copies of the depth error and heave velocity, so only the reward is normalised.
  normalize: "{'norm_obs': False, 'norm_reward': True}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[128, 128]), log_std_init=-1.0, features_extractor_class=DepthFeatures)"
  # Training environments: targets drawn in [10, 62] m, 600-step episodes (the dive and 6-10
  # minutes of hovering); the evaluation uses the standard 1200-step scenario suite.
  env_kwargs:
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  termination_penalty: 500.0
  stagger: true
  eval_freq: 1000000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
  checkpoint_freq: 2000000
