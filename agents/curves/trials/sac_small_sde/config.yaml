# Trial (stopped at 0.83 M steps, 27 min, one core, the other running the fresh-clone CI for
# most of it): sac_small_raw (64x64, cubic map, raw reward) with gSDE, the exploration noise a
# function of the state resampled every 64 steps, so that a flood could last long enough to
# dive. About 500 env steps/s. Nominal return -7,316 at 0.25 M steps (idling at the surface),
# -5,515 at 0.5 M (part of the way down, never within 1 m), -7,243 at 0.75 M (the surface
# again); success 0 throughout.
VBSHover-v0:
  n_envs: 16
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': False}"
  learning_rate: !!float 3e-4
  buffer_size: 1000000
  batch_size: 256
  learning_starts: 10000
  gamma: 0.99
  tau: 0.005
  train_freq: 1              # one gradient step per batch step (16 environment steps)
  gradient_steps: 1
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  stagger: true
  eval_freq: 250000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
  use_sde: true
  sde_sample_freq: 64
  use_sde_at_warmup: true
