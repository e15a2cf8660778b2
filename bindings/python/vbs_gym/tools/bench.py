"""``vbs-gym bench``: environment-steps per second of every way to step the plant.

Rows (each figure the median of several timed runs after a warm-up step; at each batch size the
runs of every stepper and thread count take turns, so that the ratios compare like with like on
a shared machine):

- ``rust``: the batched stepper without Python (env-core's own timing loop, the one its
  ``throughput`` example runs, called once per run through ``_core.rust_throughput``),
- ``vector``: the native ``VectorEnv`` (:class:`vbs_gym.vector.VBSHoverVectorEnv`) from Python,
- ``sb3``: the SB3 adapter (:class:`vbs_gym.sb3.VBSVecEnv`),
- ``sync``: Gymnasium's ``SyncVectorEnv`` over ``gym.make("VBSHover-v1")``,
- ``numpy``: a plain NumPy-vectorised implementation of the same plant (the repository's
  ``benchmarks/numpy_plant.py``, not in the wheel: a benchmark's second implementation of the
  plant; from an installed package without the repository the kind is left out, with a note),

at each batch size and thread count (``sync`` and ``numpy`` are single-threaded, and ``sync``
only runs up to ``--sync-max``), plus the fixed cost of one Python call of ``step``.
Simulated seconds per wall second are env-steps/s times the control period (1 s).
"""

from __future__ import annotations

import argparse
import functools
import json
import os
import platform
import statistics
import sys
import time
from pathlib import Path
from typing import Any, Callable


@functools.lru_cache(maxsize=1)
def numpy_plant():
    """The NumPy plant of the repository's ``benchmarks/`` (None outside a checkout)."""
    import importlib.util

    path = Path(__file__).resolve().parents[4] / "benchmarks" / "numpy_plant.py"
    if not path.is_file():
        return None
    spec = importlib.util.spec_from_file_location("vbs_gym_benchmarks_numpy_plant", path)
    module = importlib.util.module_from_spec(spec)
    sys.modules[spec.name] = module
    spec.loader.exec_module(module)
    return module

HELP = "measure env-steps/s of the Rust stepper, VectorEnv, SB3, SyncVectorEnv and NumPy"
FULL_SIZES = (1, 16, 256, 4096, 16384)
SMOKE_SIZES = (1, 16)
KINDS = ("rust", "vector", "sb3", "sync", "numpy")
LABELS = {
    "rust": "pure Rust (no Python)",
    "vector": "native VectorEnv",
    "sb3": "SB3 VecEnv adapter",
    "sync": "gym SyncVectorEnv",
    "numpy": "NumPy-vectorised",
}

# Floating-point operations per environment-step of the default AUV, counted from env-core's code
# (add, subtract, multiply, divide, compare-select, min/max and conversions each count one; the
# loop-invariant products the compiler hoists are not counted). Per RK4 stage and lane: sincos 54,
# drag integrals 82, force, moment and derivatives 59 (195); per physics step four stages (780),
# the RK4 combinations and the surface condition 90, two pumps with their power 90 and the
# pressure 6 (966) per physics step; plus, per control step, the sensors (four Box-Muller pairs),
# reward and observation (~350). At the default 0.2 s physics step (five per control step) about
# 5,200 flop per env-step; :func:`flops_per_env_step` counts it for the parameters in use.
FLOPS_PER_PHYSICS_STEP = 966
FLOPS_PER_CONTROL_STEP = 350


def flops_per_env_step(params: dict[str, Any] | None = None) -> int:
    """Floating-point operations per env-step of the AUV at ``params``' timing (the defaults when
    None): the physics steps of one control step and the per-step sensors, reward, observation."""
    if params is None:
        from .. import _config

        params = _config.default_params("auv")
    t = params["timing"]
    substeps = round(float(t["control_period"]) / float(t["physics_step"]))
    return substeps * FLOPS_PER_PHYSICS_STEP + FLOPS_PER_CONTROL_STEP


