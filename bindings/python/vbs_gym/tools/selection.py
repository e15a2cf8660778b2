"""``vbs-gym select``: score trained policies (seeds or checkpoints of one configuration) by a
fixed rule on validation episodes and name the one to ship.

The rule (docs/agents.md, "Which policy is shipped"), fixed before it was applied to any
configuration:

1. **Episodes.** Every scenario of the suite, ``--episodes`` episodes (16) from ``--seed``
   (10000: the training callback's validation seeds, not the reported 0-31), the same for every
   policy and for the paper LQR, which is the reference.
2. **Gate: the targets.** On ``nominal`` and ``targets_10_60``: the RMSE over the LQR's, the
   energy over half the LQR's, and a success of at least 0.95. ``gate`` is the worst of the four
   ratios; a policy passes when it is at most 1 and both successes hold.
3. **Score: the whole suite.** For each scenario, the RMSE over the LQR's on it. A scenario
   where the policy's success is below ``min(0.95, the LQR's success)`` (it loses the depth more
   often than the LQR, or than 1 episode in 20) counts as failed. ``suite`` is the worst ratio,
   or infinite with a failed scenario.
4. **Pick.** Among the policies that pass the gate, the lowest ``suite`` (then the lowest
   ``gate``). With none through the gate, none is picked.

The energy counts in the gate only: off the two target scenarios the suite scores the depth.
"""

from __future__ import annotations

import argparse
import json
import math
from collections.abc import Mapping, Sequence
from typing import Any

HELP = "score trained policies by the fixed selection rule on validation episodes and name the one to ship"

#: The scenarios of the gate (the issue's targets) and the reference policy.
GATE_SCENARIOS = ("nominal", "targets_10_60")
REFERENCE = "lqr"
#: Success below this (or below the LQR's, if lower) fails a scenario; the gate's success.
SUCCESS = 0.95
#: The energy target: at most this fraction of the LQR's.
ENERGY_FRACTION = 0.5

Rows = Mapping[str, Mapping[str, Any]]


def _ratio(value: Any, reference: Any) -> float:
    if value is None or reference is None or not reference > 0:
        return math.inf
    return float(value) / float(reference)


def gate(policy: Rows, lqr: Rows) -> tuple[float, bool, dict[str, float]]:
    """(the worst of the four target ratios, whether the gate passes, the ratios by name) from
    per-scenario metric rows (``depth_rmse_m``, ``energy_wh``, ``success_rate``)."""
    ratios: dict[str, float] = {}
    ok = True
    for s in GATE_SCENARIOS:
        p, r = policy[s], lqr[s]
        ratios[f"{s}/rmse"] = _ratio(p["depth_rmse_m"], r["depth_rmse_m"])
        ratios[f"{s}/energy"] = _ratio(p["energy_wh"], None if r["energy_wh"] is None else ENERGY_FRACTION * r["energy_wh"])
        ok = ok and (p["success_rate"] or 0.0) >= SUCCESS
    worst = max(ratios.values())
    return worst, ok and worst <= 1.0, ratios


def suite(policy: Rows, lqr: Rows) -> tuple[float, dict[str, float]]:
    """(the worst RMSE ratio over the scenarios, infinite with a failed one; the ratios by
    scenario, a failed scenario's infinite)."""
    ratios: dict[str, float] = {}
    for s, r in lqr.items():
        p = policy[s]
        holds = (p["success_rate"] or 0.0) >= min(SUCCESS, r["success_rate"] or 0.0)
        ratios[s] = _ratio(p["depth_rmse_m"], r["depth_rmse_m"]) if holds else math.inf
    return max(ratios.values()), ratios


def choose(scores: Mapping[str, tuple[float, bool, float]]) -> str | None:
    """The pick from ``{name: (gate, passes, suite)}``: the lowest suite score among those
    through the gate, then the lowest gate; None when none passes."""
    through = [(sc, g, name) for name, (g, ok, sc) in scores.items() if ok]
    return min(through)[2] if through else None


