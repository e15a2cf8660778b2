"""``vbs-gym demo``: the shipped policies against the classical front, in one screen.

    vbs-gym demo --out runs/demo          # what `make demo` runs, from the repository

Runs :func:`vbs_gym.front` on the nominal and 10-60 m scenarios (the LQR and LQG R sweeps, the
PID's dead band and gains, the MPC's energy weight, every shipped policy, the
preference-conditioned ones at a grid of weights) with a progress bar, then prints one table:
per scenario, each shipped policy and the classical points a reader compares it with (the best
classical return, the tuned LQG, the lowest-energy point of the classical front), their
objectives with 95 % intervals, success, return and whether a classical point dominates them;
and the hypervolumes. The whole front goes to ``OUT/front.json`` and its plots to
``OUT/front_*.png``; the paths are printed last.
"""

from __future__ import annotations

import argparse
import os
from pathlib import Path
from typing import Any

HELP = "the shipped policies against the classical front, summarised in one screen (make demo)"

#: The shipped policies the demo places (agents/policies in the repository), and the
#: preference-conditioned ones, evaluated at a grid of weights.
POLICIES = ("ppo_lqg_residual.zip", "ppo_mlp_estimate.zip", "ppo_mlp_estimate_disturbed.zip", "ppo_mlp.zip",
            "torchrl_ppo_mlp.pt")
PREFERENCE_POLICIES = ("ppo_lqg_residual_preference.zip", "ppo_preference.zip")
SCENARIOS = ("nominal", "targets_10_60")


def _ci(p: dict[str, Any], key: str, scale: float = 1.0, digits: int = 1) -> str:
    v, ci = p.get(key), p.get(key + "_ci95")
    if v is None:
        return "-"
    text = f"{v / scale:.{digits}f}"
    if ci and None not in ci:
        text += f" [{ci[0] / scale:.{digits}f}, {ci[1] / scale:.{digits}f}]"
    return text


def _best(points: list[dict[str, Any]], key: str, sign: float) -> dict[str, Any] | None:
    usable = [p for p in points if p.get(key) is not None]
    return max(usable, key=lambda p: sign * p[key]) if usable else None


def summary(result: Any, policy_names: list[str]) -> str:
    """The one-screen table of a :class:`~vbs_gym.evaluation.front.FrontResult`."""
    head = (f"{'policy':<44} {'arrival s':>9} {'hover m^2 s':>18} {'energy kJ':>18} {'success':>7} {'return':>8}  "
            "objective space")
    lines = []
    for scen, d in result.scenarios.items():
        lines += [f"== {scen} ==", head, "-" * len(head)]
        rows: list[tuple[dict[str, Any], str]] = []
        for p in d["policies"]:
            doms = p.get("dominated_by") or []
            rows.append((p, "undominated" if not doms else f"dominated ({len(doms)} points)"))
        # A preference-conditioned policy's points are a family of their own: its point at the
        # default weights here (the hypervolume line has the whole family).
        for p in d["points"]:
            if str(p["family"]).startswith("preference:") and p["name"].endswith("@w=1,1,1"):
                doms = [q for q in d["points"] if not str(q["family"]).startswith("preference:")
                        and all(q[k] <= p[k] for k in ("arrival_time_s", "hover_error_m2s", "energy_j"))]
                rows.append((p, "undominated" if not doms else f"dominated ({len(doms)} points)"))
        classical = [p for p in d["points"] if not str(p["family"]).startswith("preference:")]
        front = [p for p in classical if p.get("on_front")]
        picks = {"best classical return": _best(classical, "mean_return", 1.0),
                 "lowest classical energy": _best(front, "energy_j", -1.0)}
        tuned = next((p for p in classical if p["name"] == "lqg_r300"), None)
        if tuned is not None:
            picks["lqg_tuned"] = tuned
        for label, p in picks.items():
            if p is not None:
                rows.append((dict(p, name=f"{p['name']} ({label})"), "on the classical front" if p.get("on_front") else ""))
        for p, tag in rows:
            lines.append(
                f"{p['name'][:44]:<44} {_ci(p, 'arrival_time_s', digits=0).split(' ')[0]:>9} "
                f"{_ci(p, 'hover_error_m2s'):>18} {_ci(p, 'energy_j', 1000.0):>18} "
                f"{'-' if p.get('success_rate') is None else format(p['success_rate'], '.2f'):>7} "
                f"{'-' if p.get('mean_return') is None else format(p['mean_return'], '.1f'):>8}  {tag}"
            )
        hv = d["hypervolume"]
        pref = {k: v for k, v in hv.items() if k.startswith("preference:")}
        parts = [f"classical {hv['classical']['value']:.3f}"] + [
            f"{k.split(':', 1)[1].split('@')[0]} {v['value']:.3f}" for k, v in pref.items()]
        lines.append("hypervolume: " + ", ".join(parts))
        lines.append("")
    return "\n".join(lines).rstrip()


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="runs/demo", help="folder of the JSON and the plots (default runs/demo)")
    p.add_argument("--policies-dir", default="agents/policies", help="the shipped policies (default agents/policies)")
    p.add_argument("--episodes", type=int, default=16, help="episodes per point and scenario (default 16)")
    p.add_argument("--no-progress", dest="progress", action="store_false", default=True)


def run(args: argparse.Namespace) -> int:
    from .._core import OptionError
    from ..evaluation.front import front

    folder = Path(args.policies_dir)
    if not folder.is_dir():
        raise OptionError(f"no folder {folder} of shipped policies: run from the repository, or give --policies-dir")
    policies = [os.fspath(folder / n) for n in POLICIES if (folder / n).is_file()]
    preference = [os.fspath(folder / n) for n in PREFERENCE_POLICIES if (folder / n).is_file()]
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    result = front(list(SCENARIOS), policies, preference_policies=preference, episodes=args.episodes,
                   progress=args.progress, plots=out)
    json_path = out / "front.json"
    result.to_json(json_path)
    print(summary(result, policies))
    plots = sorted(str(p) for p in out.glob("front_*.png"))
    print(f"\n{args.episodes} episodes per row, seeds 0-{args.episodes - 1}; intervals 95 % bootstrap; the return at "
          "weights (1, 1, 1)")
    print(f"the whole front: {json_path}")
    for i, path in enumerate(plots):
        print(f"{'plots:' if i == 0 else '':<16} {path}")
    return 0
