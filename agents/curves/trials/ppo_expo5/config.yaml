# Trial (after the choice; seeds 1 and 2, 8 M steps, 16.9 and 15.4 min, one core each, beside a
# fresh-clone CI run): ppo_mlp.yaml with setpoint_exponent 5 instead of 3. Last evaluation
# (16 episodes, seeds 10000-10015), nominal and 10-60 m (RMSE, energy; success 1.0 throughout):
#   seed 1: 0.221 m / 3.45 Wh, 0.180 m / 2.24 Wh  (ppo_mlp seed 1: 0.204 m / 3.61 Wh, 0.254 m / 4.33 Wh)
#   seed 2: 0.258 m / 2.55 Wh, 0.142 m / 1.84 Wh  (ppo_mlp seed 2: 0.204 m / 2.70 Wh, 0.202 m / 2.26 Wh)
# On the front's 32 episodes (seeds 0-31; `vbs-gym eval --scenario nominal --scenario
# targets_10_60 --episodes 32`): seed 1 0.221 m / 3.45 Wh nominal, 0.183 m / 2.47 Wh at 10-60 m;
# seed 2 0.269 m / 2.59 Wh, 0.174 m / 2.07 Wh; the shipped ppo_mlp.zip (cubic map) 0.113 m /
# 4.29 Wh, 0.148 m / 3.44 Wh. Less energy (half the pump reversals: 163 against 376 nominal,
# seed 1) for more depth error: a move along the front, not off it; the PID with a 0.05 kg
# dead band (0.115 m, 1.60 Wh nominal) still dominates both.
VBSHover-v0:
  n_envs: 64                 # one native batch (VBSVecEnv)
  n_timesteps: !!float 8e6
  policy: 'MlpPolicy'
  # clip_reward is lifted so that the normalised reward keeps the termination cost's ordering
  # (with SB3's default of 10 a crash would cost the same as a few bad steps).
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  n_steps: 256
  batch_size: 2048
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: lin_3e-4
  clip_range: 0.2
  ent_coef: 0.0
  vf_coef: 0.5
  max_grad_norm: 0.5
  policy_kwargs: "dict(net_arch=dict(pi=[64, 64], vf=[64, 64]), log_std_init=-1.0)"
  # Training environments: heave/trim ballast set-points through a cubic map (fine near
  # neutral, where the vehicle hovers), targets drawn in [10, 62] m, 600-step episodes; the
  # evaluation uses the standard 1200-step scenario suite.
  env_kwargs:
    action_mode: heave_trim
    setpoint_exponent: 5
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  stagger: true
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
