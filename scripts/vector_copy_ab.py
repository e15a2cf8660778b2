"""The VectorEnv's step with copy=True against copy=False, in one process: interleaved rounds,
the median of the per-round time ratios (a ratio of runs made back to back, since the machine's
speed drifts).

    taskset -c 0 .venv/bin/python scripts/vector_copy_ab.py --num-envs 4096 --rounds 14

BENCHMARKS.md ("Issue 15, fourth round") quotes it.
"""

from __future__ import annotations

import argparse
import statistics
import time

from vbs_gym.tools.bench import _actions
from vbs_gym.vector import VBSHoverVectorEnv


def main() -> None:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("--num-envs", type=int, default=4096)
    p.add_argument("--rounds", type=int, default=14)
    args = p.parse_args()
    n = args.num_envs
    actions = _actions(n)
    envs = {True: VBSHoverVectorEnv(n), False: VBSHoverVectorEnv(n, copy=False)}
    for env in envs.values():
        env.reset(seed=0)
    steps = max(20, 400_000 // n)

    def timed(env) -> float:
        t0 = time.perf_counter()
        for _ in range(steps):
            env.step(actions)
        return (time.perf_counter() - t0) / steps

    times: dict[bool, list[float]] = {True: [], False: []}
    for r in range(args.rounds):
        for copy in (True, False) if r % 2 == 0 else (False, True):
            times[copy].append(timed(envs[copy]))
    ratios = [a / b for a, b in zip(times[True], times[False])]
    print(
        f"n={n}: copy=True {statistics.median(times[True]) * 1e3:.3f} ms, "
        f"copy=False {statistics.median(times[False]) * 1e3:.3f} ms a step; copy=True/copy=False "
        f"{statistics.median(ratios):.3f} ({min(ratios):.2f}-{max(ratios):.2f}, {args.rounds} rounds)"
    )


if __name__ == "__main__":
    main()
