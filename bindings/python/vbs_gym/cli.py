"""The ``vbs-gym`` command line: ``vbs-gym eval``, ``vbs-gym reproduce``, ...

A dispatcher only: each subcommand is a tool module of :mod:`vbs_gym.tools` with ``HELP``,
``add_arguments(parser)`` and ``run(args) -> exit code``, listed in :data:`COMMANDS`. To add
one, write the module and add it there (and what it needs of the optional dependencies to
:func:`requirements`).
"""

from __future__ import annotations

import argparse
import importlib.util
import sys
from collections.abc import Sequence

from .tools import bench, reproduce, soak, train
from .tools import eval as eval_
from .tools import front as front_
from .tools import selection

#: Subcommand name -> tool module, in the order of ``vbs-gym --help``.
COMMANDS = {
    "eval": eval_,
    "front": front_,
    "select": selection,
    "reproduce": reproduce,
    "bench": bench,
    "soak": soak,
    "train": train,
}


def _version() -> str:
    from . import _core

    return _core.__version__


def build_parser() -> argparse.ArgumentParser:
    parser = argparse.ArgumentParser(prog="vbs-gym", description="vbs-gym: depth control of an AUV by variable buoyancy")
    parser.add_argument("--version", action="version", version=f"vbs-gym {_version()}")
    sub = parser.add_subparsers(dest="command", metavar="COMMAND")
    sub.required = True
    for name, tool in COMMANDS.items():
        p = sub.add_parser(name, help=tool.HELP, description=tool.HELP)
        tool.add_arguments(p)
        p.set_defaults(func=tool.run)
    return parser


def requirements(args: argparse.Namespace) -> list[tuple[str, str, str]]:
    """What a parsed command needs of the optional dependencies: ``(what, module, extra)``,
    e.g. ``("vbs-gym eval --plots", "matplotlib", "plots")``."""
    cmd = args.command
    need: list[tuple[str, str, str]] = []
    if cmd in ("eval", "front", "select"):
        policies = [str(p) for p in getattr(args, "policies", None) or []]
        if getattr(args, "plots", None):
            need.append((f"vbs-gym {cmd} --plots", "matplotlib", "plots"))
        if any(p.split("@")[0].endswith(".zip") for p in policies):
            need.append((f"vbs-gym {cmd} --policy MODEL.zip", "stable_baselines3", "sb3"))
        if any(p.endswith((".pt", ".pth")) for p in policies):
            need.append((f"vbs-gym {cmd} --policy MODULE.pt", "torch", "sb3"))
        if "mpc" in policies:
            need.append((f"vbs-gym {cmd} --policy mpc", "osqp", "mpc"))
    elif cmd == "reproduce":
        need.append(("vbs-gym reproduce", "matplotlib", "plots"))
    elif cmd == "train":
        need += [("vbs-gym train", m, "sb3") for m in ("stable_baselines3", "yaml")]
        if getattr(args, "tensorboard", False):
            need.append(("vbs-gym train (TensorBoard logs; --no-tensorboard to go without)", "tensorboard", "sb3"))
        if getattr(args, "progress", None):
            need += [("vbs-gym train --progress", m, "sb3") for m in ("tqdm", "rich")]
    elif cmd == "bench":
        kinds = getattr(args, "kinds", None)
        if kinds is None or "sb3" in kinds:
            need.append(("vbs-gym bench (the sb3 kind)", "stable_baselines3", "sb3"))
    return need


def missing(args: argparse.Namespace) -> str | None:
    """The one-line message for the first optional dependency the command lacks, or None."""
    for what, module, extra in requirements(args):
        try:
            found = importlib.util.find_spec(module) is not None
        except (ImportError, ValueError):
            found = False
        if not found:
            return f"{what} needs {module}: pip install 'vbs-gym[{extra}]'"
    return None


def main(argv: Sequence[str] | None = None) -> int:
    from ._core import VBSGymError

    args = build_parser().parse_args(argv)
    message = missing(args)
    if message is not None:
        print(message, file=sys.stderr)
        return 2
    try:
        return int(args.func(args) or 0)
    except VBSGymError as e:
        print(f"vbs-gym {args.command}: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
