# Trial (one core each, two runs side by side): sac_mlp.yaml with the ballast loop's gain
# (`action.ballast_gain`, docs/model.md section 12) lowered from 1 through `params`, so that a
# set-point error up to 0.083 kg / gain (0.33 kg at 0.25, 0.83 kg at 0.1) asks for a
# proportional flow instead of the full-flow step: a test of the guess that SAC's critic is
# flat over most of the set-point range. g0.25 ran 0.6 M steps (1,046 and 993 s), g0.1 1.2 M
# (2,493 and 2,591 s), with checkpoints every 0.2 M and no evaluation in training (the
# callback would evaluate at the default gain). Each checkpoint evaluated afterwards, 32
# episodes at the trial's gain: `vbs-gym eval --policy CKPT.zip@CKPT_vecnormalize.pkl
# --scenario nominal --scenario targets_10_60 --episodes 32 --params GAIN.json` with GAIN.json
# {"action": {"ballast_gain": 0.25}} (or 0.1); the rows are in each seed's eval.jsonl.
# Result, nominal: g0.25 seed 2 0.179 m, 10.35 Wh, success 1.0 at 0.6 M (seed 1: 0.489 m,
# 10.2 Wh, 0.94 at 0.6 M); g0.1 seed 2 best 0.126 m, 9.52 Wh at 0.8 M, then 1.0-1.3 m; seed 1
# never within 1 m. Neither meets the 7.05 Wh target: a gentler loop did not stop the pumping.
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
  n_timesteps: !!float 6e5   # 1.2e6 in g0.1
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
    params: {action: {ballast_gain: 0.25}}   # 0.1 in g0.1
  stagger: true
  eval_freq: 0
  checkpoint_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
