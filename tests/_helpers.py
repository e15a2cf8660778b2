"""Helpers of the vbs_gym tests: exact (bit-identical) comparison of results."""

from __future__ import annotations

from typing import Any

import numpy as np

# Short episodes that end both ways: a 1.2 m water column (terminated when the vehicle reaches
# it) and 30-step episodes (truncated), so autoreset paths run within a few dozen steps.
SHORT = dict(params={"episode": {"crush_depth": 1.2}}, target_depth=0.6, max_episode_steps=30)
SHORT_BUOY = dict(params={"episode": {"crush_depth": 1.0, "max_time": 300.0}}, target_depth=0.5, max_episode_steps=20)


def assert_same(a: Any, b: Any, path: str = "") -> None:
    """a and b are equal bit for bit: same types, dtypes, shapes, keys and values."""
    if isinstance(a, dict):
        assert isinstance(b, dict), f"{path}: dict vs {type(b)}"
        assert set(a) == set(b), f"{path}: keys differ: {sorted(set(a) ^ set(b))}"
        for k in a:
            assert_same(a[k], b[k], f"{path}.{k}")
    elif isinstance(a, (tuple, list)):
        assert type(a) is type(b) and len(a) == len(b), f"{path}: {type(a)} vs {type(b)}"
        for i, (x, y) in enumerate(zip(a, b)):
            assert_same(x, y, f"{path}[{i}]")
    elif isinstance(a, np.ndarray):
        assert isinstance(b, np.ndarray), f"{path}: array vs {type(b)}"
        assert a.dtype == b.dtype, f"{path}: dtype {a.dtype} vs {b.dtype}"
        assert a.shape == b.shape, f"{path}: shape {a.shape} vs {b.shape}"
        if a.dtype == object:
            for i, (x, y) in enumerate(zip(a, b)):
                assert_same(x, y, f"{path}[{i}]")
        else:
            assert np.array_equal(a, b, equal_nan=True), f"{path}: values differ\n{a}\n{b}"
            assert a.tobytes() == b.tobytes(), f"{path}: bits differ"
    elif isinstance(a, (float, np.floating)):
        assert type(a) is type(b), f"{path}: {type(a)} vs {type(b)}"
        assert np.float64(a).tobytes() == np.float64(b).tobytes(), f"{path}: {a!r} vs {b!r}"
    else:
        assert type(a) is type(b), f"{path}: {type(a)} vs {type(b)}"
        assert a == b, f"{path}: {a!r} vs {b!r}"


def action_sequence(n_steps: int, n_envs: int, tanks: int, seed: int = 0, bias: Any = 0.5) -> np.ndarray:
    """Random float32 actions in [-1, 1] plus a bias per environment (flooding, positive, makes
    episodes terminate; expelling keeps the vehicle at the surface until truncation)."""
    rng = np.random.default_rng(seed)
    a = rng.uniform(-1.0, 1.0, size=(n_steps, n_envs, tanks)) + np.asarray(bias).reshape(-1, 1)
    return np.clip(a, -1.0, 1.0).astype(np.float32)
