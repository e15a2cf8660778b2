# Second stage of ppo_lqr_gains.yaml: started from its model (--init-from), the same policy
# and hyperparameters with five times the energy weight in the training reward, for 4e6 steps.
VBSHover-v1:
  n_envs: 128
  n_timesteps: !!float 4e6
  policy: 'ResidualLQRPolicy'
  normalize: "{'norm_obs': False, 'norm_reward': True}"
  n_steps: 256
  batch_size: 4096
  n_epochs: 10
  gamma: 0.99
  gae_lambda: 0.9
  learning_rate: lin_2e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(learn_gain=True, gain_lr_scale=20.0, residual=False, net_arch=dict(pi=[16], vf=[128, 128]), log_std_init=-2.0, features_extractor_class=DepthFeatures)"
  env_kwargs:
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
    reward_weights: {energy: 0.5}  # half the default energy weight (arrival time and hover error at 1)
  termination_penalty: 500.0
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
  checkpoint_freq: 1000000
