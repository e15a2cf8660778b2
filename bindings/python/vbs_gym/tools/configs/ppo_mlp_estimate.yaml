# PPO with SB3's plain MlpPolicy on the LQG's information state (rl-zoo3 layout; the `vbs-gym` section at the end holds
# this project's keys, which rl-zoo3 ignores): the observation ends with the tuned LQG's Kalman estimate
# (obs_estimate, docs/model.md section 12), which the core computes beside the step. Otherwise
# ppo_mlp.yaml: the fair comparison with the LQG, which sees that estimate.
VBSHover-v1:
  n_envs: 64                 # one native batch (VBSVecEnv)
  n_timesteps: !!float 8e6
  policy: 'MlpPolicy'
  # clip_reward is lifted so that the normalised reward keeps the termination cost's ordering
  # (with SB3's default of 10 a crash would cost the same as a few bad steps).
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  n_steps: 256
  batch_size: 2048
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"
  # Training environments: heave/trim ballast set-points through a cubic map (fine near
  # neutral, where the vehicle hovers), targets drawn in [10, 62] m, 600-step episodes; the
  # evaluation uses the standard 1200-step scenario suite.
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
    obs_estimate: true

# This project's keys (vbs_gym.tools.config_files): what the config is, and the trainer's
# options that rl-zoo3 does not have.
vbs-gym:
  backend: sb3
  algo: ppo
  status: recommended
  summary: "the default PPO config: a plain MLP on the sensors and the LQG's Kalman estimate (the best single-weight plain MLP)"
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
