"""The baselines against the oracle: python-control's lqr, c2d, dlqr, lqe and dlqe.

Riccati solutions and gains must agree to 1e-8 relative (in the max norm of each matrix) on
the default parameters and on randomised parameter sets; the closed loops must be stable; and
the policies must behave as documented (shapes, resets, construction from an env) and reach
60 m noise-free with the issue's acceptance numbers.
"""

from __future__ import annotations

import json

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym import _core
from vbs_gym.baselines import LQG, LQR, PAPER_Q, PAPER_R, PID, lqr_design, make

ct = pytest.importorskip("control")

RTOL = 1e-8


def assert_rel(got, want, rtol=RTOL, what=""):
    got = np.asarray(got, dtype=float)
    want = np.asarray(want, dtype=float)
    assert got.shape == want.shape, (what, got.shape, want.shape)
    scale = max(np.abs(want).max(), 1e-300)
    err = np.abs(got - want).max() / scale
    assert err <= rtol, f"{what}: relative error {err:.3e} > {rtol:.0e}"


def oracle(d: dict):
    """python-control's design of the same problem."""
    a, b = d["a"], d["b"]
    q, r = np.diag(d["q"]), np.diag(d["r"])
    t = d["control_period"]
    k, x, _ = ct.lqr(a, b, q, r)
    sysd = ct.c2d(ct.ss(a, b, np.eye(6), np.zeros((6, 2))), t, method="zoh")
    kd, xd, _ = ct.dlqr(sysd.A, sysd.B, q * t, r * t)
    return k, x, sysd.A, sysd.B, kd, xd


def check_design(d: dict, what: str):
    k, x, ad, bd, kd, xd = oracle(d)
    assert_rel(d["riccati_continuous"], x, what=f"{what}: CARE solution")
    assert_rel(d["gain_continuous"], k, what=f"{what}: lqr gain")
    assert_rel(d["a_d"], ad, what=f"{what}: c2d A")
    assert_rel(d["b_d"], bd, what=f"{what}: c2d B")
    assert_rel(d["riccati_digital"], xd, what=f"{what}: DARE solution")
    assert_rel(d["gain_digital"], kd, what=f"{what}: dlqr gain")
    # Closed-loop stability.
    acl = d["a"] - d["b"] @ d["gain_continuous"]
    assert np.linalg.eigvals(acl).real.max() < 0, what
    acl_d = d["a_d"] - d["b_d"] @ d["gain_digital"]
    assert np.abs(np.linalg.eigvals(acl_d)).max() < 1, what
    assert d["care_residual"] < 1e-10 and d["dare_residual"] < 1e-10, what


def test_paper_design_matches_python_control_on_defaults():
    d = lqr_design()
    assert d["gain_continuous"].shape == (2, 6)
    assert np.allclose(d["q"], PAPER_Q) and np.allclose(d["r"], PAPER_R)
    assert np.allclose(d["q"], np.array([2, 3, 1, 1, 0.9, 0.9]) * 1e3)
    check_design(d, "defaults")
    # The linearisation is the package's.
    a, b = vbs_gym.linearize(None, 60.0)
    assert np.array_equal(a, d["a"]) and np.array_equal(b, d["b"])
    # docs/model.md section 10: the continuous design's fast ballast poles near -3.9 rad/s.
    poles = np.array([complex(re, im) for re, im in d["closed_loop_poles"]])
    assert -5.0 < poles.real.min() < -3.0


def random_params(rng: np.random.Generator) -> tuple[dict, float]:
    p = {
        "mass": {
            "cg_z": float(rng.uniform(0.008, 0.03)),
            "trim_moment": float(rng.uniform(-2.0, 2.0)),
        },
        "hydrodynamics": {
            "surge_speed": float(rng.choice([0.0, rng.uniform(0.2, 1.5)])),
            "preset": str(rng.choice(["paper", "strip"])),
        },
        "vbs": {
            "tank_capacity": float(rng.uniform(1.5, 2.5)),
            "forward_tank_arm": float(rng.uniform(0.6, 1.2)),
            "aft_tank_arm": float(rng.uniform(0.6, 1.2)),
            "max_flow": float(rng.uniform(3.0, 8.0) / 60.0),
        },
        "water": {
            "hull_compressibility": float(rng.choice([0.0, rng.uniform(1e-10, 4e-10)])),
            "pycnocline": {"enabled": bool(rng.integers(2)), "density_jump": float(rng.uniform(0.5, 2.0))},
        },
        "timing": {"control_period": float(rng.choice([0.5, 1.0, 2.0])), "physics_step": 0.1},
    }
    return p, float(rng.uniform(10.0, 60.0))


