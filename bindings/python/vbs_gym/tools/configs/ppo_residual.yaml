# PPO residual over the paper's LQR on VBSHover-v1 (rl-zoo3 layout; see ppo.yaml for our keys).
# An experiment, not the shipped policy: with these settings (seed 2) the nominal RMSE went from
# the LQR's 0.32 m to 0.43 m in 1.5 M steps for 3 % less energy, and the run was stopped; the
# earlier variants (depth weight 2, gamma 0.995, lr 1e-4 without learned gains) did no better.
# The policy's action mean is clip(G obs, -1, 1) + MLP(DepthFeatures(obs)), G the digital LQR
# on the observation scaled element-wise by exp(10 S), S learned (vbs_gym.policies.ResidualLQRPolicy,
# learn_gain=True): the untrained policy is the LQR, and PPO learns the gains and a nonlinear
# correction (energy: the LQR chatters on sensor noise and expels deep).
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
  policy_kwargs: "dict(learn_gain=True, gain_lr_scale=10.0, net_arch=dict(pi=[64, 64], vf=[128, 128]), log_std_init=-2.0, features_extractor_class=DepthFeatures)"
  env_kwargs:
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
    reward_weights: {energy: 0.3}  # 0.3 of the default energy weight (arrival time and hover error at 1)
  termination_penalty: 500.0
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
  checkpoint_freq: 1000000
