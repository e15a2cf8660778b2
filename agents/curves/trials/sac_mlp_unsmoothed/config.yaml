# Trial: the first recommended sac_mlp.yaml (until command smoothing), kept with its two seeds'
# curves. Seed 1 (1.3 M steps, 31 min, beside other trials) held the nominal target at 0.2,
# 0.6 and 1.0 M steps with 14-17 Wh and lost it at 1.2 M; seed 2 (1.2 M steps, 28.7 min) never
# came within 1 m of the nominal target. docs/agents.md, SAC.
# SAC with SB3's plain MlpPolicy on VBSHover-v0 (rl-zoo3 layout; see ppo.yaml for the keys of
# vbs_gym.tools.train). No custom feature extractor, no LQR structure; the environment settings
# of ppo_mlp.yaml (heave/trim set-points through the cubic map, targets in [10, 62] m, 600-step
# episodes) plus exploring starts. Two things made SAC leave the surface (docs/agents.md):
# 16-step returns (SB3's NStepReplayBuffer), which carry the slow dive's reward back to the
# action that flooded the tanks, and episodes that start at a depth drawn in [0, 62] m, so the
# hover is in the replay buffer from the start. It reaches the target but does not meet the
# energy target (about 15 Wh nominal): its deterministic actions swing from step to step, half
# on the sensor noise and half in a cycle that stays without it (docs/agents.md, SAC).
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
