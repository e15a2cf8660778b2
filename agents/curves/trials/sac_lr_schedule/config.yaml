# Trial (one core, beside another SAC trial): the sac_ballast_gain config at gain 0.25 with
# the learning rate falling linearly from 1e-3 to 0 over the run (`lin_1e-3`) instead of
# constant, so that the actor settles as the run ends. Seed 1, 0.6 M steps (about 950 s),
# checkpoints every 0.2 M, evaluated afterwards at the trial's gain: `vbs-gym eval --policy
# CKPT.zip@CKPT_vecnormalize.pkl --scenario nominal --scenario targets_10_60 --episodes 32
# --params GAIN.json`, GAIN.json {"action": {"ballast_gain": 0.25}}; the rows are in
# seed1/eval.jsonl.
# Result: never within 1 m of the nominal target (return -3,007, -3,050, -2,707 at 0.2, 0.4,
# 0.6 M steps), 10 m off at 10-60 m: the falling rate slowed the dive's learning before it
# could smooth anything. Stopped at one seed.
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
  learning_rate: lin_1e-3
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
    params: {action: {ballast_gain: 0.25}}
  stagger: true
  eval_freq: 0
  checkpoint_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
