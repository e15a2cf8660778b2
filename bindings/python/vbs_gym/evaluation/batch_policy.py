"""The batched policy the evaluation runs: :class:`BatchPolicy`, ``act(obs) -> actions`` over a
vector env's rows and ``reset(mask)``. Its own module, importing nothing of the package but
the errors, so that the policies of other modules (the MPC's factory) build one without
importing the evaluation."""

from __future__ import annotations

from collections.abc import Callable
from typing import Any

import numpy as np

from .._core import OptionError

__all__ = ["BatchPolicy"]


class BatchPolicy:
    """A batched policy: ``act(obs) -> actions``, ``reset(mask)``."""

    def __init__(self, name: str, act: Callable[[np.ndarray], Any], reset: Callable[[np.ndarray], None] | None = None):
        self.name = name
        self._act = act
        self._reset = reset

    def act(self, obs: np.ndarray) -> np.ndarray:
        try:
            a = np.asarray(self._act(obs), dtype=np.float64)
            return a.reshape(obs.shape[0], -1)
        except (TypeError, ValueError) as e:
            # A policy that is not one (a wrong signature, a non-numeric or misshapen result):
            # say which, in one line, with the cause chained.
            raise OptionError(
                f"the policy {self.name!r} failed on a batch of observations of shape {obs.shape} "
                f"(it must return one action row per observation row): {type(e).__name__}: {e}"
            ) from e

    def reset(self, mask: np.ndarray) -> None:
        if self._reset is not None and mask.any():
            self._reset(mask)
