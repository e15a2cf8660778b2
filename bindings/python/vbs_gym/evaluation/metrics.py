"""The evaluation's metrics, per episode, from the true-state traces of a run, and their
aggregation over episodes (mean, spread, worst-half mean, bootstrap confidence intervals).

Per episode (:func:`episode_metrics`): the benchmark's :data:`OBJECTIVES` (each the exact
episode sum of one entry of the environment's cost vector, so that the vector return is
minus them over their scales; :func:`objective_metrics`, from the traces alone), the seven
:data:`METRICS` and the robustness metrics :data:`ROBUST_METRICS`:

- ``failure``: 1 when the episode terminated or ended more than 1 m from the target
  (``failure_rate`` is its mean, ``1 - success_rate``);
- ``pump_reversals``: direction changes of the two pumps' flow, summed over the pumps: the sign
  of the measured flow (``info["pump_flow"]``) over the steps where it exceeds 1 % of Q_max,
  each change of sign counted once;
- ``time_at_limit_s``: control steps at which a tank is within 1 % of its capacity (full or
  empty) or the pressure limit binds (a pump is commanded to expel more than the cap of the
  head at the true depth allows, docs/model.md section 5, with the surface density), times the
  control period.

Aggregated over the episodes of a row (:func:`aggregate`): the means; ``depth_rmse_std_m``
(sample standard deviation, ddof = 1, of the episodes' RMSE); ``depth_rmse_cvar50_m`` (the
conditional value at risk at 0.5: the mean of the worst half, ceil(n/2) episodes, of the
RMSE); and ``<metric>_ci95 = [low, high]`` for the mean RMSE, energy and return: a percentile
bootstrap of the mean with NumPy (:func:`bootstrap_ci`: 2000 resamples with replacement,
``numpy.random.default_rng(0)``, the 2.5 and 97.5 percentiles), so the same episodes give
the same interval.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Any

import numpy as np

__all__ = [
    "OBJECTIVES",
    "objective_metrics",
    "METRICS",
    "ROBUST_METRICS",
    "CI_METRICS",
    "Traces",
    "episode_metrics",
    "aggregate",
    "bootstrap_ci",
    "cvar",
    "count_reversals",
]

#: The benchmark's objectives per episode, all costs (lower is better), in the order of the
#: environments' vector reward (``info["vector_reward"]``, ``mo-vbs-hover-v1``) and of
#: ``reward_weights`` (docs/model.md section 12):
#:
#: - ``arrival_time_s``: the time until the true depth is first within the arrival band
#:   (1 m) of the target, the whole episode if it never is;
#: - ``hover_error_m2s``: from that step on, the integral of the squared depth error, each
#:   step's error counted up to the band;
#: - ``energy_j``: the pump energy.
#:
#: A terminated episode carries, in each, the termination cost of the environment: (horizon
#: steps + 1) x the objective's largest per-step cost, added to what it accrued.
OBJECTIVES = ("arrival_time_s", "hover_error_m2s", "energy_j")

METRICS = (
    "depth_rmse_m",
    "overshoot_m",
    "settling_time_s",
    "energy_wh",
    "mean_abs_pitch_deg",
    "success_rate",
    "mean_return",
)

#: The robustness metrics of every row (issue 13), after :data:`METRICS`.
ROBUST_METRICS = (
    "depth_rmse_std_m",
    "depth_rmse_cvar50_m",
    "failure_rate",
    "pump_reversals",
    "time_at_limit_s",
)

#: The metrics that get a bootstrap 95 % interval ``<metric>_ci95``.
CI_METRICS = ("depth_rmse_m", "energy_wh", "mean_return", *OBJECTIVES)

BOOTSTRAP_RESAMPLES = 2000
BOOTSTRAP_SEED = 0


@dataclass
class Traces:
    """True-state traces of a run: arrays (steps, episodes)."""

    time: np.ndarray
    depth: np.ndarray
    target: np.ndarray
    pitch: np.ndarray
    ballast: np.ndarray  # (steps, episodes, 2)
    energy: np.ndarray
    live: np.ndarray
    pump_flow: np.ndarray | None = None  # (steps, episodes, 2) kg/s, measured
    action: np.ndarray | None = None  # (steps, episodes, 2) commands in [-1, 1]
    tank_capacity: float = 2.5
    max_flow: float = 5.0 / 60.0
    expel_full_depth: float = float("inf")  # the pump expels at full flow down to here,
    expel_zero_depth: float = float("inf")  # its expelling cap falls linearly to 0 here
    heave_velocity: np.ndarray | None = None  # (steps, episodes) m/s, true
    terminated: np.ndarray | None = None  # (episodes,) bool
    payload_released: np.ndarray | None = None  # (steps, episodes) kg released so far
    arrival_band: float = 1.0  # m: the env's reward.arrival_band
    termination_costs: tuple[float, float, float] = (0.0, 0.0, 0.0)  # per objective, SI units

    def episode(self, i: int, events: bool = True) -> dict[str, Any]:
        """Episode ``i`` as a :mod:`vbs_gym.plot` trace (its live steps), with its events:
        the first arrival within 1 m of the target, the payload's release and a termination."""
        live = self.live[:, i]
        t = self.time[live]
        zero = np.zeros(int(live.sum()))
        tr = {
            "time": t,
            "depth": self.depth[live, i],
            "heave_velocity": zero if self.heave_velocity is None else self.heave_velocity[live, i],
            "pitch": self.pitch[live, i],
            "ballast": self.ballast[live, i],
            "pump_flow": np.zeros((t.size, 2)) if self.pump_flow is None else self.pump_flow[live, i],
            "step_energy": self.energy[live, i],
            "target_depth": float(self.target[i]),
        }
        if events and t.size:
            ev = []
            arrival = first_arrival(tr["depth"] - self.target[i])
            if arrival is not None:
                ev.append((float(t[arrival]), "arrived"))
            if self.payload_released is not None:
                gone = np.flatnonzero(self.payload_released[live, i] > 0.0)
                if gone.size:
                    ev.append((float(t[gone[0]]), f"payload released ({self.payload_released[live, i][gone[0]]:.2f} kg)"))
            if self.terminated is not None and self.terminated[i]:
                ev.append((float(t[-1]), "terminated"))
            tr["events"] = ev
        return tr


