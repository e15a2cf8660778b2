"""Keyword arguments of the environments, resolved into one validated parameter tree.

The single and the vector environments take the same keyword arguments; this module turns
them into the JSON parameter document that the Rust core reads (over the defaults of the
vehicle), so that every value is validated once, by the core, with messages naming the field.
"""

from __future__ import annotations

import copy
import difflib
import json
import math
import numbers
import os
from collections.abc import Mapping
from dataclasses import dataclass
from typing import TYPE_CHECKING, Any, TypedDict

import numpy as np

if TYPE_CHECKING:  # Unpack is in typing from Python 3.11; the annotations are not evaluated
    from typing_extensions import Unpack

from . import _core
from ._core import DTypeError, OptionError, ParameterError, ShapeError, UnknownArgumentError
from .render import RENDER_MODES  # noqa: F401  (the env metadata's render modes)

OBS_MODES = ("sensors", "state")
ACTION_MODES = ("flow", "ballast", "heave_trim", "residual")
#: The R scale of the tuned LQG (R = PAPER_R x 300; `lqg_tuned`, docs/baselines.md), whose
#: Kalman filter and gain the residual action mode and the estimate observation run.
TUNED_LQG_R_SCALE = 300.0
#: The objectives, in the order of the vector reward and the weights (docs/model.md section 12).
REWARD_WEIGHT_KEYS: tuple[str, ...] = tuple(_core.OBJECTIVE_NAMES)
#: How an episode's objective weights are chosen: the fixed ``reward.weights``, or drawn per
#: episode on the simplex (and observed): preference-conditioned.
PREFERENCES = ("fixed", "simplex", "depth_energy")
#: The v0 reward's weight keys, refused with a pointer to the v1 objectives.
_V0_WEIGHT_KEYS = ("depth", "pitch")
ON_NON_FINITE = ("terminate", "raise")


def load_params(params: Any) -> dict:
    """A parameter dict from ``None``, a mapping, or a path to a JSON file."""
    if params is None:
        return {}
    if isinstance(params, Mapping):
        return copy.deepcopy(dict(params))
    if isinstance(params, (str, os.PathLike)):
        path = os.fspath(params)
        try:
            with open(path, encoding="utf-8") as f:
                text = f.read()
        except OSError as e:
            raise ParameterError(f"cannot read the parameter file {path!r}: {e.strerror or e}") from e
        try:
            value = json.loads(text)
        except json.JSONDecodeError as e:
            raise ParameterError(
                f"the parameter file {path!r} is not valid JSON (line {e.lineno}, column {e.colno}): {e.msg}"
            ) from e
        if not isinstance(value, dict):
            raise ParameterError(f"the parameter file {path!r} must hold a JSON object, got {type(value).__name__}")
        return value
    raise ParameterError(
        f"params must be a dict (partial or whole parameter tree) or a path to a JSON file, "
        f"got {type(params).__name__}"
    )


def merge_params(a: Mapping, b: Mapping) -> dict:
    """``a`` with ``b`` laid over it, recursively (a new dict; neither is modified)."""
    out = dict(a)
    for k, v in b.items():
        if isinstance(v, Mapping) and isinstance(out.get(k), Mapping):
            out[k] = merge_params(dict(out[k]), v)
        else:
            out[k] = v
    return out


def check_unknown(callable_name: str, unknown: Mapping[str, Any], allowed: list[str]) -> None:
    """Raise UnknownArgumentError naming the closest valid keyword.

    The message starts as Python's own (``VBSHoverEnv.__init__() got an unexpected keyword
    argument 'frameskip'``): callers such as torchrl's ``GymEnv`` retry without a keyword when
    the ``TypeError`` reads so. The did-you-mean hint and the valid keywords follow.
    """
    if not unknown:
        return
    name = sorted(unknown)[0]
    close = difflib.get_close_matches(name, allowed, n=1)
    hint = f" Did you mean {close[0]!r}?" if close else ""
    raise UnknownArgumentError(
        f"{callable_name}() got an unexpected keyword argument {name!r}.{hint} Valid keywords: {', '.join(allowed)}."
    )


def check_target_range(where: str, target: float, config: EnvConfig) -> None:
    """OptionError unless a reset's target depth is finite and within [0, episode.crush_depth]
    (the core checks the same; checking first keeps a refused reset from changing anything)."""
    crush = float(config.params["episode"]["crush_depth"])
    if not (math.isfinite(target) and 0.0 <= target <= crush):
        raise OptionError(
            f"{where}: invalid option `target_depth`: must be finite and within [0, {crush:g}] m "
            f"(episode.crush_depth), got {target!r}"
        )


