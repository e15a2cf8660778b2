"""Make the README's images: one rendered frame and one episode trace.

    .venv/bin/python scripts/make_images.py            # -> docs/images/frame.png, trace.png
    .venv/bin/python scripts/make_images.py --out DIR  # elsewhere

Needs the built package (``maturin develop --release``) and matplotlib.  It runs
one noise-free ``VBSHover-v1`` episode to a 60 m target through the example
pycnocline of docs/model.md section 7 (1.5 kg/m^3 across 40 +- 10 m), under
``vbs_gym.baselines.LQR``: the digital LQR of docs/model.md section 10 (the paper's
eq. 38 weights on the linearisation at the target, zero-order hold at the 1 s
control period, K_d = dlqr(A_d, B_d, Q T, R T)), on the true state
(``obs_mode="state"``).  ``frame.png`` is the
``rgb_array`` render of the first step at which the pumps expel with the tanks
back below three-quarters full (mid-dive, braking before the target);
``trace.png`` is ``vbs_gym.plot.episode`` of the whole episode.
"""

from __future__ import annotations

import argparse
import sys
from pathlib import Path

import gymnasium as gym
import numpy as np

from vbs_gym import plot
from vbs_gym.baselines import LQR

ROOT = Path(__file__).resolve().parents[1]
PYCNOCLINE = {"enabled": True, "density_jump": 1.5, "center_depth": 40.0, "thickness": 10.0}


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images")
    ap.add_argument("--target", type=float, default=60.0)
    ap.add_argument("--steps", type=int, default=600)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    params = {"water": {"pycnocline": PYCNOCLINE}}
    env = gym.make(
        "VBSHover-v1",
        render_mode="rgb_array",
        params=params,
        target_depth=args.target,
        sensor_noise=False,
        obs_mode="state",
    )
    u = env.unwrapped
    p = u.params
    period = float(p["timing"]["control_period"])
    cap = float(p["vbs"]["tank_capacity"])
    lqr = LQR(env)  # the digital LQR of docs/model.md section 10

    def policy(obs):
        return np.asarray(lqr(np.asarray(obs, np.float32)[None]), np.float32)[0]

    obs, _ = env.reset(seed=0)
    rows = {k: [] for k in ("depth", "heave_velocity", "pitch", "ballast", "pump_flow", "step_energy")}
    frame = None
    for _ in range(args.steps):
        obs, _, term, trunc, info = env.step(policy(obs))
        for k in rows:
            rows[k].append(np.asarray(info[k], np.float64))
        # mid-dive, braking: the first step at which the pumps expel with the
        # tanks back below three-quarters full
        b, q = np.asarray(info["ballast"]), np.asarray(info["pump_flow"])
        if frame is None and np.all(q < 0) and np.all(b < 0.5 * cap):
            frame = env.render()
        if term or trunc:
            break
    if frame is None:
        frame = env.render()
    env.close()
    T = len(rows["depth"])
    trace = {k: np.asarray(v) for k, v in rows.items()}
    trace["time"] = np.arange(1, T + 1) * period
    trace["target_depth"] = args.target

    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.image

    matplotlib.image.imsave(args.out / "frame.png", frame)
    plot.episode(
        trace,
        path=args.out / "trace.png",
        title=f"VBSHover-v1: digital LQR (eq. 38 weights) to {args.target:g} m through a pycnocline, noise-free",
    )
    z = trace["depth"]
    print(f"wrote {args.out / 'frame.png'} and {args.out / 'trace.png'}")
    print(f"{T} steps; max depth {z.max():.2f} m; final depth {z[-1]:.2f} m; energy {trace['step_energy'].sum():.0f} J")
    return 0


if __name__ == "__main__":
    sys.exit(main())