def machine() -> dict[str, Any]:
    """CPU model, core count, frequency and vector width, from /proc/cpuinfo where there is one."""
    info: dict[str, Any] = {
        "cpu": platform.processor() or platform.machine(),
        "logical_cpus": os.cpu_count(),
        "python": platform.python_version(),
        "platform": platform.platform(),
    }
    try:
        text = Path("/proc/cpuinfo").read_text()
    except OSError:
        return info
    fields: dict[str, str] = {}
    for line in text.splitlines():
        if ":" in line:
            k, v = line.split(":", 1)
            fields.setdefault(k.strip(), v.strip())
    info["cpu"] = fields.get("model name", info["cpu"])
    try:
        info["mhz"] = float(fields.get("cpu MHz", "nan"))
    except ValueError:
        pass
    flags = set(fields.get("flags", "").split())
    info["simd"] = "avx512f" if "avx512f" in flags else "avx2" if "avx2" in flags else "sse2"
    info["fma"] = "fma" in flags
    cores = {(line.split(":")[1].strip()) for line in text.splitlines() if line.startswith("core id")}
    sockets = {(line.split(":")[1].strip()) for line in text.splitlines() if line.startswith("physical id")}
    if cores:
        info["physical_cores"] = len(cores) * max(len(sockets), 1)
    try:
        info["load_average"] = [round(x, 2) for x in os.getloadavg()]
    except OSError:
        pass
    return info


def peak_gflops(m: dict[str, Any], threads: int) -> dict[str, float] | None:
    """Double-precision peak of `threads` cores: two vector add/multiply ports per core (Intel
    since Haswell), with and without fused multiply-add (the core may not use FMA: bit-identical
    results across machines)."""
    mhz = m.get("mhz")
    if not mhz or mhz != mhz:
        return None
    width = {"avx512f": 8, "avx2": 4, "sse2": 2}[m.get("simd", "sse2")]
    no_fma = 2 * width * mhz * 1e6 * threads / 1e9
    return {"no_fma": no_fma, "fma": 2 * no_fma if m.get("fma") else no_fma}


def _median(xs: list[float]) -> float:
    return float(statistics.median(xs))


# --- the rows ----------------------------------------------------------------------------------


class _Prepared:
    """One configuration, ready to time: `run()` times one run and returns seconds per step."""

    def __init__(self, run: Callable[[], float], steps: int, close: Callable[[], Any] = lambda: None, **extra):
        self.run, self.steps, self.close, self.extra = run, steps, close, extra


def _python_run(step: Callable[[], Any], target_s: float, max_steps: int = 100_000, close=lambda: None) -> _Prepared:
    """Warm up, pick a step count that takes about target_s, and return a timer of that many."""
    step()
    t0 = time.perf_counter()
    step()
    one = max(time.perf_counter() - t0, 1e-7)
    steps = int(min(max(target_s / one, 1), max_steps))

    def run() -> float:
        t0 = time.perf_counter()
        for _ in range(steps):
            step()
        return (time.perf_counter() - t0) / steps

    return _Prepared(run, steps, close)


def prepare_rust(n: int, threads: int, target_s: float) -> _Prepared:
    """The core's own loop (`env_core::throughput::measure`, through `_core.rust_throughput`):
    every timed step runs in Rust with the GIL released; a short probe picks the step count."""
    from .. import _core

    probe, simd = _core.rust_throughput(n, 2, threads)
    steps = int(min(max(target_s * probe[0] / n, 2), 100_000))
    return _Prepared(lambda: n / _core.rust_throughput(n, steps, threads)[0][0], steps, simd=simd)


def _actions(n: int):
    import numpy as np

    k = np.arange(2 * n, dtype=np.float64)
    return (((k * 37) % 200) / 100.0 - 1.0).reshape(n, 2).astype(np.float32)


def prepare_vector(n: int, threads: int, target_s: float) -> _Prepared:
    from ..vector import VBSHoverVectorEnv

    env = VBSHoverVectorEnv(num_envs=n, threads=threads)
    env.reset(seed=0)
    a = _actions(n)
    return _python_run(lambda: env.step(a), target_s, close=env.close)


def prepare_sb3(n: int, threads: int, target_s: float) -> _Prepared:
    from ..sb3 import VBSVecEnv

    env = VBSVecEnv(n, threads=threads)
    env.reset()
    a = _actions(n)
    return _python_run(lambda: env.step(a), target_s, close=env.close)


def prepare_sync(n: int, target_s: float) -> _Prepared:
    import gymnasium as gym

    import vbs_gym  # noqa: F401  (registers the ids)

    env = gym.vector.SyncVectorEnv([lambda: gym.make("VBSHover-v1") for _ in range(n)])
    env.reset(seed=0)
    a = _actions(n)
    return _python_run(lambda: env.step(a), target_s, close=env.close)