def check_finite_tree(tree: Any, path: str = "") -> None:
    """ParameterError naming the field of the first NaN or infinite number in a parameter tree
    (JSON has no NaN: without this the core would report a JSON line and column)."""
    if isinstance(tree, Mapping):
        for k, v in tree.items():
            check_finite_tree(v, f"{path}.{k}" if path else str(k))
    elif isinstance(tree, (list, tuple)):
        for i, v in enumerate(tree):
            check_finite_tree(v, f"{path}[{i}]")
    elif isinstance(tree, float) and not math.isfinite(tree):
        raise ParameterError(f"invalid parameter {path!r} = {tree}: must be a finite number")


def _finite_number(name: str, x: Any) -> float:
    if isinstance(x, bool) or not isinstance(x, (int, float)) and not hasattr(x, "__float__"):
        raise ParameterError(f"{name} must be a number, got {type(x).__name__}")
    v = float(x)
    if not math.isfinite(v):
        raise ParameterError(f"{name} must be a finite number, got {v}")
    return v


def _depth_or_range(name: str, x: Any) -> float | list[float]:
    """A depth keyword's value: a finite number (m), or a ``(low, high)`` range as a list."""
    if isinstance(x, (tuple, list)):
        if len(x) != 2:
            raise ParameterError(
                f"{name} must be a depth in m or a (low, high) range, got a sequence of length {len(x)}"
            )
        return [_finite_number(f"{name}[0]", x[0]), _finite_number(f"{name}[1]", x[1])]
    return _finite_number(name, x)


@dataclass
class EnvConfig:
    """The resolved configuration of an environment (single or vector)."""

    env_name: str
    vehicle: str  # "auv" or "buoy"
    base: str  # "auv", "buoy" or "buoy_sea"
    params: dict  # the whole, validated parameter tree
    render_mode: str | None
    on_non_finite: str = "terminate"  # or "raise" (NonFinitePhysicsError after the step)
    obs_history: int = 1  # observations stacked per row, oldest first (1: the latest only)

    @property
    def params_json(self) -> str:
        return json.dumps(self.params)

    @property
    def control_period(self) -> float:
        return float(self.params["timing"]["control_period"])

    @property
    def max_episode_steps(self) -> int:
        """Steps until the core truncates an episode."""
        return int(round(self.params["episode"]["max_time"] / self.control_period))

    @property
    def tanks(self) -> int:
        return 2 if self.vehicle == "auv" else 1

    @property
    def core_obs_names(self) -> tuple[str, ...]:
        """The core's observation entries, in row order (the objective weights, then the Kalman
        estimate, appended when asked for)."""
        return tuple(_core.observation_names(self.params_json, self.base))

    @property
    def obs_names(self) -> tuple[str, ...]:
        """The observation's entries, in row order: the core's, once per stacked step with
        ``obs_history`` above 1 (``name@-k`` for k steps back, oldest first)."""
        names = self.core_obs_names
        k = self.obs_history
        if k == 1:
            return names
        return tuple(f"{n}@-{j}" if j else n for j in range(k - 1, -1, -1) for n in names)

    @property
    def preference_conditioned(self) -> bool:
        return self.params["reward"]["preference"] != "fixed"

    @property
    def objectives(self) -> dict[str, Any]:
        """The objectives' scales, bounds, termination costs (SI units) and weights."""
        return _core.objective_params(self.params_json, self.base)


class EnvOptions(TypedDict, total=False):
    """The keyword arguments of VBSHover (single and vector): the one list of them.

    What each means is in the env docstrings (their "Arguments" section); every one defaults to
    the parameter file's value when left out.
    """

    params: dict | str | None
    target_depth: float | tuple[float, float] | None
    start_depth: float | tuple[float, float] | None
    sensor_noise: bool | None
    obs_mode: str | None
    action_mode: str | None
    setpoint_exponent: int | None
    reward_weights: dict[str, float] | None
    preference: str | None
    obs_estimate: bool | None
    obs_history: int | None
    render_mode: str | None
    max_episode_steps: int | None
    on_non_finite: str  # "terminate" (default) or "raise"


class BuoyOptions(EnvOptions, total=False):
    """VBSBuoy's keyword arguments: VBSHover's and ``sea``."""

    sea: bool  # False: the tank test (default); True: at sea