@pytest.mark.parametrize("seed", range(8))
def test_designs_match_python_control_on_randomised_parameters(seed):
    rng = np.random.default_rng(seed)
    params, depth = random_params(rng)
    q = np.exp(rng.uniform(np.log(1.0), np.log(1e4), 6))
    r = np.exp(rng.uniform(np.log(1.0), np.log(1e3), 2))
    d = lqr_design(params, depth, q=q, r=r)
    check_design(d, f"seed {seed}")
    # The paper's weights on the same plant too.
    check_design(lqr_design(params, depth), f"seed {seed}, paper weights")


@pytest.mark.parametrize("seed", range(6))
def test_generic_solvers_match_python_control(seed):
    rng = np.random.default_rng(100 + seed)
    n, m = int(rng.integers(2, 7)), int(rng.integers(1, 4))
    a = rng.normal(size=(n, n))
    b = rng.normal(size=(n, m))
    c = rng.normal(size=(n, n))
    q = c @ c.T + 0.1 * np.eye(n)
    s = rng.normal(size=(m, m))
    r = s @ s.T + 0.5 * np.eye(m)
    k, x = _core.lqr(a, b, q, r)
    k0, x0, _ = ct.lqr(a, b, q, r)
    assert_rel(x, x0, what="CARE")
    assert_rel(k, k0, what="lqr")
    assert_rel(_core.care(a, b, q, r), x0, what="care")
    ad = a / (1.2 * np.abs(np.linalg.eigvals(a)).max()) + 0.1 * rng.normal(size=(n, n))
    kd, xd = _core.dlqr(ad, b, q, r)
    kd0, xd0, _ = ct.dlqr(ad, b, q, r)
    assert_rel(xd, xd0, what="DARE")
    assert_rel(kd, kd0, what="dlqr")
    assert_rel(_core.dare(ad, b, q, r), xd0, what="dare")
    ad2, bd2 = _core.c2d(a, b, 0.3)
    sysd = ct.c2d(ct.ss(a, b, np.eye(n), np.zeros((n, m))), 0.3, method="zoh")
    assert_rel(ad2, sysd.A, what="c2d A")
    assert_rel(bd2, sysd.B, what="c2d B")


def kalman_problem(seed: int | None):
    if seed is None:
        params, depth = {}, 60.0
    else:
        params, depth = random_params(np.random.default_rng(200 + seed))
        params["sensors"] = {"depth": {"noise": float(np.random.default_rng(seed).uniform(0.005, 0.05))}}
    return params, depth


@pytest.mark.parametrize("seed", [None, 0, 1, 2, 3])
def test_kalman_filters_match_python_control_lqe_and_dlqe(seed):
    params, depth = kalman_problem(seed)
    pol = LQG(params=params, target_depth=depth)
    d, kf = pol.design, pol.kalman
    eye = np.eye(6)
    qn, rn = np.diag(kf["qn"]), np.diag(kf["rn"])
    # The filter the LQG runs: dlqe on the discretised plant.
    l0, p0, _ = ct.dlqe(d["a_d"], eye, eye, qn, rn)
    assert_rel(kf["predictor_gain"], l0, what="dlqe gain")
    assert_rel(kf["covariance"], p0, what="dlqe covariance")
    assert_rel(d["a_d"] @ kf["filter_gain"], l0, what="L = A_d M")
    assert np.abs(np.linalg.eigvals(d["a_d"] - l0)).max() < 1
    # The continuous Kalman-Bucy filter of the same noise intensities (python-control's lqe).
    t = d["control_period"]
    qc = qn / t
    l, p = _core.lqe(d["a"], eye, eye, qc, rn)
    l1, p1, _ = ct.lqe(d["a"], eye, eye, qc, rn)
    assert_rel(l, l1, what="lqe gain")
    assert_rel(p, p1, what="lqe covariance")
    # And with a non-square G (noise on the ballast rates and on the heave and pitch
    # accelerations) and a partial measurement (pitch, depth and both ballasts).
    g = np.hstack([d["b"], eye[:, [0, 1]]])
    c = eye[[2, 3, 4, 5]]
    qg = np.diag([1e-4, 1e-4, 4e-6, 4e-8])
    rg = np.diag([1e-5, 4e-4, 1e-4, 1e-4])
    l, p = _core.lqe(d["a"], g, c, qg, rg)
    l1, p1, _ = ct.lqe(d["a"], g, c, qg, rg)
    assert_rel(l, l1, what="lqe, partial measurement")
    assert_rel(p, p1, what="lqe covariance, partial measurement")
    gd = np.hstack([d["b_d"], eye[:, [0, 1]]])
    l, p = _core.dlqe(d["a_d"], gd, c, qg * t, rg)
    l1, p1, _ = ct.dlqe(d["a_d"], gd, c, qg * t, rg)
    assert_rel(l, l1, what="dlqe, partial measurement")
    assert_rel(p, p1, what="dlqe covariance, partial measurement")


