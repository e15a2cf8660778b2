# Trial (stopped at 1.0 M steps, 32 min, one core, beside sac_nstep8_lr1e-3 and for the last
# 20 min a niced Rust test build): sac_starts with 8-step returns (SB3's n_steps, the
# NStepReplayBuffer) and batch 512. About 680 env steps/s at first. Nominal return -4,277 at
# 0.2 M steps, -3,211 at 0.4 M, -3,341 at 0.8 M, -3,246 at 1.0 M; never within 1 m of the
# nominal target (success 0); at 10-60 m success 0.12 at 0.8-1.0 M. The training episodes'
# return rose to about -740 (holding the start depth: about -1,170).
VBSHover-v0:
  n_envs: 16
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 512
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
