"""The training configs: find one by name or path, list the packaged ones, read one.

A config is a YAML file in rl-zoo3's layout: a top-level key per env id (``VBSHover-v1``) holding
rl-zoo3's hyperparameters (``n_envs``, ``n_timesteps``, ``policy``, ``normalize``,
``policy_kwargs``, ``env_kwargs``, the algorithm's keyword arguments), so that
``python -m rl_zoo3.train --algo ppo --env VBSHover-v1 --gym-packages vbs_gym --conf-file F`` runs
it as it is. This project's own keys sit in a second top-level section, ``vbs-gym``, which
rl-zoo3 never reads:

- what the config is: ``backend`` (``sb3``, ``torchrl`` or ``rllib``), ``algo`` (``ppo``,
  ``sac``), ``status`` (``recommended``, or ``experiment``: kept to reproduce a row of
  docs/experiments.md, not for new work) and a one-line ``summary``;
- the trainer's options that rl-zoo3 lacks: ``stagger``, ``eval_freq``, ``eval_episodes``,
  ``eval_scenarios``, ``checkpoint_freq``, ``termination_penalty``
  (:mod:`vbs_gym.tools.train` says what each does).

``vbs-gym train --config NAME`` takes a packaged config's name (``ppo_mlp_estimate``, with or
without ``.yaml``) from any directory, or a path; ``vbs-gym train --list-configs`` lists them.
"""

from __future__ import annotations

import os
from collections.abc import Mapping
from dataclasses import dataclass
from pathlib import Path
from typing import Any

from .._core import OptionError

#: The packaged configs (``agents/configs`` in the repository links here).
CONFIG_DIR = Path(__file__).resolve().parent / "configs"

#: The top-level section of this project's keys.
SECTION = "vbs-gym"
#: What the section says of the config, as against the trainer's options it carries.
META_KEYS = ("backend", "algo", "status", "summary")
BACKENDS = ("sb3", "torchrl", "rllib")
STATUSES = ("recommended", "experiment")

#: The recommended config of each (backend, algorithm): what ``vbs-gym train`` runs without
#: ``--config``.
DEFAULTS = {
    ("sb3", "ppo"): "ppo_mlp_estimate",
    ("sb3", "sac"): "sac_mlp",
    ("torchrl", "ppo"): "torchrl_ppo_mlp",
    ("rllib", "ppo"): "rllib_ppo",
}


@dataclass(frozen=True)
class ConfigInfo:
    """What a config's ``vbs-gym`` section says of it."""

    name: str
    path: Path
    backend: str
    algo: str
    status: str
    summary: str


def _read(path: Path) -> dict[str, Any]:
    import yaml

    try:
        with open(path, encoding="utf-8") as f:
            data = yaml.safe_load(f)
    except OSError as e:
        raise OptionError(f"cannot read the config {os.fspath(path)!r}: {e.strerror or e}") from None
    except yaml.YAMLError as e:
        raise OptionError(f"{os.fspath(path)!r} is not valid YAML: {str(e).splitlines()[0]}") from None
    if not isinstance(data, Mapping):
        raise OptionError(f"{os.fspath(path)!r}: a config is a mapping of env ids to hyperparameters")
    return dict(data)


def packaged() -> list[str]:
    """The packaged configs' names, sorted."""
    return sorted(p.stem for p in CONFIG_DIR.glob("*.yaml"))


def find(name_or_path: str | os.PathLike) -> Path:
    """The config file ``name_or_path`` names: an existing file, or else the packaged config of
    that name (``ppo_mlp_estimate``, ``ppo_mlp_estimate.yaml``); OptionError naming the packaged
    ones otherwise."""
    p = Path(name_or_path)
    if p.is_file():
        return p
    stem = p.name[: -len(p.suffix)] if p.suffix in (".yaml", ".yml") else p.name
    candidate = CONFIG_DIR / f"{stem}.yaml"
    if candidate.is_file() and p.parent == Path("."):
        return candidate
    raise OptionError(
        f"no config {os.fspath(name_or_path)!r}: not a file, nor a packaged config "
        f"({', '.join(packaged())}; vbs-gym train --list-configs)"
    )


def default(backend: str, algo: str) -> Path:
    """The recommended config of ``backend`` and ``algo``."""
    try:
        return CONFIG_DIR / f"{DEFAULTS[(backend, algo)]}.yaml"
    except KeyError:
        raise OptionError(f"no {algo} config for the {backend} backend: give one with --config") from None


def info(path: str | os.PathLike) -> ConfigInfo:
    """What ``path``'s ``vbs-gym`` section says (a config without one: sb3, ppo, unmarked)."""
    path = Path(path)
    section = _read(path).get(SECTION) or {}
    if not isinstance(section, Mapping):
        raise OptionError(f"{os.fspath(path)!r}: the {SECTION!r} section must be a mapping")
    backend = str(section.get("backend", "sb3"))
    if backend not in BACKENDS:
        raise OptionError(f"{os.fspath(path)!r}: backend must be one of {BACKENDS}, got {backend!r}")
    status = str(section.get("status", "experiment"))
    if status not in STATUSES:
        raise OptionError(f"{os.fspath(path)!r}: status must be one of {STATUSES}, got {status!r}")
    return ConfigInfo(path.stem, path, backend, str(section.get("algo", "ppo")), status, str(section.get("summary", "")))


def listing() -> list[ConfigInfo]:
    """Every packaged config, the recommended ones first."""
    rows = [info(CONFIG_DIR / f"{n}.yaml") for n in packaged()]
    return sorted(rows, key=lambda c: (c.status != "recommended", c.backend, c.algo, c.name))


def load(path: str | os.PathLike, env_id: str = "VBSHover-v1") -> dict[str, Any]:
    """The hyperparameters of ``env_id`` in ``path``: the env id's section, with the trainer's
    options of the ``vbs-gym`` section laid over it (a config of one section: that section)."""
    data = _read(Path(path))
    section = dict(data.pop(SECTION, None) or {})
    if env_id in data:
        hp = data[env_id]
    elif len(data) == 1:
        hp = next(iter(data.values()))
    else:
        raise OptionError(f"{os.fspath(path)!r}: no hyperparameters for {env_id!r} (keys: {', '.join(map(str, data))})")
    if not isinstance(hp, Mapping):
        raise OptionError(f"{os.fspath(path)!r}: the {env_id!r} section must be a mapping of hyperparameters")
    out = dict(hp)
    out.update({k: v for k, v in section.items() if k not in META_KEYS})
    return out
