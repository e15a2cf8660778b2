"""Trial: SAC (agents/configs/sac_mlp.yaml) trained with a cost on the change of the action.

    python agents/curves/trials/sac_action_change/sac_action_change.py --weight 0.05 --seed 1 --out DIR

Why: sac_mlp.yaml's policies hover in a period-2 limit cycle of the heave set-point (the action
alternates between about -0.9 and +0.7 from one step to the next, lag-1 correlation about -0.9),
so the pumps reverse on most steps and the energy is 12-17 Wh where the target is 7. A larger
set-point exponent (5) did not cure it: the policy enlarged the cycle. This trial charges the
training reward w x mean_i |a_i(t) - a_i(t-1)| per step (the environment's default reward is
unchanged for the evaluation), with the previous action 0 at an episode's start, as the
observation's last-action entries have it. The cost is at most 2 w per step, so a terminating
step is charged (horizon + 1) x 2 w more, which keeps "termination never pays" (docs/model.md
section 12) with the extra term.

It patches vbs_gym.sb3.VBSVecEnv for the run only and otherwise is `vbs-gym train --algo sac
--config agents/configs/sac_mlp.yaml` (the evaluation runs on the default environment).
"""

from __future__ import annotations

import argparse
import os

os.environ.setdefault("OMP_NUM_THREADS", "1")

import numpy as np

import vbs_gym.sb3
from vbs_gym.tools import train as train_tool

REPO = os.path.abspath(os.path.join(os.path.dirname(os.path.abspath(__file__)), "..", "..", "..", ".."))


def patched(weight: float):
    base = vbs_gym.sb3.VBSVecEnv

    class ActionChangeCost(base):
        def __init__(self, *args, **kwargs):
            super().__init__(*args, **kwargs)
            self._last = None

        def step_async(self, actions):
            a = np.clip(np.asarray(actions, dtype=np.float64), -1.0, 1.0)
            last = np.zeros_like(a) if self._last is None else self._last
            self._change = np.abs(a - last).mean(axis=1)
            self._last = a
            super().step_async(actions)

        def step_wait(self):
            obs, rew, dones, infos = super().step_wait()
            horizon = int(self.venv.max_episode_steps)
            cost = weight * self._change
            for i, done in enumerate(dones):
                if done:
                    self._last[i] = 0.0  # the next step is the new episode's first
                    if not infos[i].get("TimeLimit.truncated", False):
                        cost[i] += (horizon + 1) * 2.0 * weight
            return obs, rew - cost.astype(rew.dtype), dones, infos

    return ActionChangeCost


def main() -> None:
    p = argparse.ArgumentParser()
    p.add_argument("--weight", type=float, required=True)
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--out", required=True)
    p.add_argument("--timesteps", type=int, default=None)
    args = p.parse_args()
    vbs_gym.sb3.VBSVecEnv = patched(args.weight)
    info = train_tool.train(
        "sac",
        os.path.join(REPO, "agents", "configs", "sac_mlp.yaml"),
        out=args.out,
        seed=args.seed,
        timesteps=args.timesteps,
        verbose=1,
    )
    print(info)


if __name__ == "__main__":
    main()
