"""Learning curves of the recommended plain-MLP configurations (docs/agents.md).

    python scripts/learning_curves.py agents/curves            # plots + table from the runs
    python scripts/learning_curves.py agents/curves --baselines  # (re)evaluate the baselines first

``agents/curves/<config>_seed<S>/eval.jsonl`` holds one line per evaluation of a run (written by
``vbs-gym train`` and the torchrl trainer: env steps, wall time since the run started, and the
metrics of each evaluated scenario with the deterministic policy: 16 episodes, seeds 10000 + i).
``agents/curves/baselines.json`` holds the classical controllers on the same scenarios, episodes
and seeds (``vbs-gym eval --json``), drawn as horizontal lines.

Writes ``docs/images/learning_curves.png`` (against env steps) and
``docs/images/learning_curves_wall.png`` (against wall time): the mean over seeds per
configuration, with the spread (min to max) shaded; and prints a Markdown table of each
configuration's last evaluation, mean and standard deviation over seeds.
"""

from __future__ import annotations

import argparse
import json
import re
import subprocess
import sys
from collections import defaultdict
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCENARIOS = ("nominal", "targets_10_60")
METRICS = (
    ("mean_return", "return"),
    ("depth_rmse_m", "depth RMSE (m)"),
    ("energy_wh", "pump energy (Wh)"),
    ("success_rate", "success rate"),
)
BASELINES = ("lqr", "lqr_tuned", "lqg_tuned", "pid", "mpc")
RUN = re.compile(r"^(?P<config>.+)_seed(?P<seed>\d+)$")


def load_runs(root: Path) -> dict[str, list[list[dict]]]:
    """config name -> one list of evaluation lines per seed."""
    runs: dict[str, list[list[dict]]] = defaultdict(list)
    for d in sorted(p for p in root.iterdir() if p.is_dir()):
        m = RUN.match(d.name)
        f = d / "eval.jsonl"
        if m and f.exists():
            lines = [json.loads(s) for s in f.read_text().splitlines() if s.strip()]
            if lines:
                runs[m["config"]].append(lines)
    return dict(runs)


def evaluate_baselines(path: Path, episodes: int = 16, seed: int = 10_000) -> None:
    cmd = [sys.executable, "-m", "vbs_gym", "eval", "--episodes", str(episodes), "--seed", str(seed),
           "--no-progress", "--json", str(path)]
    for s in SCENARIOS:
        cmd += ["--scenario", s]
    for b in BASELINES:
        cmd += ["--policy", b]
    subprocess.run(cmd, check=True, cwd=ROOT)


def _series(lines: list[dict], x: str, key: str) -> tuple[np.ndarray, np.ndarray]:
    xs = np.array([float(d.get(x, np.nan)) for d in lines])
    ys = np.array([np.nan if d.get(key) is None else float(d[key]) for d in lines])
    return xs, ys


def plot(runs: dict, baselines: list[dict], out: Path, x: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, axes = plt.subplots(len(SCENARIOS), len(METRICS), figsize=(4.2 * len(METRICS), 3.4 * len(SCENARIOS)))
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for r, scen in enumerate(SCENARIOS):
        for c, (metric, label) in enumerate(METRICS):
            ax = axes[r, c]
            key = f"{scen}/{metric}"
            for k, (config, seeds) in enumerate(sorted(runs.items())):
                # Align seeds on their common evaluation points (by index).
                n = min(len(s) for s in seeds)
                xs = np.array([_series(s[:n], x, key)[0] for s in seeds])
                ys = np.array([_series(s[:n], x, key)[1] for s in seeds])
                xm = np.nanmean(xs, axis=0) / (1e6 if x == "timesteps" else 60.0)
                colour = colours[k % len(colours)]
                ax.plot(xm, np.nanmean(ys, axis=0), color=colour, label=f"{config} ({len(seeds)} seeds)")
                if len(seeds) > 1:
                    ax.fill_between(xm, np.nanmin(ys, axis=0), np.nanmax(ys, axis=0), color=colour, alpha=0.2)
            for j, row in enumerate(b for b in baselines if b["scenario"] == scen):
                v = row.get(metric)
                if v is not None:
                    ax.axhline(v, color="0.4", lw=0.8, ls=("--", ":", "-.", (0, (1, 3)), (0, (5, 2)))[j % 5])
                    ax.annotate(row["policy"], (1.0, v), xycoords=("axes fraction", "data"), fontsize=7,
                                color="0.3", ha="right", va="bottom")
            if metric == "depth_rmse_m":
                ax.set_yscale("log")
            if metric == "mean_return":
                ax.set_ylim(bottom=max(ax.get_ylim()[0], -3000))
            ax.set_title(f"{scen}: {label}", fontsize=9)
            ax.set_xlabel("env steps (M)" if x == "timesteps" else "wall time (min)", fontsize=8)
            ax.tick_params(labelsize=7)
    axes[0, 0].legend(fontsize=7, loc="lower right")
    fig.tight_layout()
    out.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(out, dpi=110)
    plt.close(fig)


def table(runs: dict, baselines: list[dict]) -> str:
    cols = [(s, m) for s in SCENARIOS for m, _ in METRICS]
    head = "| policy | seeds | env steps | wall (min) | " + " | ".join(f"{s} {m}" for s, m in cols) + " |"
    lines = [head, "|" + "---|" * (4 + len(cols))]
    for config, seeds in sorted(runs.items()):
        last = [s[-1] for s in seeds]

        def cell(key: str) -> str:
            v = np.array([np.nan if d.get(key) is None else float(d[key]) for d in last])
            if np.all(np.isnan(v)):
                return "-"
            return f"{np.nanmean(v):.3g} ± {np.nanstd(v):.2g}" if len(v) > 1 else f"{v[0]:.3g}"

        steps = np.mean([d["timesteps"] for d in last]) / 1e6
        wall = np.mean([d.get("wall_s", np.nan) for d in last]) / 60
        lines.append(f"| {config} | {len(seeds)} | {steps:.1f} M | {wall:.1f} | "
                     + " | ".join(cell(f"{s}/{m}") for s, m in cols) + " |")
    for b in BASELINES:
        rows = {r["scenario"]: r for r in baselines if r["policy"] == b}
        if rows:
            vals = []
            for s, m in cols:
                v = rows.get(s, {}).get(m)
                vals.append("-" if v is None else f"{v:.3g}")
            lines.append(f"| {b} | - | - | - | " + " | ".join(vals) + " |")
    return "\n".join(lines)


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    p.add_argument("root", nargs="?", default=str(ROOT / "agents" / "curves"))
    p.add_argument("--baselines", action="store_true", help="evaluate the baselines into ROOT/baselines.json first")
    p.add_argument("--out", default=str(ROOT / "docs" / "images" / "learning_curves.png"))
    a = p.parse_args(argv)
    root = Path(a.root)
    bpath = root / "baselines.json"
    if a.baselines or not bpath.exists():
        evaluate_baselines(bpath)
    baselines = json.loads(bpath.read_text())["results"]
    runs = load_runs(root)
    if not runs:
        print(f"no runs under {root}", file=sys.stderr)
        return 1
    out = Path(a.out)
    plot(runs, baselines, out, "timesteps")
    plot(runs, baselines, out.with_name(out.stem + "_wall.png"), "wall_s")
    print(table(runs, baselines))
    return 0


if __name__ == "__main__":
    sys.exit(main())
