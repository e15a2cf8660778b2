"""The runs in this folder: `vbs-gym train` with the unchanged ppo_mlp.yaml (8 M steps), plus a
heave-velocity cost on the *training* reward only:

    r_train = r - VW * min((w / VS)^2, VCAP)

with w the true heave velocity of the step's end (`info["heave_velocity"]`), VS = 0.2 m/s and
VCAP = 6.25 (0.5 m/s). The evaluation callback's episodes (and so eval.jsonl) use the
environment's own reward. The hypothesis: with a linear depth cost, a cost quadratic in the
speed makes the cheapest approach one whose speed falls as sqrt(error) (the Beltrami identity of
|e| / depth_scale + c w^2 gives w = sqrt(|e| / (depth_scale c)), c = VW / VS^2), i.e. braking
before the target instead of overshooting it. VW = 1 gives 0.28 m/s at 20 m and 0.063 m/s at
1 m from the target; VW = 0.25 twice those.

A trial, not a feature: the cost is added in a patched `VBSVecEnv.step_wait` (no termination
bound covers it). Not adopted: docs/agents.md, the study table.

    VW=0.25 VS=0.2 python agents/curves/trials/ppo_mlp_heave_velocity_cost/shaping.py \
        --algo ppo --config agents/configs/ppo_mlp.yaml --seed 1 --out runs/vcost/seed1 --no-progress
"""

import os
import sys

import numpy as np

import vbs_gym.sb3 as sb3
from vbs_gym.tools.train import main

WEIGHT = float(os.environ.get("VW", "1.0"))
SCALE = float(os.environ.get("VS", "0.2"))
CAP = float(os.environ.get("VCAP", "6.25"))

_step_wait = sb3.VBSVecEnv.step_wait


def _shaped_step_wait(self):
    obs, reward, dones, infos = _step_wait(self)
    w = np.array([row["heave_velocity"] for row in infos], dtype=np.float64)
    return obs, reward - (WEIGHT * np.minimum((w / SCALE) ** 2, CAP)).astype(np.float32), dones, infos


sb3.VBSVecEnv.step_wait = _shaped_step_wait

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
