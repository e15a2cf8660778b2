#!/usr/bin/env python
"""Train PPO with torchrl on VBSHover-v1: GymWrapper over the native vector env.

    python agents/train_torchrl.py --out runs/torchrl --seed 0      # vbs-gym train --backend torchrl

The implementation is :mod:`vbs_gym.tools.train_torchrl` (torchrl's ``Collector``, ``GAE``,
``ClipPPOLoss`` over ``GymWrapper(gym.make_vec("VBSHover-v1", ...))``). Writes OUT/policy.pt
(a deterministic module that ``vbs-gym eval --policy OUT/policy.pt`` runs), OUT/checkpoint.pt,
OUT/eval.jsonl, OUT/run.json and TensorBoard scalars in OUT/tb.
"""

import sys

from vbs_gym.cli import main

if __name__ == "__main__":
    sys.exit(main(["train", "--backend", "torchrl", *sys.argv[1:]]))