ARRIVAL_BAND_M = 1.0
"""An episode has arrived once its depth error is within this band (m): the RMSE is taken from
the first such step, the trace's "arrived" event marks it, and success needs the last step in
it."""


def first_arrival(depth_error: np.ndarray, band: float = ARRIVAL_BAND_M) -> int | None:
    """The index of the first step whose depth error is within ``band`` (default
    :data:`ARRIVAL_BAND_M`), or None."""
    near = np.flatnonzero(np.abs(depth_error) <= band)
    return int(near[0]) if near.size else None


def objective_metrics(tr: Traces) -> dict[str, np.ndarray]:
    """The :data:`OBJECTIVES` of every episode (arrays over episodes), from the true-state
    traces: the steps before the first arrival times the control period, the squared error
    (up to the band) over the steps from it, the energy, and each objective's termination
    cost where the episode terminated."""
    steps, n = tr.depth.shape
    period = float(tr.time[0])
    band = float(tr.arrival_band)
    err = tr.depth - tr.target[None, :]
    out = {name: np.zeros(n) for name in OBJECTIVES}
    for i in range(n):
        e = err[tr.live[:, i], i]
        arrival = first_arrival(e, band)
        before = e.size if arrival is None else arrival
        out["arrival_time_s"][i] = before * period
        hover = np.minimum(np.abs(e[before:]), band)
        out["hover_error_m2s"][i] = float(np.sum(hover * hover * period))
        out["energy_j"][i] = float(np.sum(tr.energy[tr.live[:, i], i]))
    if tr.terminated is not None:
        for name, cost in zip(OBJECTIVES, tr.termination_costs):
            out[name][tr.terminated] += cost
    return out


def count_reversals(flow: np.ndarray, threshold: float) -> int:
    """Direction changes of a flow series (1-D): the sign over the samples with |flow| >
    ``threshold`` (NaNs and smaller flows skipped), each change counted once."""
    f = np.asarray(flow, dtype=float)
    s = np.sign(f[np.isfinite(f) & (np.abs(f) > threshold)])
    return int(np.count_nonzero(s[1:] != s[:-1])) if s.size > 1 else 0


def cvar(values: Any, alpha: float = 0.5) -> float:
    """Mean of the worst (largest) ``alpha`` fraction of the finite values: ceil(alpha n) of
    them; NaN when there are none."""
    v = np.sort(np.asarray(values, dtype=float)[np.isfinite(np.asarray(values, dtype=float))])[::-1]
    if v.size == 0:
        return float("nan")
    k = max(1, int(np.ceil(alpha * v.size)))
    return float(np.mean(v[:k]))


def bootstrap_ci(
    values: Any, level: float = 0.95, resamples: int = BOOTSTRAP_RESAMPLES, seed: int = BOOTSTRAP_SEED
) -> tuple[float, float]:
    """Percentile bootstrap interval of the mean of the finite values: ``resamples``
    resamples with replacement drawn by ``numpy.random.default_rng(seed)``; (NaN, NaN) when
    there are none, (v, v) for a single value."""
    v = np.asarray(values, dtype=float)
    v = v[np.isfinite(v)]
    if v.size == 0:
        return float("nan"), float("nan")
    rng = np.random.default_rng(seed)
    means = v[rng.integers(0, v.size, size=(resamples, v.size))].mean(axis=1)
    a = (1.0 - level) / 2.0
    lo, hi = np.quantile(means, [a, 1.0 - a])
    return float(lo), float(hi)


