"""The runs in this folder: `vbs-gym train` with the unchanged ppo_mlp.yaml (8 M steps), with the
training targets drawn from a mixture weighted to shallow targets: with probability SHALLOW_P
(1/3) uniform in [10, 25] m, else uniform in [10, 62] m (the config's range). Half the training
dives end shallower than 25 m, against 29 % with the config's range. The draws come from a NumPy
generator seeded with [TRIAL_SEED, 20261218] and are passed as `options["target_depth"]` to the
native vector env's resets that name no target (the first reset, the staggered resets and the
autoresets). The evaluation callback's environments are built apart and are untouched.

The question: do the PPO seeds overshoot shallow targets because they see few of them, or
because the reward does not mind? Not adopted: docs/agents.md, the study table.

    TRIAL_SEED=1 SHALLOW_P=0.3333 python agents/curves/trials/ppo_mlp_shallow_targets/targets.py \
        --algo ppo --config agents/configs/ppo_mlp.yaml --seed 1 --out runs/shallow/seed1 --no-progress
"""

import os
import sys

import numpy as np

import vbs_gym.sb3 as sb3
from vbs_gym.tools.train import main

SHALLOW_P = float(os.environ.get("SHALLOW_P", "0.3333"))
SEED = int(os.environ.get("TRIAL_SEED", "0"))

_init = sb3.VBSVecEnv.__init__


def _init_with_shallow_targets(self, num_envs=1, *args, **kwargs):
    _init(self, num_envs, *args, **kwargs)
    venv = self.venv
    rng = np.random.default_rng([SEED, 20261218])
    reset = venv.reset

    def reset_with_targets(*, seed=None, options=None):
        options = dict(options or {})
        if "target_depth" not in options:
            n = venv.num_envs
            shallow = rng.random(n) < SHALLOW_P
            options["target_depth"] = np.where(shallow, rng.uniform(10.0, 25.0, n), rng.uniform(10.0, 62.0, n))
        return reset(seed=seed, options=options)

    venv.reset = reset_with_targets


sb3.VBSVecEnv.__init__ = _init_with_shallow_targets

if __name__ == "__main__":
    sys.exit(main(sys.argv[1:]))
