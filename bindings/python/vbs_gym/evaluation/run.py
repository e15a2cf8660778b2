"""The evaluation's run: :func:`evaluate` (policies on scenarios through the native batch),
:func:`run_policy` (one policy on one scenario's batch, with its traces) and
:class:`EvalResult` (the rows, the table, JSON and CSV). The package's docstring says what the
metrics are; :mod:`.scenarios`, :mod:`.policies` and :mod:`.metrics` are the pieces it runs.
"""

from __future__ import annotations

import csv
import json
import os
import sys
import time
from collections.abc import Callable, Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import gymnasium as gym
import numpy as np

from .. import _config, _core
from .._core import OptionError
from .metrics import CI_METRICS, METRICS, OBJECTIVES, ROBUST_METRICS, Traces, aggregate, episode_metrics
from .policies import BASELINES, BatchPolicy, policy_factory, policy_kwargs_over
from .scenarios import SCENARIOS, scenario_kwargs


def run_policy(
    factory: Callable[[Any], BatchPolicy],
    env_kwargs: Mapping[str, Any],
    episodes: int,
    seed: int,
    max_episode_steps: int | None = None,
    progress: Callable[[int], None] | None = None,
    reset_options: Mapping[str, Any] | None = None,
) -> tuple[dict[str, Any], Traces]:
    """Run ``episodes`` episodes at once through the native vector env; metrics and traces.
    ``reset_options`` go to the reset (``{"weights": [...]}`` for a preference-conditioned
    policy)."""
    kw = dict(env_kwargs)
    if max_episode_steps is not None:
        kw["max_episode_steps"] = int(max_episode_steps)
    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=episodes, **kw)
    try:
        policy = factory(envs)
        steps = envs.max_episode_steps
        period = envs.config.control_period
        obs, info = envs.reset(seed=seed, options=None if reset_options is None else dict(reset_options))
        target = np.asarray(envs.target_depths, dtype=float).copy()
        policy.reset(np.ones(episodes, dtype=bool))
        depth = np.full((steps, episodes), np.nan)
        pitch = np.full((steps, episodes), np.nan)
        ballast = np.full((steps, episodes, 2), np.nan)
        flow = np.full((steps, episodes, 2), np.nan)
        action = np.full((steps, episodes, 2), np.nan)
        energy = np.zeros((steps, episodes))
        heave = np.full((steps, episodes), np.nan)
        released = np.zeros((steps, episodes))
        live_hist = np.zeros((steps, episodes), dtype=bool)
        ret = np.zeros(episodes)
        vector_ret = np.zeros((episodes, 3))
        live = np.ones(episodes, dtype=bool)
        terminated_any = np.zeros(episodes, dtype=bool)
        for k in range(steps):
            actions = policy.act(obs).astype(np.float32)
            obs, reward, term, trunc, info = envs.step(actions)
            live_hist[k] = live
            depth[k, live] = info["depth"][live]
            pitch[k, live] = info["pitch"][live]
            ballast[k, live] = info["ballast"][live]
            flow[k, live] = info["pump_flow"][live]
            heave[k, live] = info["heave_velocity"][live]
            action[k, live] = actions[live]
            energy[k, live] = info["step_energy"][live]
            released[k, live] = info["payload_released"][live]
            ret[live] += reward[live]
            vector_ret[live] += info["vector_reward"][live]
            terminated_any |= live & term
            live &= ~(term | trunc)
            if progress is not None:
                progress(1)
            if not live.any():
                break
    finally:
        envs.close()
    t = (np.arange(steps) + 1) * period
    vbs, water = envs.params["vbs"], envs.params["water"]
    zero_expel = vbs["rated_pressure"] / (water["density"] * water["gravity"])
    objectives = envs.config.objectives
    tr = Traces(t, depth, target, pitch, ballast, energy, live_hist, flow, action,
                float(vbs["tank_capacity"]), float(vbs["max_flow"]),
                float(zero_expel * vbs["pressure_knee"]), float(zero_expel), heave, terminated_any.copy(),
                released, float(objectives["arrival_band"]), tuple(objectives["termination_costs"]))
    per_episode = episode_metrics(tr, ret, terminated_any)
    per_episode["vector_return"] = vector_ret
    return per_episode, tr


