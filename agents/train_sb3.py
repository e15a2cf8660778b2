#!/usr/bin/env python
"""Train PPO or SAC (Stable-Baselines3) on VBSHover-v1 over the native batch.

    python agents/train_sb3.py --config ppo_mlp_estimate --out runs/ppo --seed 0
    python agents/train_sb3.py --algo sac --timesteps 2e5      # the recommended sac_mlp config

The same as ``vbs-gym train`` (the implementation is :mod:`vbs_gym.tools.train`): VBSVecEnv with
VecMonitor and VecNormalize, TensorBoard logs (OUT/tb), SB3's progress bar (--progress),
checkpoints (OUT/checkpoints), an evaluation callback on the baselines' scenario suite
(OUT/eval.jsonl, OUT/best/), seeds. Writes OUT/model.zip, OUT/vecnormalize.pkl, OUT/run.json.
"""

import sys

from vbs_gym.cli import main

if __name__ == "__main__":
    sys.exit(main(["train", *sys.argv[1:]]))
