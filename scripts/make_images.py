"""Make the README's images: one rendered frame and one episode trace.

    .venv/bin/python scripts/make_images.py            # -> docs/images/frame.png, trace.png
    .venv/bin/python scripts/make_images.py --out DIR  # elsewhere

Needs the built package (``maturin develop --release``) and matplotlib.  It runs
one noise-free ``VBSHover-v0`` episode to a 60 m target through the example
pycnocline of MODEL.md section 7 (1.5 kg/m^3 across 40 +- 10 m), under the
digital LQR of MODEL.md section 10 (the paper's eq. 38 weights, designed on
``vbs_gym.linearize`` discretised by zero-order hold at the 1 s control period,
K_d = dlqr(A_d, B_d, Q T, R T)), acting on the true state.  ``frame.png`` is the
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
import scipy.linalg as sla

import vbs_gym
from vbs_gym import plot

ROOT = Path(__file__).resolve().parents[1]
PYCNOCLINE = {"enabled": True, "density_jump": 1.5, "center_depth": 40.0, "thickness": 10.0}


def digital_lqr(params: dict, target: float, period: float) -> np.ndarray:
    A, B = vbs_gym.linearize(params, target_depth=target)
    n, m = B.shape
    M = np.zeros((n + m, n + m))
    M[:n, :n], M[:n, n:] = A * period, B * period
    E = sla.expm(M)
    Ad, Bd = E[:n, :n], E[:n, n:]
    Q = np.diag([2.0, 3.0, 1.0, 1.0, 0.9, 0.9]) * 1e3 * period
    R = np.diag([60.0, 60.0]) * period
    P = sla.solve_discrete_are(Ad, Bd, Q, R)
    return np.linalg.solve(R + Bd.T @ P @ Bd, Bd.T @ P @ Ad)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--out", type=Path, default=ROOT / "docs" / "images")
    ap.add_argument("--target", type=float, default=60.0)
    ap.add_argument("--steps", type=int, default=600)
    args = ap.parse_args(argv)
    args.out.mkdir(parents=True, exist_ok=True)

    params = {"water": {"pycnocline": PYCNOCLINE}}
    env = gym.make(
        "VBSHover-v0",
        render_mode="rgb_array",
        params=params,
        target_depth=args.target,
        sensor_noise=False,
        obs_mode="state",
    )
    u = env.unwrapped
    p = u.params
    period = float(p["timing"]["control_period"])
    qmax = float(p["vbs"]["max_flow"])
    cap = float(p["vbs"]["tank_capacity"])
    K = digital_lqr(params, args.target, period)
    x_ref = np.array([0.0, 0.0, 0.0, args.target, 0.0, 0.0])

    def policy(_obs):
        x = np.asarray(u.state, np.float64)[:6]
        return np.clip(-(K @ (x - x_ref)) / qmax, -1.0, 1.0).astype(np.float32)

    env.reset(seed=0)
    rows = {k: [] for k in ("depth", "heave_velocity", "pitch", "ballast", "pump_flow", "step_energy")}
    frame = None
    for _ in range(args.steps):
        _, _, term, trunc, info = env.step(policy(None))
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
        title=f"VBSHover-v0: digital LQR (eq. 38 weights) to {args.target:g} m through a pycnocline, noise-free",
    )
    z = trace["depth"]
    print(f"wrote {args.out / 'frame.png'} and {args.out / 'trace.png'}")
    print(f"{T} steps; max depth {z.max():.2f} m; final depth {z[-1]:.2f} m; energy {trace['step_energy'].sum():.0f} J")
    return 0


if __name__ == "__main__":
    sys.exit(main())
