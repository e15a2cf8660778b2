# Trial (stopped at 0.5 M steps, 12 min, one core): sac_mlp.yaml with the PPO configs' 64x64
# network and cubic set-point map, and the raw reward (no reward normalisation: VecNormalize
# divides the reward by the std of the return, which the termination cost dominates, so that
# hover costs fall far below the entropy bonus). About 660 env steps/s. It idled at the surface
# (success 0, 2.7-4.4 Wh) at both evaluations, as every SAC trial before it; a first run with
# the normalised reward (same network) idled likewise at 0.25 M steps and was stopped.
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
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-1.0)"
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  stagger: true
  eval_freq: 250000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
