"""The ``vbs-gym`` command line: ``vbs-gym eval``, ``vbs-gym reproduce``, ...

Subcommands register themselves in :data:`SUBCOMMANDS` (name -> (help, setup)), where
``setup(parser)`` adds the arguments and sets ``func`` (taking the parsed namespace and
returning an exit code) with ``parser.set_defaults(func=...)``. To add one::

    from vbs_gym.cli import subcommand

    @subcommand("train", "train a policy")
    def _setup(p):
        p.add_argument(...)
        p.set_defaults(func=run_train)
"""

from __future__ import annotations

import argparse
import sys
from collections.abc import Callable, Sequence

SUBCOMMANDS: dict[str, tuple[str, Callable[[argparse.ArgumentParser], None]]] = {}


def subcommand(name: str, help: str):
    """Register ``setup(parser)`` as the subcommand ``name``."""

    def deco(setup: Callable[[argparse.ArgumentParser], None]):
        SUBCOMMANDS[name] = (help, setup)
        return setup

    return deco


# --- eval ------------------------------------------------------------------------------------


@subcommand("eval", "run policies on the scenario suite and print the metrics table")
def _setup_eval(p: argparse.ArgumentParser) -> None:
    from .evaluation import SCENARIOS

    p.add_argument(
        "--policy",
        action="append",
        dest="policies",
        metavar="SPEC",
        help="lqr, lqg, pid, an SB3 model.zip (model.zip@vecnormalize.pkl for its statistics), "
        "a torch module .pt, or module:function; repeat for several (default: lqr, lqg, pid)",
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
    p.add_argument("--json", default=None, metavar="PATH", help="write the results as JSON")
    p.add_argument("--csv", default=None, metavar="PATH", help="write the results as CSV")
    p.add_argument("--plots", default=None, metavar="DIR", help="write trace plots (PNG) to DIR")
    p.add_argument("--progress", dest="progress", action="store_true", default=None, help="show a progress bar")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")
    p.set_defaults(func=_run_eval)


def _run_eval(args: argparse.Namespace) -> int:
    from .evaluation import BASELINES, evaluate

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
    )
    print(result.table())
    print(f"\n{args.episodes} episodes per row, {result.settings['max_episode_steps']} steps; "
          f"wall time {result.settings['wall_s']:.1f} s")
    if args.json:
        result.to_json(args.json)
    if args.csv:
        result.to_csv(args.csv)
    return 0


# --- reproduce -------------------------------------------------------------------------------


@subcommand("reproduce", "re-run the paper's experiments and write docs/reproduction/")
def _setup_reproduce(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="docs/reproduction", help="output directory (default docs/reproduction)")
    p.add_argument("--horizon", type=float, default=None, help="shorter closed-loop horizon in s (for tests)")
    p.set_defaults(func=_run_reproduce)


def _run_reproduce(args: argparse.Namespace) -> int:
    from .reproduce import reproduce

    paths = reproduce(args.out, horizon=args.horizon)
    for path in paths:
        print(path)
    return 0


# --- main ------------------------------------------------------------------------------------


def build_parser() -> argparse.ArgumentParser:
    from . import bench  # noqa: F401  (registers the bench subcommand)
    from . import soak  # noqa: F401  (registers the soak subcommand)
    from . import train  # noqa: F401  (registers the train subcommand)

    parser = argparse.ArgumentParser(prog="vbs-gym", description="vbs-gym: depth control of an AUV by variable buoyancy")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, (help_, setup) in SUBCOMMANDS.items():
        setup(sub.add_parser(name, help=help_, description=help_))
    return parser


def main(argv: Sequence[str] | None = None) -> int:
    from ._core import VBSGymError

    args = build_parser().parse_args(argv)
    try:
        return int(args.func(args) or 0)
    except VBSGymError as e:
        print(f"vbs-gym {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
