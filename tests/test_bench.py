"""`vbs-gym bench`: a seconds-long smoke run and its JSON; the NumPy reference plant of the
benchmark agrees with the Rust core on a noise-free trajectory."""

from __future__ import annotations

import json

import numpy as np
import pytest

import vbs_gym
from vbs_gym import _core
from vbs_gym.cli import main
from vbs_gym.tools import bench

numpy_plant = bench.numpy_plant()


def test_smoke_bench_writes_the_table_and_json(tmp_path, capsys):
    path = tmp_path / "bench.json"
    assert main(["bench", "--smoke", "--quiet", "--json", str(path)]) == 0
    printed = capsys.readouterr().out
    assert "machine:" in printed and "| stepper | batch |" in printed
    result = json.loads(path.read_text())
    assert set(result) >= {"machine", "settings", "rows", "call_overhead", "ratios", "arithmetic", "notes"}
    assert result["settings"]["sizes"] == list(bench.SMOKE_SIZES)
    assert result["machine"]["logical_cpus"] >= 1 and result["machine"]["cpu"]
    kinds = {r["kind"] for r in result["rows"]}
    assert kinds == set(bench.KINDS)
    for r in result["rows"]:
        assert r["kind"] in bench.KINDS and r["num_envs"] in bench.SMOKE_SIZES and r["threads"] in (1, 2)
        assert r["runs"] == 3 and len(r["env_steps_per_s_runs"]) == 3
        assert r["env_steps_per_s"] > 0 and r["sim_s_per_wall_s"] == pytest.approx(r["env_steps_per_s"])
        assert r["env_steps_per_s"] == pytest.approx(float(np.median(r["env_steps_per_s_runs"])))
        if r["kind"] in ("sync", "numpy"):
            assert r["threads"] == 1
    assert result["call_overhead"]["gym_make_step_us"] > 0
    assert result["call_overhead"]["core_binding_step_us"] > 0


def test_ratios_pair_the_runs_that_ran_back_to_back():
    def row(kind, t, runs):
        return {"kind": kind, "num_envs": 4096, "threads": t, "env_steps_per_s_runs": runs,
                "env_steps_per_s": float(np.median(runs))}

    # A neighbour's load halves both sides of the second turn: the paired ratio stays 20.
    rows = [row("vector", 1, [100.0, 50.0, 100.0]), row("numpy", 1, [5.0, 2.5, 5.0]),
            row("vector", 2, [180.0, 90.0, 170.0])]
    r = bench.ratios(rows)
    assert r["vector/numpy n=4096"] == pytest.approx(20.0)
    assert r["vector 2 threads/numpy n=4096"] == pytest.approx(36.0)
    assert r["vector 2 threads/1 thread n=4096"] == pytest.approx(1.8)
    assert "vector/sync n=4096" not in r and "vector/rust n=4096 threads=1" not in r


def test_rust_throughput_times_the_core_loop_and_refuses_bad_arguments():
    rates, simd = _core.rust_throughput(16, 3, threads=1, repeats=2)
    assert len(rates) == 2 and all(r > 0 for r in rates)
    assert simd in ("Portable", "Avx2", "Avx512")
    for bad in ({"num_envs": 0}, {"steps": 0}, {"repeats": 0}, {"threads": 0}):
        kwargs = {"num_envs": 4, "steps": 2, "threads": 1, "repeats": 1, **bad}
        with pytest.raises(vbs_gym.OptionError):
            _core.rust_throughput(**kwargs)
    with pytest.raises(vbs_gym.ParameterError):
        _core.rust_throughput(4, 2, params_json='{"pump": {"max_flow": -1}}')


def test_numpy_plant_matches_the_core_noise_free():
    """600 s of valve switches, slews, reversals, a tank running full and a surfacing: the
    NumPy plant (fixed drag quadrature) stays within 1e-4 m of the core's depth, and its pumps
    (the same phase logic) give the same ballast to 1e-12 kg."""
    n = 4
    params = {"sensors": {"enabled": False}, "observation": {"mode": "state"}}
    core = _core.BatchEnv(json.dumps(params), num_envs=n, seed=0)
    core.reset()
    plant = numpy_plant.NumpyAUV(n, drag_nodes=32)
    worst = np.zeros(6)
    for t in range(600):
        a = np.array(
            [
                [0.3 * np.sin(0.05 * t), -0.2 * np.cos(0.03 * t)],
                [1.0 if t < 10 else (-1.0 if 60 < t < 80 else 0.0), 0.5 if t < 10 else 0.0],
                [0.1, 0.1] if t < 100 else [-0.1, -0.1],
                # Reversals on both pumps, a little apart (an opposed pair pitches past the limit).
                [0.2 * np.sign(np.sin(0.1 * t)), 0.1 * np.sign(np.sin(0.1 * t))],
            ]
        )
        obs, reward, terminated, truncated, _ = core.step(a)
        obs2, reward2, terminated2, truncated2 = plant.step(a)
        states = np.stack([core.state(i) for i in range(n)])
        worst = np.maximum(worst, np.abs(states - plant.s.T).max(axis=0))
        assert not terminated.any() and not terminated2.any()
    assert worst[3] < 1e-4, worst
    assert worst[4] < 1e-12 and worst[5] < 1e-12, worst
    assert np.abs(reward - reward2).max() < 1e-5
    assert np.abs(obs - obs2).max() < 1e-5
    # The trajectory did go somewhere: some environment dived and some ballast moved.
    assert states[:, 3].max() > 10.0 and np.abs(states[:, 4]).max() > 0.5


def test_the_flop_count_follows_the_physics_step():
    """The arithmetic line counts the physics steps of the parameters in use: five at the default
    0.2 s, ten at 0.1 s, each the same per-step count, plus the per-control-step work."""
    from vbs_gym.tools import bench

    p = json.loads(_core.default_params())
    assert p["timing"]["physics_step"] == 0.2
    five = bench.flops_per_env_step(p)
    p["timing"]["physics_step"] = 0.1
    ten = bench.flops_per_env_step(p)
    assert five == bench.flops_per_env_step()
    assert ten - five == 5 * bench.FLOPS_PER_PHYSICS_STEP
    assert five == 5 * bench.FLOPS_PER_PHYSICS_STEP + bench.FLOPS_PER_CONTROL_STEP
