"""Deprecated: the SB3 policy classes are in :mod:`vbs_gym.sb3_policies` (this module's name
collided with :mod:`vbs_gym.evaluation.policies`, the evaluation's policy specs).

Kept so that models that pickled ``vbs_gym.policies.ResidualLQRPolicy`` or
``vbs_gym.policies.DepthFeatures`` still load; importing it warns."""

from __future__ import annotations

import warnings

from .sb3_policies import DepthFeatures, ResidualLQRPolicy, lqr_obs_gain

__all__ = ["DepthFeatures", "ResidualLQRPolicy", "lqr_obs_gain"]

warnings.warn(
    "vbs_gym.policies is deprecated: import the SB3 policy classes from vbs_gym.sb3_policies",
    DeprecationWarning,
    stacklevel=2,
)
