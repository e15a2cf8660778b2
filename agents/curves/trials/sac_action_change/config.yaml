# Trial (stopped at 0.6 M steps, 19 min, the two weights side by side, one core each, seed 1):
# sac_mlp.yaml as it is, trained by sac_action_change.py (beside this file), which charges the
# training reward w x mean_i |a_i(t) - a_i(t-1)| per step (and (horizon + 1) x 2w more on a
# terminating step); the evaluation uses the default reward.
#   python agents/curves/trials/sac_action_change/sac_action_change.py --weight 0.05 --seed 1 --out DIR
# Nominal (return, RMSE, energy, success) and 10-60 m success:
#   w 0.05: -6,450 / - / 6.7 Wh / 0 at 0.2 M; -1,210 / 0.784 m / 14.7 Wh / 1.0 at 0.4 M (10-60 m:
#           0.567 m, 11.2 Wh, success 1.0); -11,400 / 13.7 m / 4.7 Wh / 0.19 at 0.6 M (10-60 m 0.94)
#   w 0.02: -3,730, -3,260, -1,980 at 0.2, 0.4, 0.6 M, never within 1 m nominal; 10-60 m success
#           0.06, 0.19, 0.50
# The 0.4 M policy of w 0.05 still swings its actions (action_cycle.py: heave std 0.54 and
# change std 0.66, trim 0.58 and 0.91, noise on; 12.9 Wh with the noise off).
VBSHover-v0:
  n_envs: 16
  n_timesteps: !!float 1.2e6   # about 30 minutes on one core here (gradient-bound)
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
  stagger: true
  eval_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