def select(policies: Sequence[str], *, episodes: int = 16, seed: int = 10_000, progress: bool | None = None) -> dict[str, Any]:
    """Evaluate ``policies`` and the LQR on the whole suite and apply the rule: a dict with
    ``rows`` (every evaluation row), ``scores`` (name -> gate, passes, suite and the ratios) and
    ``pick`` (a name or None)."""
    from ..evaluation import evaluate

    res = evaluate([REFERENCE, *policies], None, episodes=episodes, seed=seed, progress=progress)
    names = res.settings["policies"]
    by: dict[str, dict[str, Mapping[str, Any]]] = {n: {} for n in names}
    for row in res.rows:
        by[row["policy"]][row["scenario"]] = row
    lqr = by[names[0]]
    scores: dict[str, dict[str, Any]] = {}
    for spec, name in zip(policies, names[1:]):
        # Named by the spec as given (seeds' models share a file name), less its statistics.
        label = spec.split("@")[0] if isinstance(spec, str) else name
        label = label if label not in scores else name
        g, ok, gr = gate(by[name], lqr)
        sc, sr = suite(by[name], lqr)
        scores[label] = {"gate": g, "passes": ok, "suite": sc, "gate_ratios": gr, "suite_ratios": sr,
                         "success": {s: by[name][s]["success_rate"] for s in lqr}}
    pick = choose({n: (v["gate"], v["passes"], v["suite"]) for n, v in scores.items()})
    reference = {"rmse_m": {s: r["depth_rmse_m"] for s, r in lqr.items()},
                 "success": {s: r["success_rate"] for s, r in lqr.items()}}
    return {"rows": res.rows, "scores": scores, "pick": pick, "reference": reference, "settings": res.settings}


def table(result: Mapping[str, Any]) -> str:
    scores = result["scores"]
    scen = list(next(iter(scores.values()))["suite_ratios"]) if scores else []
    width = max([24, *(len(n) for n in scores)])
    head = f"{'policy':<{width}} {'gate':>6} {'passes':>6} {'suite':>6}  " + " ".join(f"{s:>15}" for s in scen)
    lines = [head, "-" * len(head)]
    ref = result.get("reference")
    if ref is not None:
        cells = [f"{ref['rmse_m'][s] if ref['rmse_m'][s] is not None else float('nan'):6.3f} ({(ref['success'][s] or 0.0):4.2f})"
                 for s in scen]
        lines.append(f"{REFERENCE + ' (RMSE m)':<{width}} {'':>6} {'':>6} {'':>6}  " + " ".join(f"{c:>15}" for c in cells))
    for name, v in scores.items():
        cells = []
        for s in scen:
            r, ok = v["suite_ratios"][s], v["success"][s]
            cells.append(f"{'fail' if math.isinf(r) else f'{r:.2f}':>6} ({(ok or 0.0):4.2f})")
        lines.append(f"{name:<{width}} {v['gate']:6.2f} {'yes' if v['passes'] else 'no':>6} {v['suite']:6.2f}  "
                     + " ".join(f"{c:>15}" for c in cells))
    lines.append("")
    lines.append(f"pick: {result['pick'] if result['pick'] is not None else 'none (no policy passes the gate)'}")
    return "\n".join(lines)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--policy", action="append", dest="policies", required=True, metavar="SPEC",
                   help="a trained policy (as vbs-gym eval: model.zip@stats.pkl, policy.pt); repeat")
    p.add_argument("--episodes", type=int, default=16, help="episodes per scenario (default 16)")
    p.add_argument("--seed", type=int, default=10_000,
                   help="episode i uses seed SEED + i (default 10000, the validation seeds)")
    p.add_argument("--json", default=None, metavar="PATH", help="write the scores, the pick and the evaluation rows as JSON")
    p.add_argument("--progress", dest="progress", action="store_true", default=None, help="show a progress bar")
    p.add_argument("--no-progress", dest="progress", action="store_false", help="no progress bar")


def run(args: argparse.Namespace) -> int:
    result = select(args.policies, episodes=args.episodes, seed=args.seed, progress=args.progress)
    print(table(result))
    if args.json:
        # Infinite scores (a failed scenario) as null: JSON has no infinity.
        def finite(x: Any) -> Any:
            if isinstance(x, float) and not math.isfinite(x):
                return None
            if isinstance(x, Mapping):
                return {k: finite(v) for k, v in x.items()}
            if isinstance(x, (list, tuple)):
                return [finite(v) for v in x]
            return x

        with open(args.json, "w", encoding="utf-8") as f:
            json.dump(finite(dict(result)), f, indent=2)
    print(f"\ngate: the worst of RMSE / LQR and energy / (LQR / 2) on {' and '.join(GATE_SCENARIOS)}, with success "
          f">= {SUCCESS}; suite: the worst RMSE / LQR over the scenarios (in brackets the success; 'fail' below "
          f"min({SUCCESS}, the LQR's)). {args.episodes} episodes per scenario, seeds {args.seed}-{args.seed + args.episodes - 1}.")
    return 0
