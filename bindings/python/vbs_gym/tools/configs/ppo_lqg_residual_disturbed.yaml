# EXPERIMENT (not a recommended config; docs/experiments.md): ppo_lqg_residual.yaml trained in a
# disturbed sea, to learn the integral action the LQG lacks. Seed 4 (12 M steps): success after
# a payload release 0.12 (the LQG's 0.00, the PID's 0.88), nominal return -267 against the
# recommended config's -231.
#
# PPO residual over the tuned LQG (rl-zoo3 layout; the `vbs-gym` section at the end holds
# this project's keys, which rl-zoo3 ignores), the structured entry: the action is added to the tuned LQG's pump
# command (action_mode="residual"; the LQG's Kalman filter and gain run in the core beside the
# step), so the untrained policy's mean is the LQG, and PPO learns where to depart from it (the
# pumps' dead band and base power, the limits). The observation ends with the LQG's estimate.
# A plain MlpPolicy; the initial exploration noise is small (log_std_init -2.5, a residual of
# about 0.08 of the maximum flow) so that the first rollouts are near the LQG.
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
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-2.5)"
  # Training environments: residual pump commands over the tuned LQG, its estimate observed,
  # targets drawn in [10, 62] m, 600-step episodes, in a disturbed sea: domain randomisation
  # (drag, z_G, trim mass, density, noise) and a payload released in every episode, at 50-450 s
  # so that most of each episode follows it. The LQG has no integral action and loses the
  # depth after a release; the residual sees the depth-error integral and learns to recover.
  # The evaluation uses the standard 1200-step scenario suite.
  env_kwargs:
    action_mode: residual
    obs_estimate: true
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
    params: {randomization: {enabled: true}, water: {payload: {enabled: true, release_time: [50.0, 450.0]}}}

# This project's keys (vbs_gym.tools.config_files): what the config is, and the trainer's
# options that rl-zoo3 does not have.
vbs-gym:
  backend: sb3
  algo: ppo
  status: experiment
  summary: "ppo_lqg_residual trained in a disturbed sea (docs/experiments.md): not better than the nominal residual"
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
