# PPO with Ray RLlib (new API stack) on VBSHover-v1: the native vector env in each env runner
# (gym_env_vectorize_mode="vector_entry_point", next-step autoreset): python -m vbs_gym.tools.train_rllib.
VBSHover-v1:
  num_env_runners: 2
  num_envs_per_env_runner: 64
  iterations: 100
  train_batch_size: 16384    # per iteration, over all runners and environments
  minibatch_size: 2048
  num_epochs: 10
  gamma: 0.995
  lambda: 0.95
  lr: !!float 3e-4
  clip_param: 0.2
  vf_clip_param: !!float 1e4  # returns are of order -1e3: RLlib's default 10 would stall the critic
  entropy_coeff: 0.0
  vf_loss_coeff: 0.5
  grad_clip: 0.5
  hidden: [64, 64]
  activation: tanh
  checkpoint_freq: 10        # iterations; the last one is always saved
  env_kwargs:                # gym.make keywords, passed through RLlib's env_config
    target_depth: [10.0, 62.0]
    max_episode_steps: 600
    threads: 1               # Rust threads per runner's batch: the runners are the parallelism

# This project's keys (vbs_gym.tools.config_files): what the config is, and the trainer's
# options that rl-zoo3 does not have.
vbs-gym:
  backend: rllib
  algo: ppo
  status: recommended
  summary: "PPO on Ray RLlib (python -m vbs_gym.tools.train_rllib, in its own venv)"