def option_names(options: Any) -> list[str]:
    """The keys of an options TypedDict, inherited ones included, in declaration order."""
    return list(options.__annotations__)


def check_options_known(where: str, options: Mapping[str, Any], allowed: list[str]) -> None:
    """UnknownArgumentError for the first keyword of ``options`` not in ``allowed``."""
    check_unknown(where, {k: v for k, v in options.items() if k not in allowed}, allowed)


def resolve(env_name: str, vehicle: str, **options: Unpack[BuoyOptions]) -> EnvConfig:
    """Resolve the keyword arguments (see the env docstrings) into an :class:`EnvConfig`.

    The callers check the keywords' names against their own list first (a name resolve does
    not know is refused here too, so a typo never passes silently)."""
    check_options_known(env_name, options, option_names(BuoyOptions))
    params = options.get("params")
    target_depth = options.get("target_depth")
    start_depth = options.get("start_depth")
    sensor_noise = options.get("sensor_noise")
    obs_mode = options.get("obs_mode")
    action_mode = options.get("action_mode")
    setpoint_exponent = options.get("setpoint_exponent")
    reward_weights = options.get("reward_weights")
    preference = options.get("preference")
    obs_estimate = options.get("obs_estimate")
    obs_history = options.get("obs_history")
    render_mode = options.get("render_mode")
    max_episode_steps = options.get("max_episode_steps")
    on_non_finite = options.get("on_non_finite")
    sea = options.get("sea", False)
    if vehicle == "buoy":
        if not isinstance(sea, bool):
            raise ParameterError(f"sea must be True or False, got {sea!r}")
        base = "buoy_sea" if sea else "buoy"
    else:
        base = "auv"

    over = load_params(params)
    named = over.get("vehicle", vehicle)
    if named != vehicle:
        other = "VBSBuoy-v1" if named == "buoy" else "VBSHover-v1"
        raise ParameterError(
            f"{env_name} simulates the {vehicle!r} vehicle but params names vehicle = {named!r}; "
            f"use {other} for that vehicle, or drop the `vehicle` field"
        )

    if target_depth is not None:
        episode = over.setdefault("episode", {})
        depth = _depth_or_range("target_depth", target_depth)
        if isinstance(depth, list):
            episode["target_depth_range"] = depth
        else:
            episode["target_depth"] = depth
            episode["target_depth_range"] = None

    if start_depth is not None:
        # A number starts every episode there; a range draws the start per episode. The core
        # checks the range (within [0, crush depth), low <= high) and names the field.
        depth = _depth_or_range("start_depth", start_depth)
        over.setdefault("episode", {})["start_depth_range"] = depth if isinstance(depth, list) else [depth, depth]

    if sensor_noise is not None:
        if not isinstance(sensor_noise, bool):
            raise ParameterError(f"sensor_noise must be True or False, got {sensor_noise!r}")
        over.setdefault("sensors", {})["enabled"] = sensor_noise

    if obs_mode is not None:
        if obs_mode not in OBS_MODES:
            raise ParameterError(f"obs_mode must be one of {OBS_MODES}, got {obs_mode!r}")
        over.setdefault("observation", {})["mode"] = obs_mode

    if action_mode is not None:
        if action_mode not in ACTION_MODES:
            close = difflib.get_close_matches(str(action_mode), ACTION_MODES, n=1)
            hint = f" (did you mean {close[0]!r}?)" if close else ""
            raise ParameterError(f"action_mode must be one of {ACTION_MODES}, got {action_mode!r}{hint}")
        if action_mode in ("heave_trim", "residual") and vehicle == "buoy":
            raise ParameterError(
                f"action_mode={action_mode!r} is for the AUV (two tanks, its LQG); the buoy takes 'flow' or 'ballast'"
            )
        over.setdefault("action", {})["mode"] = action_mode

    if setpoint_exponent is not None:
        if isinstance(setpoint_exponent, bool) or not isinstance(setpoint_exponent, numbers.Integral):
            raise ParameterError(f"setpoint_exponent must be an integer (1 is linear, 3 cubic), got {setpoint_exponent!r}")
        # The range, and that flow mode takes no shaping, are checked by the core's validation.
        over.setdefault("action", {})["setpoint_exponent"] = int(setpoint_exponent)

    if reward_weights is not None:
        if not isinstance(reward_weights, Mapping):
            raise ParameterError(
                f"reward_weights must be a dict with keys {REWARD_WEIGHT_KEYS}, got {type(reward_weights).__name__}"
            )
        reward = over.setdefault("reward", {})
        weights = list(reward.get("weights") or json.loads(_core.default_params(base))["reward"]["weights"])
        for k, v in reward_weights.items():
            if k not in REWARD_WEIGHT_KEYS:
                if k in _V0_WEIGHT_KEYS:
                    hint = (
                        " (the v0 reward's depth and pitch terms are gone: v1 scores the objectives "
                        "arrival_time, hover_error and energy, docs/model.md section 12)"
                    )
                else:
                    close = difflib.get_close_matches(str(k), REWARD_WEIGHT_KEYS, n=1)
                    hint = f" (did you mean {close[0]!r}?)" if close else ""
                raise ParameterError(f"unknown reward weight {k!r}{hint}: the keys are {', '.join(REWARD_WEIGHT_KEYS)}")
            weights[REWARD_WEIGHT_KEYS.index(k)] = _finite_number(f"reward_weights[{k!r}]", v)
        reward["weights"] = weights

    if preference is not None:
        if preference not in PREFERENCES:
            raise ParameterError(f"preference must be one of {PREFERENCES}, got {preference!r}")
        over.setdefault("reward", {})["preference"] = preference

    if obs_estimate is not None:
        if not isinstance(obs_estimate, bool):
            raise ParameterError(f"obs_estimate must be True or False, got {obs_estimate!r}")
        if obs_estimate and vehicle == "buoy":
            raise ParameterError("obs_estimate=True appends the AUV's LQG estimate; the buoy has none")
        over.setdefault("observation", {})["estimate"] = obs_estimate

    _add_estimator(over, base)

    if obs_history is None:
        obs_history = 1
    if isinstance(obs_history, bool) or not isinstance(obs_history, numbers.Integral) or not 1 <= obs_history <= 16:
        raise OptionError(f"obs_history must be an int in [1, 16] (observations stacked, oldest first), got {obs_history!r}")

    if render_mode is not None and render_mode not in RENDER_MODES:
        raise OptionError(f"render_mode must be None or one of {RENDER_MODES}, got {render_mode!r}")

    if on_non_finite is None:
        on_non_finite = "terminate"
    if not isinstance(on_non_finite, str) or on_non_finite not in ON_NON_FINITE:
        raise OptionError(f"on_non_finite must be one of {ON_NON_FINITE}, got {on_non_finite!r}")

    # The core validates everything and fills in the defaults.
    check_finite_tree(over)
    full = json.loads(_core.resolve_params(json.dumps(over), base))

    if max_episode_steps is not None:
        if isinstance(max_episode_steps, bool) or not isinstance(max_episode_steps, int) or max_episode_steps < 1:
            raise OptionError(f"max_episode_steps must be a positive int or None, got {max_episode_steps!r}")
        period = float(full["timing"]["control_period"])
        core_steps = int(round(full["episode"]["max_time"] / period))
        if max_episode_steps < core_steps:
            full["episode"]["max_time"] = max_episode_steps * period
            full = json.loads(_core.resolve_params(json.dumps(full), base))

    return EnvConfig(
        env_name=env_name,
        vehicle=vehicle,
        base=base,
        params=full,
        render_mode=render_mode,
        on_non_finite=on_non_finite,
        obs_history=int(obs_history),
    )


