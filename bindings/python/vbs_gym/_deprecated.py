"""The v0 ids: still made, as their v1 environments, with a ``DeprecationWarning`` (the reward
changed within v0 and again in v1; each env's "Version History" says how)."""

from __future__ import annotations

import importlib
import warnings
from collections.abc import Callable
from typing import Any


def _v0(old: str, new: str, module: str, cls: str) -> Callable[..., Any]:
    """An entry point for the id ``old`` that warns and builds ``vbs_gym.<module>.<cls>`` (the
    environment of ``new``) with the same arguments."""

    def make(*args: Any, **kwargs: Any) -> Any:
        warnings.warn(
            f"{old} is deprecated: it builds {new}, whose reward is the weighted sum of the benchmark's "
            f"objectives (see its Version History); use {new}",
            DeprecationWarning,
            stacklevel=2,
        )
        return getattr(importlib.import_module(f"vbs_gym.{module}"), cls)(*args, **kwargs)

    make.__name__ = make.__qualname__ = f"{cls}_v0"
    return make


hover_v0 = _v0("VBSHover-v0", "VBSHover-v1", "envs", "VBSHoverEnv")
hover_v0_vector = _v0("VBSHover-v0", "VBSHover-v1", "vector", "VBSHoverVectorEnv")
buoy_v0 = _v0("VBSBuoy-v0", "VBSBuoy-v1", "envs", "VBSBuoyEnv")
buoy_v0_vector = _v0("VBSBuoy-v0", "VBSBuoy-v1", "vector", "VBSBuoyVectorEnv")
