# SAC with SB3's plain MlpPolicy on VBSHover-v1 (rl-zoo3 layout; the `vbs-gym` section at the end holds
# this project's keys, which rl-zoo3 ignores). No custom feature extractor, no LQR structure; the environment settings
# of ppo_mlp.yaml (heave/trim set-points through the cubic map, targets in [10, 62] m, 600-step
# episodes) plus exploring starts, a gentler ballast loop and command smoothing
# (docs/agents.md, SAC):
# - 16-step returns (SB3's NStepReplayBuffer) carry the slow dive's reward back to the action
#   that flooded the tanks, and episodes that start at a depth drawn in [0, 62] m put the hover
#   in the replay buffer from the start: without both SAC did not leave the surface.
# - SAC's deterministic actions swing from step to step. `action.command_weight` 0.5 (the
#   command in effect c = c + 0.5 (a - c), observed as last_command) keeps those swings from
#   crossing the ballast loop's dead band, and `action.ballast_gain` 0.25 asks for a flow in
#   proportion to set-point errors up to 0.33 kg. The policy file carries both.
# - The learning rate falls linearly from 1e-3 to 0, so late updates move the policy less: with
#   a fixed rate the seeds reached the target and lost it again.
# - Checkpoints every 0.2 M steps: seed 1's at 1.0 M steps was the one that met the targets.
# Result (seeds 1-4, 1.2 M steps, about 29 minutes each on one core): not robust; one seed meets
# every target at one checkpoint, none at its last evaluation; docs/agents.md.
VBSHover-v1:
  n_envs: 16
  n_timesteps: !!float 1.2e6   # about 30 minutes on one core here (gradient-bound)
  policy: 'MlpPolicy'
  normalize: "{'norm_obs': True, 'norm_reward': True, 'clip_reward': 1.0e6}"
  learning_rate: lin_1e-3        # falls linearly to 0 at the last step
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
    params: {action: {ballast_gain: 0.25, command_weight: 0.5}}

# This project's keys (vbs_gym.tools.config_files): what the config is, and the trainer's
# options that rl-zoo3 does not have.
vbs-gym:
  backend: sb3
  algo: sac
  status: recommended
  summary: "the default SAC config: a plain MLP, n-step returns, exploring starts"
  stagger: true
  eval_freq: 200000
  checkpoint_freq: 200000
  eval_episodes: 16
  eval_scenarios: [nominal, targets_10_60]
