"""The energy-aware MPC (vbs_gym.mpc, OSQP): reaches the target, keeps its limits, refuses bad options."""

from __future__ import annotations

import numpy as np
import pytest

pytest.importorskip("osqp")

import gymnasium as gym  # noqa: E402

import vbs_gym  # noqa: E402
from vbs_gym._core import AUV_OBS_NAMES, observation_scales  # noqa: E402
from vbs_gym.mpc import MPC  # noqa: E402


def _obs(depth, target=60.0, ballast=(0.0, 0.0), **state):
    sc = observation_scales()
    phys = {"depth_error": depth - target, "depth": depth, "heave_velocity": 0.0, "pitch": 0.0, "pitch_rate": 0.0,
            "ballast1": ballast[0], "ballast2": ballast[1], "pump_flow1": 0.0, "pump_flow2": 0.0, **state}
    # The learning entries (fine copies, last command, integral) are 0 here: the MPC reads the
    # first nine.
    return np.array([phys.get(k, 0.0) / sc[k] for k in AUV_OBS_NAMES], dtype=np.float32)


def test_reaches_the_target_noise_free():
    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=2, sensor_noise=False, max_episode_steps=500)
    pol = MPC(envs)
    obs, _ = envs.reset(seed=0)
    pol.reset()
    for _ in range(499):
        a = pol(obs)
        assert a.shape == (2, 2) and np.all(np.abs(a) <= 1.0)
        obs, _, term, trunc, info = envs.step(a)
        assert not term.any()
    assert np.all(np.abs(info["depth"] - 60.0) < 0.3)
    assert pol.solve_failures == 0
    envs.close()


def test_plan_respects_flow_tank_and_pressure_limits():
    pol = MPC(num_envs=3, sensor_noise=False)
    cap = pol.cap
    # Far above the target with the tanks nearly full: it floods, but not beyond the tanks.
    obs = np.stack([_obs(10.0, ballast=(2.3, 2.3)), _obs(60.0), _obs(67.0, ballast=(-2.0, -2.0))])
    a = pol(obs)
    plan = pol.last_plan
    tol = 1e-3
    assert np.all(plan["flood"] >= -tol) and np.all(plan["expel"] >= -tol)
    assert np.all(plan["flood"] <= pol.max_flow + tol) and np.all(plan["expel"] <= pol.max_flow + tol)
    assert np.all(np.abs(plan["ballast"]) <= cap + 1e-2)
    assert a[0].min() > 0  # floods toward the target...
    assert plan["ballast"][0].max() <= cap + 1e-2  # ...up to the tank limit
    # Below 64.6 m the pump cannot expel: the plan does not ask it to, though it is too deep.
    assert plan["expel_cap"][2] == 0.0
    assert np.all(plan["expel"][2] <= tol) and np.all(a[2] >= -1e-3)
    assert np.all(np.abs(a) <= 1.0)


def test_bad_configuration_raises_option_error():
    for kw in ({"blocks": ()}, {"blocks": (0, 2)}, {"blocks": "x"}, {"r_scale": -1.0}, {"energy_weight": -1},
               {"smoothing": float("nan")}, {"tank_margin": 0.7}):
        with pytest.raises(vbs_gym.OptionError):
            MPC(num_envs=1, **kw)
    with pytest.raises(vbs_gym.UnknownArgumentError, match="energy_weight"):
        MPC(num_envs=1, energy_wieght=1.0)
    with pytest.raises(vbs_gym.VBSGymError):
        MPC(num_envs=1, params={"vehicle": "buoy"})


def test_mpc_in_evaluate_short():
    r = vbs_gym.evaluate(["mpc"], ["noise_free"], episodes=2, max_episode_steps=300)
    (row,) = r.rows
    assert row["policy"] == "mpc" and row["energy_wh"] > 0 and row["failure_rate"] <= 1.0
