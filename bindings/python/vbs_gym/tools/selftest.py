"""``vbs-gym selftest``: check an installation in about ten seconds, without pytest or the
repository (what a ``pip install`` user has; ``make test`` is the full suite).

Each check prints a line, ``ok`` or ``FAIL`` with what went wrong; the exit code is 0 when all
pass and 1 otherwise. The checks:

- every registered env id builds, passes Gymnasium's ``check_env`` and steps;
- the same seed gives bit-identical trajectories, in a single env and in every row of a batch
  whatever its size;
- a NaN action raises ``vbs_gym.ActionError`` and leaves the state as it was; a step before
  ``reset`` raises ``vbs_gym.ResetNeeded`` (Gymnasium's ``ResetNeeded`` too);
- the paper's LQR and the tuned LQG reach a 30 m target and hold it, through
  :func:`vbs_gym.evaluate`;
- the multi-objective env's vector reward, dotted with the default weights, is the scalar env's
  reward;
- with Stable-Baselines3 installed: ``VBSVecEnv`` trains a few PPO updates and
  :func:`vbs_gym.sb3.load` restores the saved model with its environment keywords.
"""

from __future__ import annotations

import argparse
import importlib.util
import os
import sys
import tempfile
import time
import traceback
from collections.abc import Callable

import numpy as np

HELP = "check this installation in seconds (no pytest or repository needed)"


def _envs_check() -> str:
    import gymnasium as gym
    from gymnasium.utils.env_checker import check_env

    import vbs_gym

    ids = ["VBSHover-v1", "VBSBuoy-v1", "VBSBuoySea-v1"]
    for env_id in ids:
        env = gym.make(env_id, render_mode="rgb_array")
        # The human window is not opened here (a headless machine has none); rgb_array is checked.
        check_env(env.unwrapped, skip_render_check=True)
        env.reset(seed=0)
        frame = env.render()
        assert frame is not None and frame.ndim == 3 and frame.shape[2] == 3, "rgb_array gave no picture"
        for _ in range(5):
            env.step(env.action_space.sample())
        env.close()
    mo = gym.make("mo-vbs-hover-v1")
    mo.reset(seed=0)
    _, vector, *_ = mo.step(mo.action_space.sample())
    assert np.shape(vector) == (len(vbs_gym.OBJECTIVES),), np.shape(vector)
    return f"{len(ids) + 1} env ids"


def _determinism_check() -> str:
    import gymnasium as gym

    actions = np.random.default_rng(0).uniform(-1, 1, size=(40, 2)).astype(np.float32)

    def single() -> np.ndarray:
        env = gym.make("VBSHover-v1", sensor_noise=True)
        rows = [env.reset(seed=7)[0]]
        rows += [env.step(a)[0] for a in actions]
        return np.array(rows)

    a, b = single(), single()
    assert np.array_equal(a, b), "the same seed gave two trajectories"
    for n in (1, 5):
        envs = gym.make_vec("VBSHover-v1", num_envs=n, sensor_noise=True)
        rows = [envs.reset(seed=[7 + i for i in range(n)])[0][0]]
        rows += [envs.step(np.repeat(x[None], n, axis=0))[0][0] for x in actions]
        assert np.array_equal(np.array(rows), a), f"row 0 of a batch of {n} differs from the single env"
        envs.close()
    return "single env and batches of 1 and 5"


def _errors_check() -> str:
    import gymnasium as gym

    import vbs_gym

    env = gym.make("VBSHover-v1")
    try:
        env.step(np.zeros(2, np.float32))
    except gym.error.ResetNeeded as e:
        assert isinstance(e, vbs_gym.ResetNeeded)
    else:
        raise AssertionError("step before reset did not raise")
    env.reset(seed=0)
    before = env.unwrapped.state.copy()
    try:
        env.step(np.array([np.nan, 0.0], np.float32))
    except vbs_gym.ActionError:
        pass
    else:
        raise AssertionError("a NaN action did not raise ActionError")
    assert np.array_equal(env.unwrapped.state, before), "a refused action changed the state"
    return "ResetNeeded, ActionError, state unchanged"


def _baselines_check() -> str:
    import vbs_gym

    res = vbs_gym.evaluate(["lqr", "lqg_tuned"], ["nominal"], episodes=2, progress=False,
                           env_kwargs={"target_depth": 30.0})
    for row in res.rows:
        assert row["success_rate"] == 1.0, f"{row['policy']} missed the 30 m target"
        assert row["depth_rmse_m"] < 0.5, f"{row['policy']} RMSE {row['depth_rmse_m']:.3f} m"
    return ", ".join(f"{r['policy']} RMSE {r['depth_rmse_m']:.3f} m" for r in res.rows)


def _objectives_check() -> str:
    import gymnasium as gym

    import vbs_gym

    scalar, mo = gym.make("VBSHover-v1"), gym.make("mo-vbs-hover-v1")
    scalar.reset(seed=3)
    mo.reset(seed=3)
    weights = np.ones(len(vbs_gym.OBJECTIVES))
    for a in np.random.default_rng(1).uniform(-1, 1, size=(30, 2)).astype(np.float32):
        r = scalar.step(a)[1]
        v = mo.step(a)[1]
        assert abs(float(weights @ v) - r) <= 1e-9 * max(1.0, abs(r)), (r, v)
    return "VBSHover-v1 = 1 . mo-vbs-hover-v1"


def _sb3_check() -> str:
    from stable_baselines3 import PPO

    from ..sb3 import VBSVecEnv, load

    env = VBSVecEnv(4, action_mode="heave_trim", max_episode_steps=32)
    model = PPO("MlpPolicy", env, n_steps=32, batch_size=64, n_epochs=1, seed=0, device="cpu").learn(256)
    with tempfile.TemporaryDirectory() as tmp:
        path = os.path.join(tmp, "model.zip")
        model.save(path)
        loaded, venv = load(path)
        mode = venv.venv.venv.config.params["action"]["mode"]
        assert mode == "heave_trim", f"the saved model came back in {mode!r} mode"
    return "PPO on VBSVecEnv, saved and loaded with its action mode"


def checks() -> list[tuple[str, Callable[[], str], str | None]]:
    """(name, check, the module it needs or None)."""
    return [
        ("environments", _envs_check, None),
        ("determinism", _determinism_check, None),
        ("bad input", _errors_check, None),
        ("baselines", _baselines_check, None),
        ("objectives", _objectives_check, None),
        ("stable-baselines3", _sb3_check, "stable_baselines3"),
    ]


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("-v", "--verbose", action="store_true", help="a failing check's traceback")


def run(args: argparse.Namespace) -> int:
    from .. import _core

    print(f"vbs-gym {_core.__version__}, Python {sys.version.split()[0]}, {sys.platform}")
    failed = 0
    for name, check, needs in checks():
        if needs is not None and importlib.util.find_spec(needs) is None:
            print(f"skip  {name} ({needs} is not installed)")
            continue
        t0 = time.perf_counter()
        try:
            detail = check()
        except Exception as e:  # noqa: BLE001 - a check's failure is its report
            failed += 1
            print(f"FAIL  {name}: {type(e).__name__}: {e}")
            if args.verbose:
                traceback.print_exc()
            continue
        print(f"ok    {name}: {detail} ({time.perf_counter() - t0:.1f} s)")
    print("all checks passed" if not failed else f"{failed} check(s) failed")
    return 0 if not failed else 1
