# Trial (stopped at 1.0 M steps, 23 min, one core, beside the run that is sac_mlp seed 1):
# sac_nstep8_lr1e-3 with batch 256 (a cheaper gradient step: about 730 env steps/s against
# 620). Nominal return -2,614 at 0.2 M steps, -2,697 at 0.4 M, -1,248 at 0.6 M, -927 at 0.8 M
# (0.326 m, 14.4 Wh, success 0.94; 10-60 m 0.588 m, success 1.0), -1,681 at 1.0 M (success 0
# nominal, 0.62 at 10-60 m): it reached the target and lost it again.
VBSHover-v0:
  n_envs: 16
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
  n_steps: 8                 # n-step returns (SB3 NStepReplayBuffer)
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
    params: {episode: {start_depth_range: [0.0, 62.0]}}
  stagger: true
  eval_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
