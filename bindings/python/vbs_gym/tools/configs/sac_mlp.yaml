# SAC with SB3's plain MlpPolicy on VBSHover-v0 (rl-zoo3 layout; see ppo.yaml for the keys of
# vbs_gym.tools.train). No custom feature extractor, no LQR structure; the environment settings
# of ppo_mlp.yaml before its cubic set-point map (setpoint_exponent 3): SAC was measured with the
# linear map and has not been re-run with the cubic one (docs/agents.md).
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
