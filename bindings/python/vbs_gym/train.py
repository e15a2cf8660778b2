"""The old home of the policy classes, kept so that saved models load.

Models saved by ``vbs-gym train`` before the trainer moved to :mod:`vbs_gym.tools.train`
(the formerly shipped ``ppo_lqr_gains.zip`` among them) pickle their policy class and
features extractor as ``vbs_gym.train.ResidualLQRPolicy`` and ``vbs_gym.train.DepthFeatures``.
Those names resolve here to the classes of :mod:`vbs_gym.sb3_policies`; new code imports them from
there. The trainer itself is :mod:`vbs_gym.tools.train` (``vbs-gym train``).
"""

from __future__ import annotations

from .sb3_policies import DepthFeatures, ResidualLQRPolicy, lqr_obs_gain

__all__ = ["DepthFeatures", "ResidualLQRPolicy", "lqr_obs_gain"]
