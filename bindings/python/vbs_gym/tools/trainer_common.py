"""What the trainers share (the SB3 and SBX trainer :mod:`.train`, the torchrl trainer
:mod:`.train_torchrl`): the checks of the step and thread counts, the environment keywords a
policy records, and the staggered start of a fresh batch."""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from .._core import OptionError


def check_counts(**counts: Any) -> None:
    """OptionError for a step count, batch size or thread count that is not a positive whole
    number (``eval_freq`` may be 0: off); None means the config's."""
    for name, v in counts.items():
        if v is None:
            continue
        low = 0 if name == "eval_freq" else 1
        try:
            ok = float(v) == int(float(v)) and int(float(v)) >= low
        except (TypeError, ValueError, OverflowError):
            ok = False
        if not ok:
            flag = "--" + name.replace("_", "-")
            raise OptionError(f"{flag} must be a whole number >= {low}, got {v!r}")


def policy_env_kwargs(env_kwargs: Mapping[str, Any]) -> dict[str, Any]:
    """The part of the training environments' keywords that a policy needs at evaluation: its
    action mode and set-point map, and the observation and action sections of ``params`` (a
    dict or a JSON file's path) where the training set them."""
    from .._config import load_params
    from ..evaluation.policies import POLICY_ENV_KEYS, POLICY_PARAM_SECTIONS

    out = {k: env_kwargs[k] for k in POLICY_ENV_KEYS if k != "params" and env_kwargs.get(k) is not None}
    params = load_params(env_kwargs.get("params"))
    sections = {k: params[k] for k in POLICY_PARAM_SECTIONS if params.get(k)}
    if sections:
        out["params"] = sections
    return out


def staggered_start(obs, num_envs: int, horizon: int, rng: np.random.Generator, step_zero, reset_masked):
    """Stagger a freshly reset batch: draw k_i uniform over ``[0, horizon)`` and step the batch
    with zero commands (``step_zero()``, returning the observations), resetting environment ``i``
    (``reset_masked(mask)``, returning the observations of the whole batch) so that it ends
    ``k_i`` steps into a fresh episode. Returns the batch's observations after the last step.
    The vehicles rest where their episodes started meanwhile (neutral, at rest: at the surface,
    or at an exploring start's depth), so this only shortens the first episode of each;
    one collection then holds dives and hovering alike. The SB3 trainer's ``StaggeredReset``
    and the torchrl trainer's ``StaggeredStart`` are this on their two APIs."""
    k = rng.integers(0, horizon, size=num_envs)
    last = int(k.max())
    at = last - k  # the step at which environment i gets its fresh reset
    for step in range(last):
        mask = at == step
        if mask.any():
            reset_masked(mask)
        obs = step_zero()
    mask = at == last
    if mask.any():
        obs = np.where(mask[:, None], reset_masked(mask), obs)
    return obs
