"""The v0 ids: still made, as their v1 environments, with a ``DeprecationWarning`` (the reward
changed within v0 and again in v1; each env's "Version History" says how)."""

from __future__ import annotations

import warnings
from typing import Any


def _warn(old: str, new: str) -> None:
    warnings.warn(
        f"{old} is deprecated: it builds {new}, whose reward is the weighted sum of the benchmark's "
        f"objectives (see its Version History); use {new}",
        DeprecationWarning,
        stacklevel=3,
    )


def hover_v0(**kwargs: Any):
    from .envs import VBSHoverEnv

    _warn("VBSHover-v0", "VBSHover-v1")
    return VBSHoverEnv(**kwargs)


def hover_v0_vector(num_envs: int = 1, **kwargs: Any):
    from .vector import VBSHoverVectorEnv

    _warn("VBSHover-v0", "VBSHover-v1")
    return VBSHoverVectorEnv(num_envs, **kwargs)


def buoy_v0(**kwargs: Any):
    from .envs import VBSBuoyEnv

    _warn("VBSBuoy-v0", "VBSBuoy-v1")
    return VBSBuoyEnv(**kwargs)


def buoy_v0_vector(num_envs: int = 1, **kwargs: Any):
    from .vector import VBSBuoyVectorEnv

    _warn("VBSBuoy-v0", "VBSBuoy-v1")
    return VBSBuoyVectorEnv(num_envs, **kwargs)
