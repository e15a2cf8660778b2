# PPO with torchrl on VBSHover-v0 (GymWrapper over the native vector env, same-step autoreset),
# a plain MLP actor and critic; the environment settings of ppo_mlp.yaml but its cubic set-point
# map. With setpoint_exponent 3 this trainer (no staggered starts, no observation normalisation)
# learned to dive only after about 4 M frames and held no target well within 7 M (30 minutes),
# so it keeps the linear map it learned with (docs/agents.md).
VBSHover-v0:
  n_envs: 64
  n_timesteps: !!float 4e6
  frames_per_batch: 16384    # per collection, over all environments (256 steps each)
  minibatch_size: 2048
  n_epochs: 5
  gamma: 0.99
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_epsilon: 0.2
  entropy_coeff: 0.0
  critic_coeff: 0.5
  max_grad_norm: 0.5
  reward_scale: 0.01         # RewardScaling(loc=0, scale): hover steps ~1e-3, a crash ~63
  hidden: [64, 64]
  env_kwargs:
    action_mode: heave_trim
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  eval_freq: 500000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
