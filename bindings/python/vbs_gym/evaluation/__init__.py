"""Policy benchmark: run policies on a scenario suite through the native batch and measure.

    import vbs_gym
    result = vbs_gym.evaluate(["lqr", "lqg", "pid"], episodes=32)
    print(result.table())
    result.to_json("eval.json"); result.to_csv("eval.csv")

A policy is ``"lqr"``, ``"lqg"`` or ``"pid"`` (the baselines), ``"lqr_tuned"``, ``"lqg_tuned"``,
``"mpc"``, a sweep point (``"lqg_r1000"``, ``"pid_db0.05"``), a Stable-Baselines3 ``.zip``
(optionally with VecNormalize statistics: ``"model.zip"`` plus ``vecnormalize="stats.pkl"``,
or the spec ``"model.zip@stats.pkl"``), a torchrl/PyTorch module file (``.pt``/``.pth``: a
``torch.save``d module or a TorchScript file, called on a float32 observation tensor), an
importable ``"module:function"`` (called on the (n, 9) observation batch, returning (n, 2)
actions; if it returns a factory-made object with ``reset``, that is used per environment), or
any Python callable.

Every episode starts at the surface and runs to the horizon (``max_episode_steps``, the
episode's ``max_time`` by default). Metrics, per policy and scenario (means over episodes): the
benchmark's objectives :data:`OBJECTIVES` (``arrival_time_s``, ``hover_error_m2s``,
``energy_j``, each with a bootstrap interval; :mod:`.metrics` defines them), and

- ``depth_rmse_m``: RMS of the true depth error after the first arrival within 1 m of the target;
- ``overshoot_m``: how far the vehicle went beyond the target (m, >= 0);
- ``settling_time_s``: time after which the depth stays within 0.5 m of the target (episodes
  that never settle count as the horizon);
- ``energy_wh``: pump energy;
- ``mean_abs_pitch_deg``;
- ``success_rate``: fraction of episodes not terminated and within 1 m of the target at the end;
- ``mean_return``: the env's reward summed over the episode;

and the robustness metrics (:mod:`.metrics`): ``depth_rmse_std_m``, ``depth_rmse_cvar50_m``
(the worst half's mean), ``failure_rate``, ``pump_reversals``, ``time_at_limit_s``, and
``depth_rmse_m_ci95``, ``energy_wh_ci95``, ``mean_return_ci95`` (fixed-seed NumPy percentile
bootstrap of the mean, ``[low, high]``). :func:`vbs_gym.front` (:mod:`.front`) sweeps the
classical controllers and places policies on their energy-versus-RMSE Pareto front.

The pieces: :mod:`.scenarios` (the suite), :mod:`.policies` (policy specs), :mod:`.metrics`
(per-episode metrics from traces), :mod:`.run` (:func:`evaluate`, which runs them) and
:mod:`.front`; this package re-exports what users call.
"""

from __future__ import annotations

from .metrics import (
    CI_METRICS,
    METRICS,
    OBJECTIVES,
    ROBUST_METRICS,
    Traces,
    aggregate,
    bootstrap_ci,
    cvar,
    episode_metrics,
)
from .policies import BASELINES, policy_factory
from .run import EvalResult, evaluate, run_policy
from .scenarios import SCENARIOS, scenario_kwargs

__all__ = [
    "evaluate",
    "EvalResult",
    "run_policy",
    "policy_factory",
    "scenario_kwargs",
    "episode_metrics",
    "Traces",
    "METRICS",
    "OBJECTIVES",
    "ROBUST_METRICS",
    "CI_METRICS",
    "aggregate",
    "bootstrap_ci",
    "cvar",
    "SCENARIOS",
    "BASELINES",
]
