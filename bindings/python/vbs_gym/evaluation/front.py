"""The classical front in the objective space: sweeps of the LQR, the LQG, the PID and the MPC,
their Pareto fronts and hypervolumes, and where given policies stand.

    import vbs_gym
    result = vbs_gym.front(["nominal"], policies=["model.zip@stats.pkl"])
    print(result.table())
    result.to_json("front.json"); result.plot("plots/")

The objective space is that of :data:`vbs_gym.OBJECTIVES` (arrival time s, hover squared error
m^2 s, pump energy J; all costs, docs/model.md section 12), each point an episode mean. The
sweep (the same seeds for every point, :func:`vbs_gym.evaluate`):

- LQR and LQG: R = PAPER_R x scale, Q as eq. 38, scale over :data:`R_SCALES` (a log grid,
  about half a decade apart: 1, 3, 10, ..., 3000; scale 1 is the paper's LQR);
- PID: its ballast dead band (kg) over :data:`PID_DEADBANDS` (``pid_db<band>``; the inner loop's
  flow is zero while a tank is within the band of its set-point, its natural energy knob), and
  its depth-loop gains (kp, ki, kd together) times :data:`PID_GAIN_SCALES` (``pid_g<scale>``);
- MPC: its energy weight over :data:`MPC_ENERGY_WEIGHTS` (``mpc_e<weight>``; 0.5 is ``mpc``).

A point *dominates* another when each of its objectives is lower or equal and one is strictly
lower; a family's front is its undominated points. A policy is *dominated by* every sweep point
that dominates it or equals it. ``preference_policies`` are preference-conditioned policies
(trained with ``preference="simplex"`` or ``"depth_energy"``), each evaluated at a grid of
weights from the distribution it was trained on (:func:`weight_grid`): their points form a
family of their own.

**Hypervolume** (moocore): of each family's points, of the union of the classical families and of
each policy, in the objective space normalised by the reference point, so that 1 is the whole
box. The reference point is fixed by the environment's parameters: each objective's largest
cost over a surviving episode, N x its per-step bound (1200 s, 1200 m^2 s and 277.7 kJ at the
defaults); a terminated episode's mean lies beyond it. Each hypervolume has a percentile
bootstrap interval over episodes (:data:`BOOTSTRAP_RESAMPLES` resamples of the episode
indices, the same for every point, since every point runs the same seeds).
"""

from __future__ import annotations

import json
import math
import os
from collections.abc import Mapping, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np

from .._core import OptionError
from .metrics import OBJECTIVES, objective_metrics

__all__ = [
    "front",
    "FrontResult",
    "R_SCALES",
    "PID_DEADBANDS",
    "PID_GAIN_SCALES",
    "MPC_ENERGY_WEIGHTS",
    "sweep_specs",
    "pareto",
    "dominators",
    "hypervolume",
    "weight_grid",
    "FAMILIES",
]

#: The R scale grid of the LQR and LQG sweeps (R = PAPER_R x scale).
R_SCALES = (1.0, 3.0, 10.0, 30.0, 100.0, 300.0, 1000.0, 3000.0)
#: The ballast dead band grid of the PID sweep (kg).
PID_DEADBANDS = (0.0, 0.01, 0.02, 0.03, 0.05, 0.07, 0.1)
#: The PID's depth-loop gain scales (kp, ki and kd times the scale; 1 is the shipped PID).
PID_GAIN_SCALES = (0.5, 0.7, 1.4, 2.0)
#: The MPC's energy weights (0.5 is the shipped ``mpc``).
MPC_ENERGY_WEIGHTS = (0.1, 0.5, 2.0, 8.0)
FAMILIES = ("lqr", "lqg", "pid", "mpc")
BOOTSTRAP_RESAMPLES = 200
BOOTSTRAP_SEED = 0


def _fmt(x: float) -> str:
    return f"{x:g}"


def sweep_specs(
    r_scales: Sequence[float] = R_SCALES,
    pid_deadbands: Sequence[float] = PID_DEADBANDS,
    pid_gain_scales: Sequence[float] = (),
    mpc_energy_weights: Sequence[float] = (),
) -> list[tuple[str, str, float]]:
    """(spec, family, knob) of every sweep point: ``lqr_r<scale>``, ``lqg_r<scale>``,
    ``pid_db<band>``, ``pid_g<scale>``, ``mpc_e<weight>``."""
    out = [(f"{fam}_r{_fmt(s)}", fam, float(s)) for fam in ("lqr", "lqg") for s in r_scales]
    out += [(f"pid_db{_fmt(d)}", "pid", float(d)) for d in pid_deadbands]
    out += [(f"pid_g{_fmt(g)}", "pid", float(g)) for g in pid_gain_scales]
    out += [(f"mpc_e{_fmt(w)}", "mpc", float(w)) for w in mpc_energy_weights]
    return out