def prepare_numpy(n: int, target_s: float) -> _Prepared:
    env = numpy_plant().NumpyAUV(n)
    a = _actions(n)
    return _python_run(lambda: env.step(a), target_s)


def call_overhead(target_s: float, repeats: int) -> dict[str, float]:
    """Microseconds per `step` call with one environment, from Python and (for the difference)
    the raw binding."""
    import gymnasium as gym

    import vbs_gym  # noqa: F401

    from .. import _core

    out = {}
    env = gym.make("VBSHover-v1")
    env.reset(seed=0)
    a = _actions(1)[0]
    p = _python_run(lambda: env.step(a), target_s, 1_000_000)
    out["gym_make_step_us"] = 1e6 * _median([p.run() for _ in range(repeats)])
    env.close()
    core = _core.BatchEnv(num_envs=1)
    core.reset()
    a2 = _actions(1)
    p = _python_run(lambda: core.step(a2), target_s, 1_000_000)
    out["core_binding_step_us"] = 1e6 * _median([p.run() for _ in range(repeats)])
    return out


# --- driver -------------------------------------------------------------------------------------


def measure(
    sizes: tuple[int, ...] = FULL_SIZES,
    threads: tuple[int, ...] = (1, 2),
    kinds: tuple[str, ...] = KINDS,
    repeats: int = 5,
    target_s: float = 0.2,
    sync_max: int = 4096,
    progress: bool = True,
) -> dict[str, Any]:
    """Run the benchmark and return its results (what ``--json`` writes)."""
    from ..envs import VBSHoverEnv

    control_period = float(VBSHoverEnv().params["timing"]["control_period"])
    m = machine()
    rows: list[dict[str, Any]] = []
    notes: list[str] = []
    skipped_sync = [n for n in sizes if n > sync_max]
    if "sync" in kinds and skipped_sync:
        notes.append(f"sync: batch sizes {skipped_sync} skipped (over --sync-max {sync_max}: too slow to finish in time)")
    t_start = time.perf_counter()
    preparers: dict[str, Callable[[int, int], _Prepared]] = {
        "rust": lambda n, t: prepare_rust(n, t, target_s),
        "vector": lambda n, t: prepare_vector(n, t, target_s),
        "sb3": lambda n, t: prepare_sb3(n, t, target_s),
        "sync": lambda n, t: prepare_sync(n, target_s),
        "numpy": lambda n, t: prepare_numpy(n, target_s),
    }
    for n in sizes:
        if progress:
            print(f"  n={n:<6d} {', '.join(kinds)} ...", file=sys.stderr, flush=True)
        prepared: dict[tuple[str, int], _Prepared] = {}
        for kind in kinds:
            if kind == "sync" and n > sync_max:
                continue
            for t in threads:
                if kind in ("sync", "numpy") and t != 1:
                    continue
                prepared[(kind, t)] = preparers[kind](n, t)
        # Every stepper and thread count of a batch size runs in turn, repeat after repeat, so a
        # neighbour's load hits both sides of a ratio alike (the machine is shared).
        secs: dict[tuple[str, int], list[float]] = {key: [] for key in prepared}
        for _ in range(repeats):
            for key, pr in prepared.items():
                secs[key].append(pr.run())
        for (kind, t), pr in prepared.items():
            pr.close()
            rates = [n / x for x in secs[(kind, t)]]
            rate = _median(rates)
            rows.append(
                {
                    "kind": kind,
                    "num_envs": n,
                    "threads": t,
                    "steps_per_run": pr.steps,
                    "runs": len(rates),
                    "env_steps_per_s": rate,
                    "env_steps_per_s_runs": rates,
                    "sim_s_per_wall_s": rate * control_period,
                    "us_per_step_call": 1e6 * n / rate,
                    **pr.extra,
                }
            )
    rows.sort(key=lambda r: (KINDS.index(r["kind"]), r["num_envs"], r["threads"]))
    overhead = call_overhead(target_s, repeats) if "vector" in kinds else {}
    result = {
        "machine": m,
        "settings": {
            "sizes": list(sizes),
            "threads": list(threads),
            "kinds": list(kinds),
            "repeats": repeats,
            "target_s_per_run": target_s,
            "sync_max": sync_max,
            "control_period_s": control_period,
            "wall_s": None,
        },
        "rows": rows,
        "call_overhead": overhead,
        "ratios": ratios(rows),
        "arithmetic": arithmetic(rows, m),
        "notes": notes,
    }
    result["settings"]["wall_s"] = time.perf_counter() - t_start
    return result


