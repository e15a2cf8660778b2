# PPO with SB3's plain MlpPolicy on the LQG's information state, trained in a disturbed sea
# (rl-zoo3 layout; the `vbs-gym` section at the end holds
# this project's keys, which rl-zoo3 ignores): ppo_mlp_estimate.yaml with
# domain randomisation and a payload release in every training episode, so that the policy
# learns to hold the depth where the LQG's model is wrong (after a release, off-nominal
# parameters), which the classical controllers without integral action cannot. 12 M steps.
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
    # A disturbed sea: domain randomisation (drag, z_G, trim mass, density, noise level) and a
    # 0.5-2 kg payload released at 200-1000 s in every episode.
    params: {randomization: {enabled: true}, water: {payload: {enabled: true}}}

# This project's keys (vbs_gym.tools.config_files): what the config is, and the trainer's
# options that rl-zoo3 does not have.
vbs-gym:
  backend: sb3
  algo: ppo
  status: recommended
  summary: "ppo_mlp_estimate trained in a disturbed sea (randomised parameters, a payload release)"
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
