#!/usr/bin/env python
"""Train PPO with Ray RLlib on VBSHover-v1: :mod:`vbs_gym.tools.train_rllib` (in a venv with the
``rllib`` extra; ``make test-rllib`` builds ``.venv-rllib``).

    .venv-rllib/bin/python agents/train_rllib.py --iterations 2 --num-env-runners 2 --envs-per-runner 64
"""

import sys

from vbs_gym.tools.train_rllib import main

if __name__ == "__main__":
    sys.exit(main())