def _rate(rows, kind, n, t=1):
    for r in rows:
        if r["kind"] == kind and r["num_envs"] == n and r["threads"] == t:
            return r["env_steps_per_s"]
    return None


def _runs(rows, kind, n, t=1):
    for r in rows:
        if r["kind"] == kind and r["num_envs"] == n and r["threads"] == t:
            return r["env_steps_per_s_runs"]
    return None


def _ratio(a: list[float] | None, b: list[float] | None) -> float | None:
    """The median over the repeats of a's run over b's run of the same turn (they ran back to
    back, so they saw the same load)."""
    if not a or not b:
        return None
    return _median([x / y for x, y in zip(a, b)])


def ratios(rows: list[dict[str, Any]]) -> dict[str, float]:
    """The issue's target ratios, where both sides were measured (medians of paired runs)."""
    out: dict[str, float] = {}
    sizes = sorted({r["num_envs"] for r in rows})
    for n in sizes:
        candidates = {}
        if n >= 1024:
            for t in (1, 2):
                candidates[f"vector/rust n={n} threads={t}"] = (("vector", t), ("rust", t))
        if n >= 4096:
            for kind in ("rust", "vector"):
                candidates[f"{kind} 2 threads/1 thread n={n}"] = ((kind, 2), (kind, 1))
        if n >= 256:
            for other in ("sync", "numpy"):
                candidates[f"vector/{other} n={n}"] = (("vector", 1), (other, 1))
                candidates[f"vector 2 threads/{other} n={n}"] = (("vector", 2), (other, 1))
        for name, ((k1, t1), (k2, t2)) in candidates.items():
            r = _ratio(_runs(rows, k1, n, t1), _runs(rows, k2, n, t2))
            if r is not None:
                out[name] = r
    return out


def arithmetic(rows: list[dict[str, Any]], m: dict[str, Any]) -> list[dict[str, Any]]:
    """The pure-Rust stepper against the cores' double-precision peak."""
    out = []
    for r in rows:
        if r["kind"] != "rust" or r["num_envs"] < 4096:
            continue
        peak = peak_gflops(m, r["threads"])
        if not peak:
            continue
        flops = flops_per_env_step()
        gflops = r["env_steps_per_s"] * flops / 1e9
        out.append(
            {
                "num_envs": r["num_envs"],
                "threads": r["threads"],
                "flops_per_env_step": flops,
                "gflops": gflops,
                "peak_gflops_no_fma": peak["no_fma"],
                "peak_gflops_fma": peak["fma"],
                "fraction_of_no_fma_peak": gflops / peak["no_fma"],
            }
        )
    return out


def _fmt_rate(x: float) -> str:
    if x >= 1e6:
        return f"{x / 1e6:.2f} M"
    if x >= 1e3:
        return f"{x / 1e3:.1f} k"
    return f"{x:.0f} "


