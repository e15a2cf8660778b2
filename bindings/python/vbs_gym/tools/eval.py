"""``vbs-gym eval``: run policies on the scenario suite and print the metrics table
(:func:`vbs_gym.evaluate`)."""

from __future__ import annotations

import argparse

from ..evaluation import BASELINES, SCENARIOS, evaluate

HELP = "run policies on the scenario suite and print the metrics table"


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument(
        "--policy",
        action="append",
        dest="policies",
        metavar="SPEC",
        help="lqr, lqg, pid (the paper's baselines), lqr_tuned, lqg_tuned (the front's frozen picks), mpc "
        "(the energy-aware MPC, needs osqp), a sweep point (lqr_r30, lqg_r1000, pid_db0.02), an SB3 model.zip "
        "(model.zip@vecnormalize.pkl for its statistics), a torch module .pt, or module:function; repeat for "
        "several (default: lqr, lqg, pid)",
    )
    p.add_argument(
        "--scenario",
        action="append",
        dest="scenarios",
        choices=list(SCENARIOS),
        help="a scenario of the suite; repeat for several (default: all)",
    )
    p.add_argument("--episodes", type=int, default=32, help="episodes per policy and scenario (default 32)")
    p.add_argument("--seed", type=int, default=0, help="episode i uses seed SEED + i (default 0)")
    p.add_argument("--max-episode-steps", type=int, default=None, help="shorter horizon (control steps)")
    p.add_argument("--params", default=None, help="a parameter JSON file every scenario starts from")
    p.add_argument("--vecnormalize", default=None, help="VecNormalize statistics for the SB3 policies")
    p.add_argument("--weights", default=None, metavar="W1,W2,W3",
                   help="score every return at these objective weights (arrival time, hover error, energy): a "
                        "preference-conditioned policy is given them, the others' environments weigh by them "
                        "(default: each policy's own, 1,1,1 for the classical controllers)")
    p.add_argument("--json", default=None, metavar="PATH", help="write the results as JSON")
    p.add_argument("--csv", default=None, metavar="PATH", help="write the results as CSV")
    p.add_argument("--plots", default=None, metavar="DIR", help="write trace plots (PNG) to DIR")
    p.add_argument("--progress", dest="progress", action="store_true", default=None, help="show a progress bar")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")


def _weights(text: str) -> list[float]:
    from .._core import OptionError

    try:
        return [float(x) for x in text.split(",")]
    except ValueError:
        raise OptionError(f"--weights takes three numbers separated by commas, got {text!r}") from None


def run(args: argparse.Namespace) -> int:
    """``vbs-gym eval``: evaluate, print the table, write the JSON / CSV."""
    env_kwargs = {"params": args.params} if args.params else None
    result = evaluate(
        args.policies or list(BASELINES),
        args.scenarios,
        episodes=args.episodes,
        seed=args.seed,
        max_episode_steps=args.max_episode_steps,
        env_kwargs=env_kwargs,
        vecnormalize=args.vecnormalize,
        progress=args.progress,
        plots=args.plots,
        weights=None if args.weights is None else _weights(args.weights),
    )
    print(result.table())
    print(f"\n{args.episodes} episodes per row, {result.settings['max_episode_steps']} steps; "
          f"wall time {result.settings['wall_s']:.1f} s")
    if args.json:
        result.to_json(args.json)
    if args.csv:
        result.to_csv(args.csv)
    return 0
