# PPO with torchrl on VBSHover-v1 (GymWrapper over the native vector env, same-step autoreset).
VBSHover-v1:
  n_envs: 64
  n_timesteps: !!float 2e6
  frames_per_batch: 16384    # per collection, over all environments (256 steps each)
  minibatch_size: 2048
  n_epochs: 10
  gamma: 0.995
  gae_lambda: 0.95
  learning_rate: !!float 3e-4
  clip_epsilon: 0.2
  entropy_coeff: 0.0
  critic_coeff: 0.5
  max_grad_norm: 0.5
  reward_scale: 0.1          # RewardScaling(loc=0, scale): per-step rewards of order 1
  hidden: [64, 64]
  env_kwargs:
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
  eval_freq: 500000
  eval_episodes: 8
  eval_scenarios: [nominal]
