# Trial (stopped at 1.0 M steps, 32 min, one core, beside sac_nstep8 and for the last 20 min a
# niced Rust test build): sac_nstep8 with learning rate 1e-3, the best SAC trial so far. Nominal
# return -4,781 at 0.2 M steps, -2,878 at 0.4 M, -2,454 at 0.6 M, -1,549 at 0.8 M (the best
# model), -1,759 at 1.0 M; success 0 on both scenarios at the end. The training episodes'
# return rose to about -460. The 0.8 M model dives and stops short: from the surface it is at
# 55.2-55.9 m from 800 s on with a 60 m target, 27.2-27.3 m with a 30 m one (seed 10000), with
# its deterministic heave/trim actions moving by 0.3-0.4 (std) on the sensor noise, 16 Wh.
VBSHover-v0:
  n_envs: 16
  n_timesteps: !!float 5e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: !!float 1e-3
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