def policy_keywords(config: EnvConfig) -> dict[str, Any]:
    """What a policy trained on this environment depends on, as environment keywords: the
    observation and action sections of the parameters (the observation's entries and scales,
    the action's mode and map), the preference draw and the observation history, each written
    out whole (defaults too), so that an evaluation rebuilds exactly the environment the policy
    acted in. The envs attach it to their observation space as ``vbs_env_kwargs``, which SB3's
    ``model.save`` pickles with the space: a plain ``model.save`` then carries it too
    (:func:`vbs_gym.sb3.load` and :func:`vbs_gym.evaluate` read it)."""
    p = config.params
    return {
        "params": {"observation": copy.deepcopy(p["observation"]), "action": copy.deepcopy(p["action"])},
        "preference": p["reward"]["preference"],
        "obs_history": int(config.obs_history),
    }


def _add_estimator(over: dict, base: str) -> None:
    """Fill in ``estimator``, the tuned LQG's design on these parameters, when the residual
    action mode or the estimate observation needs it and the parameters do not give one (a
    given ``estimator`` is used as it is)."""
    action, observation = over.get("action") or {}, over.get("observation") or {}
    if not (action.get("mode") == "residual" or observation.get("estimate")) or over.get("estimator") is not None:
        return
    plain = merge_params(over, {"action": {"mode": "flow", "setpoint_exponent": 1}, "observation": {"estimate": False}})
    plain["estimator"] = None
    check_finite_tree(plain)
    r = [x * TUNED_LQG_R_SCALE for x in _core.PAPER_R]
    over["estimator"] = json.loads(_core.lqg_estimator(json.dumps(plain), base, r=r))


