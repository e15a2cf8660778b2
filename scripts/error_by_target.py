"""Where a policy's depth error comes from, by target depth: for each episode of a scenario
(sorted by target), the step of first arrival within 1 m (where the reported RMSE starts),
the heave velocity and the ballast (both tanks, kg from neutral) at that step, the largest
overshoot in the 150 s after it, the RMSE over the first 100 s after it (the arrival's
overshoot), over the next 200 s, and over the last 600 s with its mean (a steady offset),
beside the reported RMSE (from the arrival on).

    .venv/bin/python scripts/error_by_target.py --scenario targets_10_60 --episodes 32 \\
        --policy agents/policies/ppo_mlp.zip@agents/policies/ppo_mlp_vecnormalize.pkl --policy mpc

docs/agents.md ("Per seed", PPO) quotes it. The windows are in control steps (1 s each with
the default control period).
"""

from __future__ import annotations

import argparse

import numpy as np

from vbs_gym.evaluation import evaluate
from vbs_gym.evaluation.metrics import first_arrival

OVERSHOOT_STEPS = 100
SETTLE_STEPS = 200
LAST_STEPS = 600


def _rms(e: np.ndarray) -> float:
    return float(np.sqrt(np.mean(e**2))) if e.size else float("nan")


def rows(tr) -> list[tuple]:
    """(target, arrival step, rmse, first 100, next 200, last 600, mean of the last 600,
    heave velocity and ballast at arrival, peak overshoot) per episode, sorted by target; an
    episode that never arrived within 1 m has None past its target."""
    err = tr.depth - tr.target[None, :]
    out = []
    for i in np.argsort(tr.target):
        e = err[tr.live[:, i], i]
        a = first_arrival(e)
        if a is None:
            out.append((float(tr.target[i]),) + (None,) * 9)
            continue
        last = e[-LAST_STEPS:] if e.size >= a + LAST_STEPS else e[a:]
        live = np.flatnonzero(tr.live[:, i])
        out.append((float(tr.target[i]), a, _rms(e[a:]), _rms(e[a : a + OVERSHOOT_STEPS]),
                    _rms(e[a + OVERSHOOT_STEPS : a + OVERSHOOT_STEPS + SETTLE_STEPS]), _rms(last), float(np.mean(last)),
                    float(tr.heave_velocity[live[a], i]), float(np.sum(tr.ballast[live[a], i])),
                    float(np.max(e[a : a + 150]))))
    return out


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--scenario", default="targets_10_60")
    p.add_argument("--episodes", type=int, default=32)
    p.add_argument("--seed", type=int, default=0)
    p.add_argument("--policy", action="append", required=True)
    args = p.parse_args()
    print(f"{args.scenario}, episodes {args.episodes} (seeds {args.seed}-{args.seed + args.episodes - 1})")
    for spec in args.policy:
        res = evaluate([spec], [args.scenario], episodes=args.episodes, seed=args.seed, progress=False, keep_traces=True)
        ((name, _), tr), = res.traces.items()
        print(f"\n{name}: RMSE {res.rows[0]['depth_rmse_m']:.3f} m")
        print(f"{'target (m)':>10} {'arrival (step)':>14} {'w (m/s)':>7} {'ballast (kg)':>12} {'overshoot':>9} "
              f"{'rmse':>6} {'first 100':>9} {'next 200':>8} {'last 600':>8} {'mean last 600':>13}")
        for r in rows(tr):
            if r[1] is None:
                print(f"{r[0]:10.1f} {'never':>14}")
                continue
            print(f"{r[0]:10.1f} {r[1]:14d} {r[7]:7.3f} {r[8]:+12.2f} {r[9]:9.2f} "
                  f"{r[2]:6.3f} {r[3]:9.3f} {r[4]:8.3f} {r[5]:8.3f} {r[6]:+13.3f}")


if __name__ == "__main__":
    main()
