"""Time the renderer: milliseconds per rgb_array frame.

    .venv/bin/python scripts/bench_render.py            # Renderer.draw alone, and env.render() if built
    .venv/bin/python scripts/bench_render.py --frames 2000

Frames follow a moving dive (depth, pitch, ballast and flow change every frame,
so the close-up, the readout and the sprites are redrawn); the first 50 frames
warm the caches and are not timed.  Prints the median and the 95th percentile.
Issue 7 asked for under 2 ms a frame; the tests check what is drawn, and the
time per frame is measured here (about 1 ms on the 2-core development machine).
"""

from __future__ import annotations

import argparse
import importlib
import math
import sys
import time
import types
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]


def _render_module():
    try:
        return importlib.import_module("vbs_gym.render")
    except ImportError:  # the extension is not built: use the source tree
        pkg = types.ModuleType("_vbs_gym_src")
        pkg.__path__ = [str(ROOT / "bindings" / "python" / "vbs_gym")]
        sys.modules["_vbs_gym_src"] = pkg
        return importlib.import_module("_vbs_gym_src.render")


def frames(vehicle: str, n: int):
    crush, target, cap = (100.0, 60.0, 2.5) if vehicle == "auv" else (2.5, 2.0, 1.5)
    tanks = 2 if vehicle == "auv" else 1
    for i in range(n):
        s = i / n
        yield dict(
            time=float(i),
            depth=target * s,
            pitch=math.radians(3 * math.sin(i / 17)),
            target_depth=target,
            crush_depth=crush,
            ballast=[cap * math.sin(i / 40 + j) for j in range(tanks)],
            pump_flow=[(5 / 60) * math.cos(i / 30 + j) for j in range(tanks)],
            tank_capacity=cap,
            max_flow=5 / 60,
            energy=12.3 * i,
            depth_error=target * (s - 1),
            pycnocline=dict(density_jump=1.5, center_depth=40.0, thickness=10.0) if vehicle == "auv" else None,
        )


def report(name, times):
    t = np.asarray(times) * 1e3
    print(f"{name:32s} median {np.median(t):.3f} ms  p95 {np.percentile(t, 95):.3f} ms  ({len(t)} frames)")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser()
    ap.add_argument("--frames", type=int, default=1000)
    args = ap.parse_args(argv)
    render = _render_module()
    for vehicle in ("auv", "buoy"):
        r = render.Renderer(vehicle)
        fr = list(frames(vehicle, args.frames + 50))
        for f in fr[:50]:
            r.draw(f)
        times = []
        for f in fr[50:]:
            t0 = time.perf_counter()
            r.draw(f)
            times.append(time.perf_counter() - t0)
        report(f"Renderer('{vehicle}').draw", times)
    try:
        import gymnasium as gym

        import vbs_gym  # noqa: F401
    except Exception as e:  # noqa: BLE001
        print(f"env.render() not timed: vbs_gym is not importable ({e})")
        return 0
    for env_id in ("VBSHover-v1", "VBSBuoy-v1"):
        env = gym.make(env_id, render_mode="rgb_array")
        env.reset(seed=0)
        a = np.full(env.action_space.shape, 0.3, np.float32)
        times = []
        for i in range(args.frames + 50):
            _, _, term, trunc, _ = env.step(a if (i // 60) % 2 == 0 else -a)
            if term or trunc:
                env.reset()
            t0 = time.perf_counter()
            env.render()
            if i >= 50:
                times.append(time.perf_counter() - t0)
        env.close()
        report(f"{env_id} env.render()", times)
    return 0


if __name__ == "__main__":
    sys.exit(main())