def _finite_or_none(x: float) -> float | None:
    return float(x) if x is not None and np.isfinite(x) else None


def aggregate(per_episode: dict[str, Any]) -> dict[str, Any]:
    """A row's aggregated metrics from per-episode arrays (see the module docstring): the
    means of :data:`METRICS`, :data:`ROBUST_METRICS` and ``<m>_ci95`` of :data:`CI_METRICS`
    (None where no episode has the metric)."""
    row: dict[str, Any] = {}
    for m in OBJECTIVES + METRICS:
        v = np.asarray(per_episode[m], dtype=float)
        row[m] = _finite_or_none(float(np.nanmean(v))) if np.isfinite(v).any() else None
    rmse = np.asarray(per_episode["depth_rmse_m"], dtype=float)
    rmse = rmse[np.isfinite(rmse)]
    row["depth_rmse_std_m"] = float(np.std(rmse, ddof=1)) if rmse.size > 1 else (0.0 if rmse.size else None)
    row["depth_rmse_cvar50_m"] = _finite_or_none(cvar(rmse, 0.5))
    row["failure_rate"] = float(np.mean(per_episode["failure"]))
    row["pump_reversals"] = float(np.mean(per_episode["pump_reversals"]))
    row["time_at_limit_s"] = float(np.mean(per_episode["time_at_limit_s"]))
    for m in CI_METRICS:
        lo, hi = bootstrap_ci(per_episode[m])
        row[f"{m}_ci95"] = None if not np.isfinite(lo) else [lo, hi]
    return row


def episode_metrics(tr: Traces, returns: np.ndarray, terminated: np.ndarray) -> dict[str, Any]:
    """Per-episode metrics (arrays over episodes) from traces: :data:`METRICS`, ``failure``,
    ``pump_reversals`` and ``time_at_limit_s``."""
    steps, n = tr.depth.shape
    period = tr.time[0]
    err = tr.depth - tr.target[None, :]
    rmse = np.full(n, np.nan)
    settle = np.full(n, np.nan)
    over = np.zeros(n)
    final_ok = np.zeros(n, dtype=bool)
    for i in range(n):
        e = err[tr.live[:, i], i]
        if e.size == 0:
            continue
        arrival = first_arrival(e)
        if arrival is not None:
            rmse[i] = float(np.sqrt(np.mean(e[arrival:] ** 2)))
        outside = np.flatnonzero(np.abs(e) > 0.5)
        if outside.size == 0:
            settle[i] = 0.0
        elif outside[-1] + 1 < e.size:
            settle[i] = float((outside[-1] + 1) * period + period)
        else:
            settle[i] = float(steps * period)  # never settled: the horizon
        over[i] = max(0.0, float(np.max(e)))
        final_ok[i] = abs(e[-1]) <= ARRIVAL_BAND_M
    reversals = np.zeros(n)
    at_limit = np.zeros(n)
    if tr.pump_flow is not None:
        for i in range(n):
            live = tr.live[:, i]
            reversals[i] = sum(
                count_reversals(tr.pump_flow[live, i, j], 0.01 * tr.max_flow) for j in range(tr.pump_flow.shape[2])
            )
    with np.errstate(invalid="ignore"):
        tank = np.any(np.abs(tr.ballast) >= 0.99 * tr.tank_capacity, axis=2)
        if tr.action is not None and np.isfinite(tr.expel_zero_depth):
            span = max(tr.expel_zero_depth - tr.expel_full_depth, 1e-9)
            cap = np.clip((tr.expel_zero_depth - tr.depth) / span, 0.0, 1.0)  # fraction of Q_max
            pressure = np.any(tr.action < -cap[:, :, None] + 1e-6, axis=2) & (tr.depth > tr.expel_full_depth)
        else:
            pressure = np.zeros_like(tank)
    at_limit = np.sum((tank | pressure) & tr.live, axis=0) * period
    success = final_ok & ~terminated
    return {
        **objective_metrics(tr),
        "depth_rmse_m": rmse,
        "overshoot_m": over,
        "settling_time_s": settle,
        "energy_wh": np.nansum(tr.energy, axis=0) / 3600.0,
        "mean_abs_pitch_deg": np.degrees(np.nanmean(np.abs(tr.pitch), axis=0)),
        "success_rate": success.astype(float),
        "mean_return": returns,
        "failure": (~success).astype(float),
        "pump_reversals": reversals,
        "time_at_limit_s": at_limit.astype(float),
    }