def default_params(vehicle: str = "auv", *, sea: bool = False) -> dict:
    """The whole default parameter tree as a dict.

    ``vehicle`` is ``"auv"`` (VBSHover) or ``"buoy"`` (VBSBuoy: the fresh-water tank test, or
    the sea setting with ``sea=True``).
    """
    if vehicle not in ("auv", "buoy"):
        raise ParameterError(f"vehicle must be 'auv' or 'buoy', got {vehicle!r}")
    base = "buoy_sea" if (vehicle == "buoy" and sea) else vehicle
    return json.loads(_core.default_params(base))


# ---------------------------------------------------------------------------------------------
# Call-time checks: of the arguments of reset and step (the envs, the vector envs, VBSVecEnv)


def _check_seed(where: str, seed: Any, high: int = 2**64) -> int | None:
    """None, or a (Python or NumPy) int seed in [0, high) as an int; DTypeError or OptionError
    otherwise, raised before anything (np_random included) changes."""
    if seed is None:
        return None
    if isinstance(seed, (bool, np.bool_)) or not isinstance(seed, (int, np.integer)):
        raise DTypeError(f"{where}: a seed must be an int or None, got {type(seed).__name__}")
    value = int(seed)
    if not 0 <= value < high:
        bound = "2**64" if high == 2**64 else f"2**64 - {2**64 - high}"
        raise OptionError(f"{where}: a seed must be an int in [0, {bound}), got {value}")
    return value


#: The keys reset ``options`` may hold (the vector environment adds ``reset_mask``).
RESET_OPTIONS = ("target_depth", "weights")


def check_options(where: str, options: Any, allowed: tuple[str, ...] = RESET_OPTIONS) -> dict[str, Any]:
    """Reset ``options`` as a dict ({} for None): DTypeError if not a dict, OptionError naming an
    unknown key (with the closest valid one)."""
    if options is None:
        return {}
    if not isinstance(options, dict):
        raise DTypeError(f"{where}: options must be a dict or None, got {type(options).__name__}")
    for key in options:
        if key not in allowed:
            close = difflib.get_close_matches(str(key), allowed, n=1)
            hint = f" Did you mean {close[0]!r}?" if close else ""
            raise OptionError(f"{where}: unknown reset option {key!r}.{hint} Valid options: {', '.join(allowed)}.")
    return options


def check_target(where: str, value: Any) -> float:
    """A target depth from reset options as a float (the core checks the range)."""
    if isinstance(value, (bool, np.bool_)) or not isinstance(value, (int, float, np.integer, np.floating)):
        raise DTypeError(f"{where}: options['target_depth'] must be a number (m), got {type(value).__name__}")
    return float(value)


def check_weights(where: str, value: Any, config: EnvConfig) -> list[float]:
    """Objective weights from reset options: the environment must be preference-conditioned, and
    the weights finite, non-negative, not all zero, one per objective (OptionError, ShapeError
    or DTypeError otherwise, before anything changes)."""
    names = REWARD_WEIGHT_KEYS
    if not config.preference_conditioned:
        raise OptionError(
            f"{where}: options['weights'] needs a preference-conditioned environment "
            "(preference='simplex' or 'depth_energy', which show the weights in the observation); with fixed weights "
            "set reward_weights=... when you make it"
        )
    try:
        arr = np.asarray(value, dtype=np.float64)
    except (TypeError, ValueError):
        raise DTypeError(f"{where}: options['weights'] must be {len(names)} numbers ({', '.join(names)})") from None
    if arr.shape != (len(names),):
        raise ShapeError(f"{where}: options['weights'] must have shape ({len(names)},) ({', '.join(names)}), got {arr.shape}")
    if not np.all(np.isfinite(arr)) or np.any(arr < 0) or not np.any(arr > 0):
        raise OptionError(f"{where}: options['weights'] must be finite, >= 0 and not all 0, got {arr.tolist()}")
    return [float(x) for x in arr]


def as_float_action(action: Any) -> Any:
    """Int arrays are taken as floats, as a list of ints is (one rule for both)."""
    if isinstance(action, np.ndarray) and action.dtype.kind in "iu":
        return action.astype(np.float64)
    return action
