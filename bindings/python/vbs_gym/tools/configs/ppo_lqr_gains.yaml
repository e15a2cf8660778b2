# PPO on VBSHover-v1 tuning the paper's LQR gains (rl-zoo3 layout; see ppo.yaml for our keys).
# The policy's action mean is clip((G * exp(20 S)) obs, -1, 1): G the digital LQR on the scaled
# observation (so the untrained policy is the LQR), S (2 x 9) learned element-wise log scales
# (vbs_gym.policies.ResidualLQRPolicy with learn_gain=True, residual=False); Gaussian exploration
# with a learned std; the critic is an MLP. The env's own reward (default weights).
VBSHover-v1:
  n_envs: 128
  n_timesteps: !!float 6e6
  policy: 'ResidualLQRPolicy'
  normalize: "{'norm_obs': False, 'norm_reward': True}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.9
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(learn_gain=True, gain_lr_scale=20.0, residual=False, net_arch=dict(pi=[16], vf=[128, 128]), log_std_init=-2.0, features_extractor_class=DepthFeatures)"
  env_kwargs:
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  termination_penalty: 500.0
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
  checkpoint_freq: 1000000
