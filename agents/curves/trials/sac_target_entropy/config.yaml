# Trial (one core each, two runs side by side): the sac_ballast_gain config at gain 0.25 with
# SAC's target entropy set instead of SB3's default -dim(A) = -2: -6 (seeds 1 and 2: less
# exploration noise, so that the training policy acts as the deterministic one that is
# evaluated) and 0 (seed 1: more). 0.6 M steps each (te-6: 1,038 and 979 s; te0: about 930 s),
# checkpoints every 0.2 M, evaluated afterwards at the trial's gain: `vbs-gym eval --policy
# CKPT.zip@CKPT_vecnormalize.pkl --scenario nominal --scenario targets_10_60 --episodes 32
# --params GAIN.json`, GAIN.json {"action": {"ballast_gain": 0.25}}; the rows are in
# te-6/seed*/eval.jsonl and te0/seed1/eval.jsonl.
# Result, nominal: te-6 seed 1 0.634 m, 12.8 Wh, success 0.94 at 0.6 M (never within 1 m
# before); te-6 seed 2 never within 1 m (0.72 m at 10-60 m, success 0.09); te0 seed 1 2.04 m,
# 9.9 Wh, success 0.47 at 0.6 M. Neither way moved the energy below the default's (the gain
# 0.25 runs: 10.2-10.4 Wh), and both dived later.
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
  n_timesteps: !!float 6e5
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
  target_entropy: -6.0       # 0.0 in te0; SB3 default -dim(A) = -2
  policy_kwargs: "dict(net_arch=[64, 64], log_std_init=-2.0)"
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 3
    target_depth: [10.0, 62.0]
    start_depth: [0.0, 62.0]   # exploring starts (training only: the evaluation starts at the surface)
    max_episode_steps: 600
    params: {action: {ballast_gain: 0.25}}
  stagger: true
  eval_freq: 0
  checkpoint_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