def test_ill_posed_riccati_equations_are_refused():
    # An undamped oscillator that neither Q sees nor B reaches has no stabilising solution.
    a = np.array([[0.0, 1.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 0.0, -1.0]])
    b = np.array([[0.0], [0.0], [1.0]])
    q = np.diag([0.0, 0.0, 1.0])
    with pytest.raises(vbs_gym.VBSGymError):
        _core.care(a, b, q, np.eye(1))
    with pytest.raises(vbs_gym.VBSGymError):
        _core.lqr(a, b, q, np.eye(1))


def test_measurement_noise_comes_from_the_sensor_model():
    kf = LQG().kalman
    p = vbs_gym.default_params()
    s = p["sensors"]
    depth = np.hypot(s["depth"]["noise"], s["depth"]["quantum"] / np.sqrt(12))
    want = [s["heave_velocity"]["noise"], s["pitch_rate"]["noise"], s["pitch"]["noise"], depth]
    want += [s["ballast"]["noise"]] * 2
    assert np.allclose(kf["measurement_noise"], want, rtol=1e-12)


def test_lqr_gain_is_the_applied_2x6_gain():
    pol = LQR()
    assert pol.gain.shape == (2, 6)
    assert np.array_equal(pol.gain, pol.gain_digital)
    cont = LQR(mode="continuous")
    assert np.array_equal(cont.gain, cont.gain_continuous)
    assert np.array_equal(cont.gain_continuous, pol.gain_continuous)
    # u = -K x on an un-scaled observation, clipped at the pump's maximum flow.
    params = pol.params
    o = params["observation"]
    x = np.array([0.01, 0.001, 0.01, -0.5, 0.1, -0.05])  # w, q, theta, z - target, m1, m2
    obs = np.zeros(14, dtype=np.float32)
    obs[0] = x[3] / o["depth_error_scale"]
    obs[1] = (60.0 + x[3]) / o["depth_scale"]
    obs[2] = x[0] / o["heave_velocity_scale"]
    obs[3] = x[2] / o["pitch_scale"]
    obs[4] = x[1] / o["pitch_rate_scale"]
    obs[5:7] = x[4:6] / params["vbs"]["tank_capacity"]
    xs = np.array(
        [
            obs[2] * o["heave_velocity_scale"],
            obs[4] * o["pitch_rate_scale"],
            obs[3] * o["pitch_scale"],
            obs[0] * o["depth_error_scale"],
            obs[5] * params["vbs"]["tank_capacity"],
            obs[6] * params["vbs"]["tank_capacity"],
        ],
        dtype=float,
    )
    want = np.clip(-(pol.gain @ xs) / params["vbs"]["max_flow"], -1, 1)
    assert np.allclose(pol(obs), want, atol=1e-6)


def test_policies_are_batched_and_reset_per_environment():
    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=4)
    for cls in (LQR, LQG, PID):
        pol = cls(envs)
        assert pol.num_envs == 4
        obs, _ = envs.reset(seed=1)
        a = pol(obs)
        assert a.shape == (4, 2) and a.dtype == np.float32 and np.all(np.abs(a) <= 1)
        for _ in range(30):
            obs, *_ = envs.step(pol(obs))
        pol.reset(np.array([True, False, False, False]))
        pol.reset([2])
        pol.reset()
        with pytest.raises(vbs_gym.ShapeError):
            pol.reset(np.ones(3, dtype=bool))
        with pytest.raises(vbs_gym.ShapeError):
            pol(np.zeros((4, 5), dtype=np.float32))
        # A single observation works too.
        assert pol(obs[0]).shape == (2,)
    envs.close()


