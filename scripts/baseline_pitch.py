"""The largest |pitch| (deg) of each classical controller over the scenario suite, against the
30 deg pitch limit (docs/baselines.md): 16 episodes per scenario, seeds 0-15, 1200 steps; also
counts terminated episodes.

    python scripts/baseline_pitch.py
"""

from __future__ import annotations

import gymnasium as gym
import numpy as np

import vbs_gym  # noqa: F401  (registers the environments)
from vbs_gym.evaluation.policies import policy_factory
from vbs_gym.evaluation.scenarios import SCENARIOS, scenario_kwargs

POLICIES = ("lqr", "lqg", "pid", "lqr_tuned", "lqg_tuned", "mpc")


def main(episodes: int = 16) -> None:
    print("| policy | " + " | ".join(SCENARIOS) + " |")
    print("|---" * (len(SCENARIOS) + 1) + "|")
    for spec in POLICIES:
        cells = []
        for scenario in SCENARIOS:
            envs = gym.make_vec("VBSHover-v1", num_envs=episodes, **scenario_kwargs(scenario))
            _, make = policy_factory(spec)
            policy = make(envs)
            obs, _ = envs.reset(seed=0)
            policy.reset(np.ones(episodes, bool))
            worst, terminated = 0.0, 0
            for _ in range(envs.max_episode_steps):
                obs, _, term, _, info = envs.step(policy.act(obs).astype(np.float32))
                worst = max(worst, float(np.abs(info["pitch"]).max()))
                terminated += int(term.sum())
            cells.append(f"{np.degrees(worst):.1f}" + (f" ({terminated} terminated)" if terminated else ""))
        print(f"| {spec} | " + " | ".join(cells) + " |", flush=True)


if __name__ == "__main__":
    main()
