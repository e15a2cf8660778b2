"""Property test: arbitrary finite action arrays (extreme, subnormal, out-of-bounds) never
crash the env and observations stay finite and inside the observation space."""

from __future__ import annotations

import numpy as np
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import arrays

from vbs_gym import VBSBuoyEnv, VBSHoverEnv, VBSHoverVectorEnv

_HOVER = VBSHoverEnv()
_BUOY = VBSBuoyEnv()
_VEC = VBSHoverVectorEnv(3)


def _floats(width):
    return st.floats(allow_nan=False, allow_infinity=False, allow_subnormal=True, width=width)


def _actions(shape):
    return st.one_of(
        arrays(np.float32, shape, elements=_floats(32)),
        arrays(np.float64, shape, elements=_floats(64)),
        arrays(np.float64, shape, elements=st.sampled_from([0.0, -0.0, 1.0, -1.0, 1 + 1e-16, 5e-324, -5e-324, 1e308, -1e308])),
    )


@settings(max_examples=60, deadline=None, suppress_health_check=[HealthCheck.too_slow])
@given(seed=st.integers(0, 2**32), steps=st.lists(_actions((2,)), min_size=1, max_size=8))
def test_hover_random_actions(seed, steps):
    env = _HOVER
    obs, _ = env.reset(seed=seed)
    assert env.observation_space.contains(obs)
    for a in steps:
        obs, r, term, trunc, info = env.step(a)
        assert obs.dtype == np.float32 and np.isfinite(obs).all()
        assert env.observation_space.contains(obs)
        assert np.isfinite(r) and all(np.isfinite(info["ballast"]))
        assert abs(info["pump_flow"]).max() <= env.params["vbs"]["max_flow"] + 1e-12


@settings(max_examples=40, deadline=None)
@given(seed=st.integers(0, 2**32), steps=st.lists(_actions((1,)), min_size=1, max_size=8))
def test_buoy_random_actions(seed, steps):
    env = _BUOY
    obs, _ = env.reset(seed=seed)
    for a in steps:
        obs, r, term, trunc, info = env.step(a)
        assert env.observation_space.contains(obs) and np.isfinite(r)


@settings(max_examples=30, deadline=None)
@given(steps=st.lists(_actions((3, 2)), min_size=1, max_size=6))
def test_vector_random_actions(steps):
    v = _VEC
    v.reset(seed=0)
    for a in steps:
        obs = v.step(a)[0]
        assert v.observation_space.contains(obs)