def table(result: dict[str, Any]) -> str:
    """The results as a fixed-width text table (Markdown-compatible)."""
    m = result["machine"]
    lines = [
        f"machine: {m.get('cpu')}, {m.get('physical_cores', '?')} cores / {m.get('logical_cpus')} logical CPUs, "
        f"{m.get('mhz', 0):.0f} MHz, {m.get('simd', '?')}; Python {m.get('python')}; "
        f"load average at start {m.get('load_average')}",
        f"each figure: median of {result['settings']['repeats']} runs of ~{result['settings']['target_s_per_run']} s; "
        f"sim s/s = env-steps/s x {result['settings']['control_period_s']} s control period",
        "",
    ]
    threads = result["settings"]["threads"]
    header = "| stepper | batch |" + "".join(f" {t} thr env-steps/s | {t} thr sim s/s |" for t in threads)
    lines += [header, "|" + "---|" * (2 + 2 * len(threads))]
    for kind in result["settings"]["kinds"]:
        for n in result["settings"]["sizes"]:
            cells = []
            any_row = False
            for t in threads:
                rate = _rate(result["rows"], kind, n, t)
                if rate is None:
                    cells += ["-", "-"]
                else:
                    any_row = True
                    cells += [_fmt_rate(rate), _fmt_rate(rate * result["settings"]["control_period_s"])]
            if any_row:
                lines.append(f"| {LABELS[kind]} | {n} | " + " | ".join(cells) + " |")
    oh = result.get("call_overhead") or {}
    if oh:
        lines += [
            "",
            f"fixed cost of one Python step call (1 env): gym.make env.step {oh['gym_make_step_us']:.1f} us, "
            f"raw binding _core.BatchEnv.step {oh['core_binding_step_us']:.1f} us",
        ]
        rust1 = _rate(result["rows"], "rust", 1, 1)
        if rust1:
            lines.append(
                f"  (the Rust step itself at n=1: {1e6 / rust1:.2f} us, so the Python layers add "
                f"{oh['gym_make_step_us'] - 1e6 / rust1:.1f} us per call)"
            )
    if result.get("ratios"):
        lines += ["", "ratios (same run; the median over the repeats of back-to-back runs):"]
        lines += [f"  {k}: {v:.2f}" for k, v in result["ratios"].items()]
    for a in result.get("arithmetic") or []:
        lines.append(
            f"arithmetic: rust n={a['num_envs']} threads={a['threads']}: ~{a['flops_per_env_step']} flop/env-step -> "
            f"{a['gflops']:.2f} GFLOP/s = {100 * a['fraction_of_no_fma_peak']:.1f} % of the no-FMA peak "
            f"{a['peak_gflops_no_fma']:.0f} GFLOP/s ({a['peak_gflops_fma']:.0f} with FMA)"
        )
    for note in result.get("notes") or []:
        lines.append(f"note: {note}")
    lines.append(f"bench wall time {result['settings']['wall_s']:.1f} s")
    return "\n".join(lines)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--sizes", type=int, nargs="+", default=None, help=f"batch sizes (default {FULL_SIZES})")
    p.add_argument("--threads", type=int, nargs="+", default=[1, 2], help="thread counts (default 1 2)")
    p.add_argument("--kinds", nargs="+", choices=KINDS, default=list(KINDS), help="which steppers (default all)")
    p.add_argument("--repeats", type=int, default=5, help="timed runs per figure; the median is reported (default 5)")
    p.add_argument("--seconds", type=float, default=0.2, help="target length of one timed run (default 0.2 s)")
    p.add_argument("--sync-max", type=int, default=4096, help="largest batch for SyncVectorEnv (default 4096)")
    p.add_argument("--smoke", action="store_true", help="seconds-long run: batches 1 and 16, 3 short runs")
    p.add_argument("--json", default=None, metavar="FILE", help="also write the results as JSON")
    p.add_argument("--quiet", action="store_true", help="no progress lines")
    p.add_argument("--no-eval-suite", dest="eval_suite", action="store_false", default=True,
                   help="leave out the wall time of the baselines' evaluation suite (--smoke leaves it out too)")


def run(args: argparse.Namespace) -> int:
    """``vbs-gym bench``: measure, print the table, write the JSON."""
    sizes = tuple(args.sizes) if args.sizes else (SMOKE_SIZES if args.smoke else FULL_SIZES)
    repeats, seconds = (3, 0.01) if args.smoke else (args.repeats, args.seconds)
    kinds = tuple(args.kinds)
    if "numpy" in kinds and numpy_plant() is None:
        print("vbs-gym bench: the numpy kind needs the repository's benchmarks/numpy_plant.py; left out",
              file=sys.stderr)
        kinds = tuple(k for k in kinds if k != "numpy")
    result = measure(
        sizes=sizes,
        threads=tuple(args.threads),
        kinds=kinds,
        repeats=repeats,
        target_s=seconds,
        sync_max=args.sync_max,
        progress=not args.quiet,
    )
    print(table(result))
    if args.eval_suite and not args.smoke:
        result["eval_suite"] = eval_suite_time()
        e = result["eval_suite"]
        print(f"\nvbs-gym eval --policy lqr --policy lqg --policy pid (the whole suite, {e['episodes']} episodes per "
              f"row, {e['rows']} rows): {e['wall_s']:.1f} s")
    if args.json:
        Path(args.json).write_text(json.dumps(result, indent=2))
    return 0


def eval_suite_time() -> dict[str, Any]:
    """The wall time of the baselines on the whole scenario suite (the default ``vbs-gym eval``):
    what a user waits for the benchmark table of the classical controllers."""
    from ..evaluation import evaluate

    t0 = time.perf_counter()
    res = evaluate(["lqr", "lqg", "pid"], progress=False)
    wall = time.perf_counter() - t0
    return {"wall_s": round(wall, 2), "rows": len(res.rows), "episodes": int(res.rows[0]["episodes"])}
