"""Pickle and deepcopy continue bit-identically (state, parameters and random streams)."""

from __future__ import annotations

import copy
import pickle

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym import VBSBuoyEnv, VBSHoverEnv, VBSHoverVectorEnv

from _helpers import SHORT, action_sequence, assert_same


def _continue(a, b, actions):
    for act in actions:
        assert_same(a.step(act), b.step(act))


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
@pytest.mark.parametrize(
    "make",
    [
        lambda: VBSHoverEnv(target_depth=(10.0, 50.0)),
        lambda: VBSBuoyEnv(),
        lambda: gym.make("VBSHover-v1", params={"water": {"current": {"enabled": True}}}),
    ],
    ids=["hover", "buoy", "make-with-current"],
)
def test_single_env_roundtrip(make, how):
    env = make()
    tanks = env.action_space.shape[0]
    acts = action_sequence(12, 1, tanks, seed=4, bias=0.3)[:, 0]
    env.reset(seed=21)
    for a in acts[:5]:
        env.step(a)
    clone = pickle.loads(pickle.dumps(env)) if how == "pickle" else copy.deepcopy(env)
    _continue(env, clone, acts[5:])
    # the random streams round-trip too: a reset without a seed continues both alike
    assert_same(env.reset(), clone.reset())
    _continue(env, clone, acts[:3])


@pytest.mark.parametrize("how", ["pickle", "deepcopy"])
def test_vector_env_roundtrip(how):
    v = VBSHoverVectorEnv(4, threads=2, **SHORT)
    acts = action_sequence(40, 4, 2, seed=2, bias=[0.6, -0.6, 0.3, 0.8])
    v.reset(seed=8)
    for a in acts[:17]:
        v.step(a)
    clone = pickle.loads(pickle.dumps(v)) if how == "pickle" else copy.deepcopy(v)
    assert clone.threads == 2
    _continue(v, clone, acts[17:])  # crosses autoresets


def test_core_batch_env_roundtrip():
    b = vbs_gym._core.BatchEnv(None, num_envs=3, seed=1)
    b.reset()
    b.step(np.ones((3, 2)))
    for c in (pickle.loads(pickle.dumps(b)), copy.deepcopy(b), copy.copy(b), vbs_gym._core.BatchEnv.restore(b.snapshot())):
        assert_same(c.observations(), b.observations())
        assert c.params_json == b.params_json
    c = pickle.loads(pickle.dumps(b))
    assert_same(c.step(np.zeros((3, 2))), b.step(np.zeros((3, 2))))
