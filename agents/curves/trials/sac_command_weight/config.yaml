# Trial (one core each, two runs side by side): the SAC config with a fixed learning rate 1e-3
# and other command-smoothing weights (`action.command_weight`, everything else the same; the
# config below is w0.2). 1.2 M steps each, evaluated by the training's callback (16 episodes per
# scenario) into each seed's eval.jsonl.
# - w0.3 (seeds 1-4, 26.7-28.3 min): the recommended config before the falling learning rate;
#   its own config is w0.3/config.yaml. Seed 1 0.136 m / 7.34 Wh nominal, 0.250 m / 3.57 Wh at
#   10-60 m at 1.2 M (32 episodes of seeds 0-31: 0.149 m / 7.73 Wh, 0.258 m / 4.30 Wh); seed 2
#   never within 1 m nominal; seed 3 held the nominal target at 1.0 M and lost it; seed 4
#   0.496 m nominal, 10-60 m success 0.38 at the end.
# - w0.2 (seeds 1 and 2, 28.2-28.3 min): seed 1 0.295 m / 4.65 Wh / success 1.0 nominal at
#   0.8 M, 2.12 m at 1.0 M, 0.354 m / 5.93 Wh at 1.2 M with 10-60 m success 0.56 (0.81 m);
#   seed 2 never within 1 m nominal.
# - w0.5 (seeds 1-4, 27.9-31.6 min; seeds 3 and 4 shared the cores with short evaluations):
#   seed 1 0.141 m / 4.43 Wh nominal, 0.297 m / 3.50 Wh at 10-60 m, success 1.0 on both at
#   1.2 M (32 episodes of seeds 0-31: 0.144 m / 4.41 Wh and 0.243 m / 3.51 Wh); seed 2 within
#   1 m nominal at 0.4 and 1.0 M (0.87 and 0.62 m, 11.3 and 7.8 Wh), 1.66 m at 1.2 M; seed 3
#   0.290 m / 2.99 Wh nominal at 1.0 M (10-60 m 16.3 m, success 0.56), 4.1 m at 1.2 M; seed 4
#   0.245 m / 7.53 Wh nominal and 0.267 m at 10-60 m at 1.0 M, nominal success 0 at 1.2 M.
VBSHover-v0:
  n_envs: 16
  n_timesteps: !!float 1.2e6
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: !!float 1e-3
  buffer_size: 1000000
  batch_size: 512
  learning_starts: 10000
  gamma: 0.99
  tau: 0.005
  train_freq: 1              # one gradient step per batch step (16 environment steps)
  gradient_steps: 1
  n_steps: 16                # n-step returns
  ent_coef: 'auto'
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    start_depth: [0.0, 62.0]   # exploring starts (training only: the evaluation starts at the surface)
    max_episode_steps: 600
    params: {action: {ballast_gain: 0.25, command_weight: 0.2}}
  stagger: true
  eval_freq: 200000
  checkpoint_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