def test_lqg_state_is_per_environment():
    # Two copies of the same environment stepped in one batch, one of them reset midway:
    # the untouched one must follow exactly the trajectory it has alone.
    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=2)
    pol = LQG(envs)
    obs, _ = envs.reset(seed=[5, 5])
    a_trace = []
    for k in range(400):
        if k == 300:
            pol.reset([0])
        a = pol(obs)
        a_trace.append(a.copy())
        obs, *_ = envs.step(a)
    env1 = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=1)
    pol1 = LQG(env1)
    obs1, _ = env1.reset(seed=5)
    for k in range(400):
        a1 = pol1(obs1)
        assert np.array_equal(a1[0], a_trace[k][1])
        obs1, *_ = env1.step(a1)
    # Env 0 was reset at step 300 (near the target, commands unsaturated): its commands
    # differ from there, as its prior restarted from the measurement.
    assert all(np.array_equal(a_trace[k][0], a_trace[k][1]) for k in range(300))
    assert any(not np.array_equal(a_trace[k][0], a_trace[k][1]) for k in range(300, 400))


def test_construction_from_kwargs_env_and_make():
    p = LQR(target_depth=30.0, sensor_noise=False, num_envs=3)
    assert p.num_envs == 3 and p.design["target_depth"] == 30.0
    env = gym.make("vbs_gym:VBSHover-v1", target_depth=40.0)
    q = LQG(env)
    assert q.num_envs == 1 and q.design["target_depth"] == 40.0
    assert make("pid", env).num_envs == 1
    with pytest.raises(vbs_gym.UnknownArgumentError):
        LQR(traget_depth=3.0)
    with pytest.raises(vbs_gym.OptionError):
        make("mpc")
    with pytest.raises(vbs_gym.OptionError):
        LQR(mode="analog")
    with pytest.raises(vbs_gym.UnknownArgumentError):
        PID(gains={"depth_kq": 1.0})
    assert PID(gains={"depth_kp": 0.3}).gains["depth_kp"] == 0.3
    with pytest.raises(vbs_gym.OptionError):
        LQR(gym.make("vbs_gym:VBSBuoy-v1"))
    env.close()


def dive(policy_cls, steps=1200, **kw):
    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=1, sensor_noise=False)
    pol = policy_cls(envs, **kw)
    obs, info = envs.reset(seed=0)
    depth = []
    for _ in range(steps):
        obs, _, term, trunc, info = envs.step(pol(obs))
        depth.append(float(info["depth"][0]))
        assert not term[0]
        if trunc[0]:
            break
    envs.close()
    return np.array(depth)


@pytest.mark.parametrize("cls", [LQR, LQG, PID])
def test_noise_free_dive_meets_the_acceptance(cls):
    z = dive(cls)
    assert z.max() - 60.0 < 3.0  # overshoot
    assert abs(z[-200:].mean() - 60.0) < 0.05  # steady-state error
    assert z.max() < 65.0  # the pump can still expel


def test_params_json_round_trip_is_used():
    # The policy designs on the env's parameters (here another cg_z changes A).
    a = LQR(params={"mass": {"cg_z": 0.02}}).design["a"]
    b = LQR().design["a"]
    assert not np.array_equal(a, b)
    assert json.loads(_core.resolve_params(json.dumps({"mass": {"cg_z": 0.02}}), "auv"))["mass"]["cg_z"] == 0.02


def test_reset_on_the_autoreset_step_restarts_the_policy_cleanly():
    # The docstring's loop: with next-step autoreset, resetting the policy on the step that
    # reset the env makes the second episode's commands those of a fresh policy and env.
    steps = 40
    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=1, max_episode_steps=steps)
    pol = LQG(envs)
    obs, _ = envs.reset(seed=3)
    restarted = np.zeros(1, dtype=bool)
    second = []
    for k in range(2 * steps + 1):
        a = pol(obs)
        if k > steps:
            second.append(a.copy())
        obs, _, term, trunc, _ = envs.step(a)
        pol.reset(restarted)
        restarted = term | trunc
    # The fresh run: the second episode continues env 0's stream (no new seed).
    fresh_env = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=1, max_episode_steps=steps)
    fresh = LQG(fresh_env)
    fobs, _ = fresh_env.reset(seed=3)
    for _ in range(steps):
        fobs, *_ = fresh_env.step(fresh(fobs))
    fobs, _ = fresh_env.reset()
    fresh.reset()
    for k in range(steps):
        a = fresh(fobs)
        assert np.array_equal(a, second[k]), k
        fobs, *_ = fresh_env.step(a)