def weight_grid(divisions: int = 3, preference: str = "simplex") -> list[tuple[float, float, float]]:
    """The objective weights a preference-conditioned policy is evaluated at, from the
    distribution it was trained on (times 3, the environments' convention, so that the default
    weights, all 1, are the centre): for ``"simplex"`` the simplex lattice with ``divisions``
    steps per axis (10 points for 3); for ``"depth_energy"`` the line (3a/2, 3a/2, 3 - 3a) at
    a = 1/3 + 2j / (6 divisions), j = 0 .. 2 divisions, over the draw's range [1/3, 1] (7
    points for 3, a = 2/3 among them)."""
    if isinstance(divisions, bool) or not isinstance(divisions, int) or divisions < 1:
        raise OptionError(f"the weight grid needs a positive number of divisions, got {divisions!r}")
    k = divisions
    if preference == "depth_energy":
        line = [(1.0 + j / k) / 3.0 for j in range(2 * k + 1)]
        return [(1.5 * a, 1.5 * a, 3.0 - 3.0 * a) for a in line]
    if preference != "simplex":
        raise OptionError(f"no weight grid for preference {preference!r}: 'simplex' or 'depth_energy'")
    return [(3.0 * a / k, 3.0 * b / k, 3.0 * (k - a - b) / k) for a in range(k + 1) for b in range(k + 1 - a)]


def _key(p: Mapping[str, Any]) -> tuple[float, ...]:
    return tuple(math.inf if p.get(m) is None else float(p[m]) for m in OBJECTIVES)


def _dominates(a: Mapping[str, Any], b: Mapping[str, Any]) -> bool:
    ka, kb = _key(a), _key(b)
    return all(x <= y for x, y in zip(ka, kb)) and any(x < y for x, y in zip(ka, kb))


