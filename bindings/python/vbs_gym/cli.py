"""The ``vbs-gym`` command line: ``vbs-gym eval``, ``vbs-gym reproduce``, ...

A dispatcher only: each subcommand is a tool module of :mod:`vbs_gym.tools` with ``HELP``,
``add_arguments(parser)`` and ``run(args) -> exit code``, listed in :data:`COMMANDS`. To add
one, write the module and add it there (and what it needs of the optional dependencies to
:func:`requirements`).
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
from collections.abc import Sequence

from .tools import bench, bench_train, demo, reproduce, selftest, soak, train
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
    "bench-train": bench_train,
    "soak": soak,
    "train": train,
    "selftest": selftest,
    "demo": demo,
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
            need.append((f"vbs-gym {cmd} --policy MODULE.pt", "torch", "torchrl"))
        if "mpc" in policies:
            need.append((f"vbs-gym {cmd} --policy mpc", "osqp", "mpc"))
    elif cmd == "demo":
        need += [("vbs-gym demo", m, e) for m, e in (("stable_baselines3", "sb3"), ("torch", "torchrl"),
                                                      ("moocore", "front"), ("matplotlib", "plots"), ("osqp", "mpc"))]
    elif cmd == "reproduce":
        need.append(("vbs-gym reproduce", "matplotlib", "plots"))
    elif cmd == "train":
        backend = _train_backend(args)
        if backend == "torchrl":
            need += [("vbs-gym train --backend torchrl", m, "torchrl") for m in ("torch", "torchrl", "tensordict", "yaml")]
        elif backend in ("sb3", "sbx") and not getattr(args, "list_configs", False):
            need += [("vbs-gym train", m, "sb3") for m in ("stable_baselines3", "yaml")]
            if backend == "sbx":
                need += [("vbs-gym train --backend sbx", m, "sbx") for m in ("sbx", "jax", "flax")]
            if getattr(args, "tensorboard", False):
                need.append(("vbs-gym train (TensorBoard logs; --no-tensorboard to go without)", "tensorboard", "sb3"))
            if getattr(args, "progress", None):
                need += [("vbs-gym train --progress", m, "sb3") for m in ("tqdm", "rich")]
    elif cmd == "bench-train":
        runs = str(getattr(args, "runs", ""))
        need += [("vbs-gym bench-train", m, "sb3") for m in ("stable_baselines3", "yaml")]
        if "sbx-" in runs:
            need += [("vbs-gym bench-train (the SBX runs; --runs to leave them out)", m, "sbx") for m in ("sbx", "jax")]
        if "torchrl-" in runs:
            need += [("vbs-gym bench-train (the torchrl run; --runs to leave it out)", "torchrl", "torchrl")]
    elif cmd == "bench":
        kinds = getattr(args, "kinds", None)
        if kinds is None or "sb3" in kinds:
            need.append(("vbs-gym bench (the sb3 kind)", "stable_baselines3", "sb3"))
    return need


def _train_backend(args: argparse.Namespace) -> str:
    """The backend a ``vbs-gym train`` command line will use (its errors come later, in one line)."""
    if getattr(args, "backend", None):
        return str(args.backend)
    if getattr(args, "config", None):
        try:
            from .tools import config_files

            return config_files.info(config_files.find(args.config)).backend
        except Exception:  # noqa: BLE001 - the run says what is wrong with the config
            return "sb3"
    return "sb3"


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
    except KeyboardInterrupt:
        print(f"vbs-gym {args.command}: interrupted", file=sys.stderr)
        return 130
    except (VBSGymError, OSError, ImportError) as e:
        # What the user can fix (a bad option or file, a missing extra): one line, exit code 2.
        print(f"vbs-gym {args.command}: error: {_one_line(e)}", file=sys.stderr)
        return 2
    except Exception as e:  # noqa: BLE001 - never a raw traceback, unless asked for
        if os.environ.get("VBS_GYM_TRACEBACK"):
            raise
        print(
            f"vbs-gym {args.command}: unexpected error: {type(e).__name__}: {_one_line(e)} "
            "(VBS_GYM_TRACEBACK=1 shows the traceback; please report it)",
            file=sys.stderr,
        )
        return 1


def _one_line(e: BaseException) -> str:
    """An exception's message on one line (an OSError's with its file name)."""
    if isinstance(e, OSError) and e.strerror:
        text = f"{e.strerror}: {e.filename!r}" if e.filename else e.strerror
    else:
        text = str(e) or type(e).__name__
    return " ".join(text.split())


if __name__ == "__main__":  # pragma: no cover
    sys.exit(main())
