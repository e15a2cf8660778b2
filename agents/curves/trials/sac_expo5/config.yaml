# Trial (stopped at 0.6 M steps, 19 min, seeds 1 and 2 side by side, one core each, with a
# few test runs beside them for the first 8 min): sac_mlp.yaml with setpoint_exponent 5 instead
# of 3, so that an action of 0.3 moves a set-point by 0.3^5 x 2.5 kg = 6 g, inside the ballast
# loop's 30 g dead band. Nominal (return, RMSE, energy, success): seed 1 -7,290 / - / 2.2 Wh / 0
# at 0.2 M, -1,080 / 0.472 m / 13.7 Wh / 0.88 at 0.4 M, -1,090 / 1.31 m / 13.8 Wh / 0 at 0.6 M;
# seed 2 never within 1 m nominal (-1,810, 8.5 Wh at 0.6 M). The energy did not fall: seed 1's
# 0.4 M policy hovers in a period-2 cycle of the heave action (-0.9, +0.74, -0.91, +0.71, ...;
# step-to-step change std 1.38 against 0.71 for the action itself), larger than the cubic
# map's, so the set-points still swing past the dead band.
# SAC with SB3's plain MlpPolicy on VBSHover-v0 (rl-zoo3 layout; see ppo.yaml for the keys of
# vbs_gym.tools.train). No custom feature extractor, no LQR structure; the environment settings
# of ppo_mlp.yaml (heave/trim set-points through the cubic map, targets in [10, 62] m, 600-step
# episodes) plus exploring starts. Two things made SAC leave the surface (docs/agents.md):
# 16-step returns (SB3's NStepReplayBuffer), which carry the slow dive's reward back to the
# action that flooded the tanks, and episodes that start at a depth drawn in [0, 62] m, so the
# hover is in the replay buffer from the start. It reaches the target but does not meet the
# energy target: its deterministic actions follow the sensor noise (about 15 Wh nominal).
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
    setpoint_exponent: 5
    target_depth: [10.0, 62.0]
    start_depth: [0.0, 62.0]   # exploring starts (training only: the evaluation starts at the surface)
    max_episode_steps: 600
  stagger: true
  eval_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
