# PPO residual over the tuned LQG, preference-conditioned (rl-zoo3 layout; the `vbs-gym` section at the end holds
# this project's keys, which rl-zoo3 ignores): ppo_lqg_residual.yaml's structured entry, with each training
# episode's objective weights drawn on the whole simplex (preference="simplex", docs/model.md
# section 12) and shown in the observation, so that one residual policy learns the trade-offs
# around the LQG. The LQG dives whatever the weights, so the simplex's low arrival-time
# weights do not stop the dive as they do a plain MLP's (docs/experiments.md, rows 4 and 10).
# A larger initial exploration noise than the single-weight residual (log_std_init -1.5).
VBSHover-v1:
  n_envs: 64                 # one native batch (VBSVecEnv)
  n_timesteps: !!float 12e6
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
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.5)"
  # Training environments: residual pump commands over the tuned LQG, its estimate observed,
  # targets drawn in [10, 62] m, 600-step episodes, the objective weights drawn per episode on
  # the simplex and observed. The evaluation uses the standard 1200-step suite.
  env_kwargs:
    action_mode: residual
    obs_estimate: true
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
    preference: simplex

# This project's keys (vbs_gym.tools.config_files): what the config is, and the trainer's
# options that rl-zoo3 does not have.
vbs-gym:
  backend: sb3
  algo: ppo
  status: recommended
  summary: "a preference-conditioned residual over the tuned LQG (weights drawn on the simplex)"
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
