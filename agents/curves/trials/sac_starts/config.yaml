# Trial (stopped at 0.67 M steps, 16 min, one core, beside trial sac_starts_4envs): SAC,
# 64x64, cubic map, normalised reward, 16 envs, one gradient step per batch step, with exploring
# starts (episodes start at rest at a depth drawn in [0, 62] m, episode.start_depth_range).
# About 700 env steps/s. Nominal return -3,152 at 0.2 M steps (part of the way down),
# -7,274 at 0.4 M (the surface), -5,597 at 0.6 M; success 0 throughout (0.06 at 10-60 m at
# 0.4 M). The training episodes' return stayed between -1,100 and -4,200 (a policy that stays
# at its start depth returns about -1,170 there: E|start - target| = 19.6 m, 0.1 per m and
# step, 600 steps) and the entropy coefficient fell to 8e-4.
VBSHover-v0:
  n_envs: 16
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  tau: 0.005
  train_freq: 1
  gradient_steps: 1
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
