"""vbs_gym: Gymnasium environments for depth control of an AUV by variable buoyancy.

Importing the package registers ``VBSHover-v1`` (the 3 m AUV with two VBS), ``VBSBuoy-v1``
(the stand-alone VBS, the paper's tank test) and ``VBSBuoySea-v1`` (the stand-alone VBS at
sea), each with a native vector entry point over the batched Rust core, and their
multi-objective forms ``mo-vbs-hover-v1``, ``mo-vbs-buoy-v1`` and ``mo-vbs-buoy-sea-v1``
(MO-Gymnasium's API: the reward is the vector of :data:`OBJECTIVES`)::

    import gymnasium as gym
    env = gym.make("vbs_gym:VBSHover-v1")                      # no prior import needed
    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=64)    # the native VectorEnv

The v0 ids still build (as v1, with a ``DeprecationWarning``).

Errors derive from :class:`VBSGymError` (and from ``ValueError``, ``RuntimeError`` or
``TypeError`` where they fit); :data:`EXCEPTIONS` names them all (``ParameterError``,
``OptionError``, ``ResetNeeded``, ...). The compiled module defines the tree, once
(``bindings/src/errors.rs``), and this package exports it as it is.
"""

from __future__ import annotations

import json as _json
from typing import Any

import numpy as _np
from gymnasium.envs.registration import register as _register
from gymnasium.envs.registration import registry as _registry

from . import _core
from ._core import OptionError, ParameterError
from ._config import default_params as _default_params
from ._config import load_params as _load_params
from .envs import VBSBuoyEnv, VBSHoverEnv
from .evaluation import evaluate
from .evaluation.metrics import OBJECTIVES
from .evaluation.front import front
from .vector import VBSBuoyVectorEnv, VBSHoverVectorEnv

__version__ = _core.__version__

#: The names of the exception classes, the root ``VBSGymError`` first; each is an attribute of
#: this package (``vbs_gym.OptionError``).
EXCEPTIONS: tuple[str, ...] = tuple(_core.EXCEPTIONS)
globals().update({_name: getattr(_core, _name) for _name in EXCEPTIONS})
VBSGymError = _core.VBSGymError  # the root, for readers and type checkers

__all__ = [
    "VBSHoverEnv",
    "VBSBuoyEnv",
    "VBSHoverVectorEnv",
    "VBSBuoyVectorEnv",
    "default_params",
    "linearize",
    "evaluate",
    "front",
    "OBJECTIVES",
    "EXCEPTIONS",
    *EXCEPTIONS,
]

#: Steps of the default horizons (episode.max_time / timing.control_period). The ids are
#: registered without a ``TimeLimit`` (``max_episode_steps=None``): each environment truncates
#: itself at ``episode.max_time`` of its own parameters, so ``params={"episode": {"max_time":
#: 2400}}`` gives 2400-step episodes through ``gym.make`` and ``gym.make_vec`` alike.
HOVER_MAX_EPISODE_STEPS = 1200
BUOY_MAX_EPISODE_STEPS = 300
BUOY_SEA_MAX_EPISODE_STEPS = 1200


def default_params(vehicle: str = "auv", *, sea: bool = False) -> dict:
    """The whole default parameter tree as a dict (JSON-compatible).

    ``vehicle="auv"`` gives VBSHover's defaults, ``"buoy"`` VBSBuoy's (the tank test), and
    ``"buoy"`` with ``sea=True`` the buoy at sea. Edit a copy and pass it (or any part of it)
    as ``params=`` to an environment.
    """
    return _default_params(vehicle, sea=sea)


def linearize(params: dict | str | None = None, target_depth: float = 60.0) -> tuple[_np.ndarray, _np.ndarray]:
    """Linearise the AUV about neutral hover at ``target_depth`` (m).

    Returns ``(A, B)``: ``A`` 6x6 and ``B`` 6x2 float64 arrays of ``dx/dt = A (x - x0) + B u``
    with the state ``[w, q, theta, z, m1, m2]`` and the inputs the two ballast rates (kg/s).
    ``params`` is a parameter dict (partial or whole) or a path to a JSON file.
    """
    over = _load_params(params)
    if over.get("vehicle", "auv") != "auv":
        raise ParameterError("linearize is defined for the AUV (vehicle = 'auv')")
    if isinstance(target_depth, bool) or not isinstance(target_depth, (int, float, _np.floating, _np.integer)):
        raise OptionError(f"target_depth must be a number (m), got {type(target_depth).__name__}")
    return _core.linearize(_json.dumps(over), float(target_depth), "auv")


def _register_envs() -> None:
    # Each env truncates itself from its parameters: no TimeLimit (max_episode_steps=None).
    specs: list[dict[str, Any]] = []
    for version in ("v1", "v0"):
        mod = "envs" if version == "v1" else "_deprecated"
        vec = "vector" if version == "v1" else "_deprecated"
        hover = "VBSHoverEnv" if version == "v1" else "hover_v0"
        buoy = "VBSBuoyEnv" if version == "v1" else "buoy_v0"
        hover_vec = "VBSHoverVectorEnv" if version == "v1" else "hover_v0_vector"
        buoy_vec = "VBSBuoyVectorEnv" if version == "v1" else "buoy_v0_vector"
        specs += [
            dict(id=f"VBSHover-{version}", entry_point=f"vbs_gym.{mod}:{hover}",
                 vector_entry_point=f"vbs_gym.{vec}:{hover_vec}"),
            dict(id=f"VBSBuoy-{version}", entry_point=f"vbs_gym.{mod}:{buoy}",
                 vector_entry_point=f"vbs_gym.{vec}:{buoy_vec}"),
            dict(id=f"VBSBuoySea-{version}", entry_point=f"vbs_gym.{mod}:{buoy}",
                 vector_entry_point=f"vbs_gym.{vec}:{buoy_vec}", kwargs={"sea": True}),
        ]
    # Gymnasium's passive checker wants a scalar reward: off for the vector-reward ids, as
    # mo_gymnasium.make turns it off.
    mo = dict(disable_env_checker=True)
    specs += [
        dict(id="mo-vbs-hover-v1", entry_point="vbs_gym.mo:MOVBSHoverEnv",
             vector_entry_point="vbs_gym.mo:MOVBSHoverVectorEnv", **mo),
        dict(id="mo-vbs-buoy-v1", entry_point="vbs_gym.mo:MOVBSBuoyEnv",
             vector_entry_point="vbs_gym.mo:MOVBSBuoyVectorEnv", **mo),
        dict(id="mo-vbs-buoy-sea-v1", entry_point="vbs_gym.mo:MOVBSBuoyEnv",
             vector_entry_point="vbs_gym.mo:MOVBSBuoyVectorEnv", kwargs={"sea": True}, **mo),
    ]
    for spec in specs:
        if spec["id"] not in _registry:
            # Our envs raise vbs_gym.ResetNeeded (a Gymnasium ResetNeeded too) themselves on a
            # step or render before reset, so Gymnasium's OrderEnforcing wrapper is not added.
            _register(max_episode_steps=None, order_enforce=False, **spec)


_register_envs()
