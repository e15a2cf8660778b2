"""How often each policy runs its pumps while it hovers: the share of the steps of the hover
half of each episode (steps 600-1200, where every policy here has arrived) in which the pumps
moved more than 1 % of a full-flow step's water, and the water moved per step, on one
scenario.

    .venv/bin/python scripts/pump_duty.py --scenario nominal --episodes 16 \\
        --policy lqr --policy lqr_tuned --policy pid \\
        --policy agents/policies/ppo_mlp.zip@agents/policies/ppo_mlp_vecnormalize.pkl

docs/agents.md ("Where the energy goes") quotes it.
"""

from __future__ import annotations

import argparse

import numpy as np

from vbs_gym.evaluation import evaluate
from vbs_gym.envs import VBSHoverEnv

_P = VBSHoverEnv().params
FULL_STEP_KG = _P["vbs"]["max_flow"] * _P["timing"]["control_period"]


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="nominal")
    p.add_argument("--episodes", type=int, default=16)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--from-step", type=int, default=600, help="first step of the hover half (default 600)")
    p.add_argument("--policy", action="append", required=True)
    args = p.parse_args()
    print(f"{args.scenario}, episodes {args.episodes} (seeds {args.seed}-{args.seed + args.episodes - 1}), steps {args.from_step}-end")
    print(f"{'policy':<20} {'pumps on':>9} {'water moved (kg/step)':>22} {'episode energy (Wh)':>20}")
    for spec in args.policy:
        res = evaluate([spec], [args.scenario], episodes=args.episodes, seed=args.seed, progress=False, keep_traces=True)
        ((name, _), tr), = res.traces.items()
        hover = tr.live.copy()
        hover[: args.from_step] = False
        # Water moved per step (true ballast, both tanks); "on": more than 1 % of what one pump
        # moves at full flow in a step (tr.energy, the step's energy, is never exactly 0: the
        # flows slew to zero and never quite stop).
        moved = np.abs(np.diff(tr.ballast, axis=0, prepend=0.0)).sum(axis=2)
        on = (moved > 0.01 * FULL_STEP_KG) & hover
        wh = np.nansum(tr.energy, axis=0).mean() / 3600.0
        print(f"{str(name)[:20]:<20} {100.0 * on.sum() / hover.sum():8.1f}% {moved[hover].mean():22.4f} {wh:20.2f}")


if __name__ == "__main__":
    main()