def pareto(points: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The undominated points (rows with the :data:`OBJECTIVES`), by energy."""
    keep = [p for p in points if not any(_dominates(q, p) for q in points if q is not p)]
    return sorted(keep, key=lambda p: _key(p)[-1])


def dominators(policy: Mapping[str, Any], points: Sequence[Mapping[str, Any]]) -> list[Mapping[str, Any]]:
    """The points whose objectives are each lower or equal to the policy's."""
    kp = _key(policy)
    return [q for q in points if all(x <= y for x, y in zip(_key(q), kp))]


def hypervolume(points: Any, reference: Sequence[float]) -> float:
    """The hypervolume dominated by ``points`` (k x objectives, costs) up to ``reference``, in
    the space normalised by the reference point (the box is 1). Points at or beyond the
    reference in some objective add nothing; no point gives 0. moocore computes it."""
    try:
        import moocore
    except ImportError as e:  # pragma: no cover - the test extra has it
        raise ImportError("the front's hypervolume needs moocore: pip install 'vbs-gym[front]'") from e
    pts = np.asarray(points, dtype=float).reshape(-1, len(OBJECTIVES))
    pts = pts[np.all(np.isfinite(pts), axis=1)] / np.asarray(reference, dtype=float)
    pts = pts[np.all(pts < 1.0, axis=1)]
    if pts.size == 0:
        return 0.0
    return float(moocore.hypervolume(pts, ref=np.ones(len(OBJECTIVES))))


@dataclass
class FrontResult:
    """Per scenario: the sweep's points, each family's front, the classical front, the policies
    and who dominates them, and the hypervolumes."""

    scenarios: dict[str, dict[str, Any]]
    settings: dict[str, Any]
    eval_rows: list[dict[str, Any]] = field(default_factory=list, repr=False)

    def table(self) -> str:
        lines = []
        for s, d in self.scenarios.items():
            lines.append(f"== {s} ==")
            head = (f"{'point':<34} {'family':<12} {'knob':>6} {'arrive_s':>8} {'hover_m2s':>9} {'energy_kJ':>9} "
                    f"{'rmse_m':>7} {'success':>7} {'return':>8}  front")
            lines.append(head)
            lines.append("-" * len(head))
            for p in d["points"] + d["policies"]:
                tag = []
                if p.get("on_family_front"):
                    tag.append("family")
                if p.get("on_front"):
                    tag.append("classical")
                if "dominated_by" in p:
                    doms = p["dominated_by"]
                    tag.append(f"dominated by {', '.join(doms)}" if doms else "not dominated")

                def f(v, d_, scale=1.0):
                    return "-" if v is None else f"{v / scale:.{d_}f}"

                lines.append(
                    f"{p['name']:<34} {p['family']:<12} {'' if p['knob'] is None else _fmt(p['knob']):>6} "
                    f"{f(p['arrival_time_s'], 0):>8} {f(p['hover_error_m2s'], 2):>9} {f(p['energy_j'], 1, 1000.0):>9} "
                    f"{f(p['depth_rmse_m'], 3):>7} {f(p['success_rate'], 2):>7} {f(p['mean_return'], 1):>8}  {' '.join(tag)}"
                )
            lines.append("classical front (by energy): " + " -> ".join(d["front"]))
            lines.append("hypervolume (normalised; 95 % bootstrap interval):")
            for name, hv in d["hypervolume"].items():
                lines.append(f"  {name:<32} {hv['value']:.4f}  [{hv['ci95'][0]:.4f}, {hv['ci95'][1]:.4f}]")
            lines.append("")
        return "\n".join(lines).rstrip()

    def to_dict(self) -> dict[str, Any]:
        return {"settings": self.settings, "scenarios": self.scenarios}

    def to_json(self, path: str | os.PathLike) -> None:
        with open(path, "w", encoding="utf-8") as f:
            json.dump(self.to_dict(), f, indent=2)
            f.write("\n")

    def plot(self, directory: str | os.PathLike) -> list[str]:
        """One PNG per scenario, ``front_<scenario>.png``: two projections of the objective
        space, energy (x) against the hover squared error and against the arrival time, each
        family a line through its sweep (front points filled), each policy a marker, the
        hypervolumes in the legend. Its own Agg canvas, never pyplot."""
        from matplotlib.backends.backend_agg import FigureCanvasAgg
        from matplotlib.figure import Figure

        os.makedirs(directory, exist_ok=True)
        colours = {"lqr": "tab:blue", "lqg": "tab:green", "pid": "tab:orange", "mpc": "tab:purple"}
        markers = "*Dsvp^<>hX"
        written = []
        for s, d in self.scenarios.items():
            fig = Figure(figsize=(12, 6.5))
            FigureCanvasAgg(fig)
            axes = [fig.add_subplot(1, 2, k + 1) for k in range(2)]
            hv = d["hypervolume"]
            for ax, metric, label in zip(axes, ("hover_error_m2s", "arrival_time_s"),
                                         ("hover squared error after arrival (m^2 s)", "arrival time (s)")):
                families = sorted({p["family"] for p in d["points"]}, key=lambda f: (f not in FAMILIES, f))
                others = iter(("tab:red", "tab:cyan", "tab:brown", "tab:olive", "tab:gray"))
                for fam in families:
                    pts = [p for p in d["points"] if p["family"] == fam and p[metric] is not None]
                    pts.sort(key=lambda p: p["energy_j"])
                    colour = colours[fam] if fam in colours else next(others, "black")
                    if not pts:
                        continue
                    name = f"{fam.upper() if fam in FAMILIES else fam} (HV {hv[fam]['value']:.3f})"
                    ax.plot([p["energy_j"] / 1000 for p in pts], [p[metric] for p in pts], "-", color=colour,
                            lw=1.0, label=name)
                    for p in pts:
                        ax.plot([p["energy_j"] / 1000], [p[metric]], "o", ms=5, color=colour,
                                mfc=colour if p.get("on_front") or p.get("on_family_front") else "white")
                for i, p in enumerate(d["policies"]):
                    if p[metric] is None:
                        continue
                    tag = "not dominated" if not p["dominated_by"] else "dominated"
                    ax.plot([p["energy_j"] / 1000], [p[metric]], markers[i % len(markers)], ms=10,
                            color=f"C{(i + 4) % 10}", label=f"{p['name']} ({tag})")
                ax.set_xscale("log")
                ax.set_yscale("log")
                ax.set_xlabel("pump energy per episode (kJ)")
                ax.set_ylabel(label)
                ax.grid(True, which="both", lw=0.3, alpha=0.5)
            fig.legend(*axes[0].get_legend_handles_labels(), fontsize=7, loc="lower center", ncol=3, frameon=False)
            fig.suptitle(f"{s}: the objective space ({self.settings['episodes']} episodes; filled: on a front; "
                         f"classical HV {hv['classical']['value']:.3f})", fontsize=9)
            fig.tight_layout(rect=(0, 0.16, 1, 1))
            path = os.path.join(os.fspath(directory), f"front_{s}.png")
            fig.savefig(path, dpi=110)
            written.append(path)
        return written


def _bootstrap_hypervolumes(
    sets: Mapping[str, Sequence[np.ndarray]], reference: Sequence[float], episodes: int
) -> dict[str, dict[str, Any]]:
    """Each named set of points (each point: its episodes' objectives, episodes x objectives):
    the hypervolume of its means and a percentile bootstrap interval over the episodes."""
    rng = np.random.default_rng(BOOTSTRAP_SEED)
    idx = rng.integers(0, episodes, size=(BOOTSTRAP_RESAMPLES, episodes))
    out: dict[str, dict[str, Any]] = {}
    for name, per_point in sets.items():
        means = np.array([p.mean(axis=0) for p in per_point])
        value = hypervolume(means, reference)
        resampled = [hypervolume(np.array([p[row].mean(axis=0) for p in per_point]), reference) for row in idx]
        lo, hi = np.quantile(resampled, [0.025, 0.975])
        out[name] = {"value": value, "ci95": [float(lo), float(hi)], "points": len(per_point)}
    return out


def front(
    scenarios: Sequence[str] | str | None = None,
    policies: Sequence[Any] | Any = (),
    *,
    preference_policies: Sequence[Any] | Any = (),
    weight_divisions: int = 3,
    episodes: int = 32,
    seed: int = 0,
    max_episode_steps: int | None = None,
    env_kwargs: Mapping[str, Any] | None = None,
    vecnormalize: str | None = None,
    r_scales: Sequence[float] = R_SCALES,
    pid_deadbands: Sequence[float] = PID_DEADBANDS,
    pid_gain_scales: Sequence[float] = PID_GAIN_SCALES,
    mpc_energy_weights: Sequence[float] = MPC_ENERGY_WEIGHTS,
    progress: bool | None = None,
    plots: str | os.PathLike | None = None,
) -> FrontResult:
    """Sweep the classical controllers on each scenario (all by default), compute the fronts and
    hypervolumes in the objective space and place ``policies`` (evaluation specs or callables)
    and ``preference_policies`` (at the weights of :func:`weight_grid`) in it; see the module
    docstring. Every point and policy runs the same ``episodes`` seeds."""
    from .. import _config
    from .run import evaluate
    from .scenarios import SCENARIOS, scenario_kwargs
    from .policies import policy_factory

    if isinstance(scenarios, str):
        scenarios = [scenarios]
    if isinstance(policies, (str, bytes)) or callable(policies):
        policies = [policies]
    if isinstance(preference_policies, (str, bytes)) or callable(preference_policies):
        preference_policies = [preference_policies]
    policies, preference_policies = list(policies), list(preference_policies)
    if (any(not float(s) > 0 for s in r_scales) or any(not float(d) >= 0 for d in pid_deadbands)
            or any(not float(g) > 0 for g in pid_gain_scales) or any(not float(w) >= 0 for w in mpc_energy_weights)):
        raise OptionError("the R scales and PID gain scales must be positive, the PID dead bands and MPC energy "
                          "weights non-negative")
    sweep = sweep_specs(r_scales, pid_deadbands, pid_gain_scales, mpc_energy_weights)
    if not sweep:
        raise OptionError("the sweep is empty: give R scales, PID dead bands or gain scales, or MPC energy weights")
    grids = []
    for spec in preference_policies:
        # The distribution the policy was trained on, as its file records it (simplex otherwise).
        _, factory = policy_factory(spec, vecnormalize)
        mode = (getattr(factory, "env_kwargs", None) or {}).get("preference") or "simplex"
        grids.append((mode, weight_grid(weight_divisions, mode)))
    scen = list(SCENARIOS) if scenarios is None else list(scenarios)
    common = dict(episodes=episodes, seed=seed, max_episode_steps=max_episode_steps, vecnormalize=vecnormalize,
                  progress=progress, keep_traces=True)
    res = evaluate([sp for sp, _, _ in sweep] + policies, scen, env_kwargs=env_kwargs, **common)
    names = res.settings["policies"]
    preference_runs = []
    for spec, (mode, grid) in zip(preference_policies, grids):
        kw = {**(env_kwargs or {}), "preference": mode}
        for w in grid:
            r = evaluate([spec], scen, env_kwargs=kw, weights=list(w), **common)
            preference_runs.append((r.settings["policies"][0], w, r))
    n_sweep = len(sweep)
    keep = (*OBJECTIVES, *(f"{m}_ci95" for m in OBJECTIVES), "depth_rmse_m", "energy_wh", "mean_return",
            "success_rate", "failure_rate")
    out: dict[str, dict[str, Any]] = {}
    for s in scen:
        config = _config.resolve("front", "auv", **scenario_kwargs(s, env_kwargs),
                                 **({} if max_episode_steps is None else {"max_episode_steps": int(max_episode_steps)}))
        reference = [float(b) * config.max_episode_steps for b in config.objectives["bounds"]]
        rows = {r["policy"]: r for r in res.rows if r["scenario"] == s}

        def per_episode(result, name):
            tr = result.traces[(name, s)]
            m = objective_metrics(tr)
            return np.stack([m[k] for k in OBJECTIVES], axis=1)

        points, samples = [], {}
        for (spec, fam, knob), name in zip(sweep, names[:n_sweep]):
            points.append({"name": spec, "family": fam, "knob": knob, **{k: rows[name].get(k) for k in keep}})
            samples[spec] = per_episode(res, name)
        for name, w, r in preference_runs:
            row = next(x for x in r.rows if x["scenario"] == s)
            label = f"{name}@w={','.join(_fmt(x) for x in w)}"
            points.append({"name": label, "family": f"preference:{name}", "knob": None, "weights": list(w),
                           **{k: row.get(k) for k in keep}})
            samples[label] = per_episode(r, name)
        classical = [p for p in points if p["family"] in FAMILIES]
        fam_names = sorted({p["family"] for p in points}, key=lambda f: (f not in FAMILIES, f))
        fam_front = {f: [p["name"] for p in pareto([p for p in points if p["family"] == f])] for f in fam_names}
        overall = [p["name"] for p in pareto(classical)]
        for p in points:
            p["on_family_front"] = p["name"] in fam_front[p["family"]]
            p["on_front"] = p["name"] in overall
        best_success = max((p["success_rate"] or 0.0) for p in classical)
        placed = []
        for name in names[n_sweep:]:
            row = rows[name]
            p = {"name": name, "family": "policy", "knob": None, **{k: row.get(k) for k in keep}}
            p["dominated_by"] = [q["name"] for q in sorted(dominators(p, classical), key=lambda q: _key(q)[-1])]
            p["success_within_0.05_of_best_classical"] = (p["success_rate"] or 0.0) >= best_success - 0.05
            placed.append(p)
            samples[name] = per_episode(res, name)
        for p in points:
            if p["family"].startswith("preference:"):
                p["dominated_by"] = [q["name"] for q in dominators(p, classical)]
        sets: dict[str, list[np.ndarray]] = {f: [samples[p["name"]] for p in points if p["family"] == f] for f in fam_names}
        sets["classical"] = [samples[p["name"]] for p in classical]
        for p in placed:
            sets[p["name"]] = [samples[p["name"]]]
        out[s] = {"points": points, "family_fronts": fam_front, "front": overall, "policies": placed,
                  "reference_point": reference, "hypervolume": _bootstrap_hypervolumes(sets, reference, episodes)}
    settings = dict(res.settings)
    settings.update(r_scales=[float(x) for x in r_scales], pid_deadbands=[float(x) for x in pid_deadbands],
                    pid_gain_scales=[float(x) for x in pid_gain_scales],
                    mpc_energy_weights=[float(x) for x in mpc_energy_weights],
                    weight_grids=[{"preference": m, "weights": [list(w) for w in g]} for m, g in grids],
                    objectives=list(OBJECTIVES),
                    sweep="LQR/LQG: R = PAPER_R x scale, Q as eq. 38; PID: ballast_deadband (kg) and depth-loop "
                          "gain scale; MPC: energy weight",
                    hypervolume="moocore, objectives over the reference point (each objective's largest "
                                "surviving-episode cost), 95 % percentile bootstrap over episodes")
    result = FrontResult(out, settings, res.rows)
    if plots is not None:
        result.plot(plots)
    return result