@dataclass
class EvalResult:
    """Rows (one per policy and scenario) of mean metrics, and the run's settings."""

    rows: list[dict[str, Any]]
    settings: dict[str, Any]
    traces: dict[tuple[str, str], Traces] = field(default_factory=dict, repr=False)

    def table(self) -> str:
        # The seven means first, in their old order (scripts split the table on spaces), then
        # the robustness metrics and the intervals (no spaces inside a cell), then the
        # objectives (the energy objective is energy_Wh in J).
        heads = ("policy", "scenario", "rmse_m", "over_m", "settle_s", "energy_Wh", "pitch_deg", "success", "return",
                 "rmse_ci95", "rmse_std", "cvar50", "fail", "revs", "limit_s", "energy_ci95", "return_ci95",
                 "arrive_s", "hover_m2s", "hover_ci95")

        def f(v, d):
            return "-" if v is None else f"{v:.{d}f}"

        def ci(v, d):
            return "-" if v is None else f"[{v[0]:.{d}f},{v[1]:.{d}f}]"

        data = []
        for r in self.rows:
            data.append([
                str(r["policy"]), str(r["scenario"]),
                f(r["depth_rmse_m"], 3), f(r["overshoot_m"], 2), f(r["settling_time_s"], 0), f(r["energy_wh"], 2),
                f(r["mean_abs_pitch_deg"], 2), f(r["success_rate"], 2), f(r["mean_return"], 1),
                ci(r.get("depth_rmse_m_ci95"), 3), f(r.get("depth_rmse_std_m"), 3), f(r.get("depth_rmse_cvar50_m"), 3),
                f(r.get("failure_rate"), 2), f(r.get("pump_reversals"), 0), f(r.get("time_at_limit_s"), 0),
                ci(r.get("energy_wh_ci95"), 2), ci(r.get("mean_return_ci95"), 1),
                f(r.get("arrival_time_s"), 0), f(r.get("hover_error_m2s"), 2), ci(r.get("hover_error_m2s_ci95"), 2),
            ])
        widths = [max(len(h), *(len(d[j]) for d in data)) if data else len(h) for j, h in enumerate(heads)]
        lines = ["  ".join(h.ljust(w) if j < 2 else h.rjust(w) for j, (h, w) in enumerate(zip(heads, widths)))]
        lines.append("  ".join("-" * w for w in widths))
        for d in data:
            lines.append("  ".join(c.ljust(w) if j < 2 else c.rjust(w) for j, (c, w) in enumerate(zip(d, widths))))
        return "\n".join(lines)

    def to_dict(self) -> dict[str, Any]:
        return {
            "settings": self.settings,
            "objectives": list(OBJECTIVES),
            "metrics": list(OBJECTIVES) + list(METRICS) + list(ROBUST_METRICS) + [f"{m}_ci95" for m in CI_METRICS],
            "results": self.rows,
        }

    def to_json(self, path: str | os.PathLike) -> None:
        with open(path, "w", encoding="utf-8") as f:
            json.dump(self.to_dict(), f, indent=2)
            f.write("\n")

    def to_csv(self, path: str | os.PathLike) -> None:
        with open(path, "w", encoding="utf-8", newline="") as f:
            w = csv.writer(f)
            cols = list(OBJECTIVES) + list(METRICS) + list(ROBUST_METRICS)
            cis = [f"{m}_ci95" for m in CI_METRICS]
            w.writerow(["policy", "scenario", "episodes", *cols, *(f"{c}_{e}" for c in cis for e in ("low", "high"))])
            for r in self.rows:
                vals = ["" if r.get(m) is None else r[m] for m in cols]
                for c in cis:
                    vals += ["", ""] if r.get(c) is None else list(r[c])
                w.writerow([r["policy"], r["scenario"], r["episodes"], *vals])

    def plot(self, directory: str | os.PathLike) -> list[str]:
        """Trace plots per scenario (episode 0 of each policy), ``trace_<scenario>.png``: depth,
        heave velocity, pitch, the ballast, the pump flows and the cumulative pump energy
        (:func:`vbs_gym.plot.compare`, on an Agg canvas), with each policy's events (first
        arrival within 1 m, the payload's release, termination) as dotted lines."""
        from ..plot import compare

        os.makedirs(directory, exist_ok=True)
        written = []
        scenarios = sorted({s for _, s in self.traces}, key=list(SCENARIOS).index)
        for s in scenarios:
            traces = {p: tr.episode(0) for (p, s2), tr in self.traces.items() if s2 == s}
            path = os.path.join(os.fspath(directory), f"trace_{s}.png")
            compare(traces, path=path, title=f"{s}: {SCENARIOS[s][0]} (episode 0)")
            written.append(path)
        return written


class _Progress:
    def __init__(self, total: int, enabled: bool):
        self.bar = None
        self.enabled = enabled
        if enabled:
            try:
                from tqdm import tqdm

                self.bar = tqdm(total=total, unit="step", desc="eval", file=sys.stderr, leave=False)
            except ImportError:
                self.bar = None

    def __call__(self, k: int) -> None:
        if self.bar is not None:
            self.bar.update(k)

    def describe(self, text: str) -> None:
        if self.bar is not None:
            self.bar.set_description(text)

    def close(self) -> None:
        if self.bar is not None:
            self.bar.close()


def evaluate(
    policies: Sequence[Any] | Any = BASELINES,
    scenarios: Sequence[str] | None = None,
    *,
    episodes: int = 32,
    seed: int = 0,
    max_episode_steps: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    vecnormalize: str | None = None,
    progress: bool | None = None,
    keep_traces: bool = False,
    plots: str | os.PathLike | None = None,
    reset_options: Mapping[str, Any] | None = None,
    weights: Sequence[float] | None = None,
) -> EvalResult:
    """Run each policy on each scenario (``episodes`` episodes at once, seeds ``seed + i``,
    the same for every policy) and return the mean metrics (see the module docstring).

    ``policies``: specs (``"lqr"``, ``"lqg"``, ``"pid"``, an SB3 ``.zip``, a torch ``.pt``,
    ``"module:function"``) or callables. ``scenarios``: names from :data:`SCENARIOS` (all by
    default). ``env_kwargs``: keyword arguments every scenario starts from. ``progress``: a
    progress bar on stderr (default: when stderr is a terminal). ``plots``: a directory for
    trace plots. ``reset_options``: options of every run's reset (``{"weights": [w1, w2, w3]}``
    for a preference-conditioned policy, with ``env_kwargs={"preference": "simplex"}``).
    ``weights``: the objective weights every row's return is scored at, three numbers in
    :data:`OBJECTIVES` order: a preference-conditioned policy (one whose file names a
    ``preference``) is given them at its resets, the others' environments use them as
    ``reward_weights``; so every row's ``mean_return`` is at the same weights.
    """
    if isinstance(policies, (str, bytes)) or callable(policies):
        policies = [policies]
    specs = [policy_factory(p, vecnormalize) for p in policies]
    names = [n for n, _ in specs]
    if len(set(names)) != len(names):
        names = [f"{n}#{i}" for i, n in enumerate(names)]
    scen = list(SCENARIOS) if scenarios is None else list(scenarios)
    for s in scen:
        if s not in SCENARIOS:
            raise OptionError(f"unknown scenario {s!r}: the suite is {', '.join(SCENARIOS)}")
    if isinstance(episodes, bool) or not isinstance(episodes, int) or episodes < 1:
        raise OptionError(f"episodes must be a positive int, got {episodes!r}")
    if weights is not None:
        w = np.asarray(weights, dtype=float)
        if w.shape != (len(OBJECTIVES),) or not np.all(np.isfinite(w)) or np.any(w < 0) or not np.any(w > 0):
            raise OptionError(f"weights must be {len(OBJECTIVES)} finite numbers >= 0, not all 0, got {weights!r}")
        weights = [float(x) for x in w]
    if progress is None:
        progress = sys.stderr.isatty()
    # Steps per run, for the progress bar.
    probe = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=1, **scenario_kwargs(scen[0], env_kwargs),
                         **({} if max_episode_steps is None else {"max_episode_steps": int(max_episode_steps)}))
    steps = probe.max_episode_steps
    probe.close()
    bar = _Progress(steps * len(scen) * len(specs), bool(progress))
    rows: list[dict[str, Any]] = []
    traces: dict[tuple[str, str], Traces] = {}
    t0 = time.perf_counter()
    try:
        for s in scen:
            for name, (_, factory) in zip(names, specs):
                # The environments this policy needs (a trained policy's action mode, its
                # observation and action parameters) over the scenario's.
                kw = policy_kwargs_over(scenario_kwargs(s, env_kwargs), getattr(factory, "env_kwargs", {}))
                options = reset_options
                if weights is not None:
                    if kw.get("preference", "fixed") == "fixed":
                        kw["reward_weights"] = dict(zip(_config.REWARD_WEIGHT_KEYS, weights))
                    else:
                        options = {**(reset_options or {}), "weights": weights}
                bar.describe(f"{name} / {s}")
                t1 = time.perf_counter()
                per_ep, tr = run_policy(factory, kw, episodes, seed, max_episode_steps, bar, options)
                row: dict[str, Any] = {"policy": name, "scenario": s, "episodes": episodes}
                row.update(aggregate(per_ep))
                row["arrived_rate"] = float(np.mean(np.isfinite(per_ep["depth_rmse_m"])))
                row["wall_s"] = round(time.perf_counter() - t1, 3)
                rows.append(row)
                if keep_traces or plots is not None:
                    traces[(name, s)] = tr
    finally:
        bar.close()
    settings = {
        "policies": names,
        "scenarios": {s: SCENARIOS[s][0] for s in scen},
        "episodes": episodes,
        "seed": seed,
        "max_episode_steps": steps,
        "weights": weights,
        "wall_s": round(time.perf_counter() - t0, 3),
        "vbs_gym": _core.__version__,
    }
    result = EvalResult(rows, settings, traces)
    if plots is not None:
        result.plot(plots)
    return result
