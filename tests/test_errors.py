"""Bad input raises the documented exception with a message that says what to fix, and the
environment steps on afterwards exactly as if the bad call had not happened."""

from __future__ import annotations

import gymnasium as gym
import numpy as np
import pytest

import vbs_gym
from vbs_gym import (
    ActionError,
    DTypeError,
    OptionError,
    ParameterError,
    ShapeError,
    UnknownArgumentError,
    VBSGymError,
    VBSHoverEnv,
    VBSHoverVectorEnv,
)

from _helpers import assert_same

GOOD = np.array([0.5, -0.25], np.float32)

BAD_ACTIONS = [
    (np.array([np.nan, 0.0], np.float32), ActionError, "finite"),
    (np.array([0.0, np.inf]), ActionError, "finite"),
    (np.array([-np.inf, 0.0]), ActionError, "finite"),
    (np.zeros(3, np.float32), ShapeError, r"shape \(2,\)"),
    (np.zeros((2, 2), np.float32), ShapeError, "shape"),
    (np.zeros(2, np.bool_), DTypeError, "float32 or float64"),
    (np.zeros((1, 2), np.float32), ShapeError, r"shape \(2,\)"),
    (np.zeros((1, 2), np.int64), ShapeError, r"shape \(2,\)"),
    ([[0.1, 0.2]], ShapeError, r"shape \(2,\)"),
    (np.zeros(2, object), DTypeError, "float32 or float64"),
    (np.zeros(2, np.complex128), DTypeError, "float32 or float64"),
    ([0.1], ShapeError, r"shape \(2,\)"),
    ([0.1, 0.2, 0.3], ShapeError, "shape"),
    ([0.1, "a"], DTypeError, "real numbers"),
    ([0.1, 1j], DTypeError, "real numbers"),
    ([[0.1], [0.2, 0.3]], ShapeError, "ragged|shape"),
    (0.5, ShapeError, "scalar"),
    ("up", DTypeError, "NumPy array or a list"),
    (None, DTypeError, "NumPy array or a list"),
]


def _pair(**kw):
    a, b = VBSHoverEnv(**kw), VBSHoverEnv(**kw)
    a.reset(seed=3)
    b.reset(seed=3)
    for _ in range(3):
        a.step(GOOD)
        b.step(GOOD)
    return a, b


@pytest.mark.parametrize("action,exc,message", BAD_ACTIONS, ids=[str(i) for i in range(len(BAD_ACTIONS))])
def test_bad_action_single(action, exc, message):
    env, ref = _pair()
    with pytest.raises(exc, match=message):
        env.step(action)
    assert issubclass(exc, VBSGymError)
    # state unchanged: both continue identically
    for _ in range(2):
        assert_same(env.step(GOOD), ref.step(GOOD))


def test_exception_tree():
    assert issubclass(ActionError, ValueError) and issubclass(ShapeError, ValueError)
    assert issubclass(ParameterError, ValueError) and issubclass(OptionError, ValueError)
    assert issubclass(DTypeError, TypeError) and issubclass(UnknownArgumentError, TypeError)
    for e in (ActionError, ShapeError, ParameterError, OptionError, DTypeError, UnknownArgumentError):
        assert issubclass(e, VBSGymError) and e.__module__ == "vbs_gym"


def test_list_actions_are_accepted():
    env, ref = _pair()
    assert_same(env.step([0.5, -0.25]), ref.step(GOOD))
    assert_same(env.step((0.5, -0.25)), ref.step(GOOD.astype(np.float64)))


def test_bad_action_vector():
    v, ref = VBSHoverVectorEnv(3), VBSHoverVectorEnv(3)
    v.reset(seed=1)
    ref.reset(seed=1)
    good = np.tile(GOOD, (3, 1))
    for bad, exc in [
        (np.array([[0, 0], [0, np.nan], [0, 0]], np.float32), ActionError),
        (np.zeros((2, 2), np.float32), ShapeError),
        (np.zeros(2, np.float32), ShapeError),
        (np.zeros((3, 2), np.bool_), DTypeError),
    ]:
        with pytest.raises(exc) as info:
            v.step(bad)
        if exc is ActionError:
            assert "environment 1 (pump 1)" in str(info.value)
        if exc is ShapeError:
            assert "(3, 2)" in str(info.value)
        assert_same(v.step(good), ref.step(good))


def test_bad_reset_mask():
    v, ref = VBSHoverVectorEnv(3, autoreset_mode="Disabled"), VBSHoverVectorEnv(3, autoreset_mode="Disabled")
    v.reset(seed=1)
    ref.reset(seed=1)
    good = np.tile(GOOD, (3, 1))
    cases = [
        (np.array([True, False]), ShapeError, r"shape \(3,\)"),
        (np.array([[True, False, True]]), ShapeError, r"shape \(3,\)"),
        (np.array([1, 0, 1]), DTypeError, "bool"),
        (np.array([1.0, 0.0, 1.0]), DTypeError, "bool"),
        ([True, False, True], DTypeError, "NumPy bool array"),
        (np.zeros(3, np.bool_), OptionError, "at least one"),
    ]
    for mask, exc, message in cases:
        with pytest.raises(exc, match=message):
            v.reset(options={"reset_mask": mask})
        assert_same(v.step(good), ref.step(good))
    # and the core binding directly
    with pytest.raises(OptionError, match="at least one"):
        v._core.reset(np.zeros(3, np.bool_))
    with pytest.raises(ShapeError, match="length 3"):
        v._core.reset([True])
    with pytest.raises(DTypeError, match="bools"):
        v._core.reset([1, 0, 1])
    assert_same(v.step(good), ref.step(good))


def test_bad_seeds():
    v = VBSHoverVectorEnv(2)
    with pytest.raises(ShapeError, match="num_envs=2"):
        v.reset(seed=[1, 2, 3])
    with pytest.raises(DTypeError, match="int or None"):
        v.reset(seed=[1, "x"])
    with pytest.raises(OptionError, match=r"\[0, 2\*\*64\)"):
        v._core.reset(None, [-1, 0])


@pytest.mark.parametrize(
    "params,message",
    [
        ({"hull": {"lenght": 3.0}}, "lenght"),
        ({"vbs": {"tank_capacity": -1.0}}, "vbs.tank_capacity"),
        ({"vbs": {"tank_capacity": "big"}}, "vbs.tank_capacity"),
        ({"timing": {"physics_step": 0.3}}, "timing.physics_step"),
        ({"colour": "red"}, "colour"),
        ({"vehicle": "buoy"}, "VBSBuoy-v1"),
        ({"episode": {"target_depth": 500.0}}, "episode.target_depth"),
    ],
)
def test_bad_parameters(params, message):
    with pytest.raises(ParameterError, match=message):
        VBSHoverEnv(params=params)
    with pytest.raises(ParameterError, match=message):
        VBSHoverVectorEnv(2, params=params)


def test_bad_keyword_values(tmp_path):
    cases = [
        (dict(target_depth=float("nan")), ParameterError, "finite"),
        (dict(target_depth=(10.0,)), ParameterError, "range"),
        (dict(target_depth=(30.0, 10.0)), ParameterError, "low <= high"),
        (dict(obs_mode="pixels"), ParameterError, "obs_mode"),
        (dict(sensor_noise="yes"), ParameterError, "sensor_noise"),
        (dict(reward_weights={"enrgy": 1.0}), ParameterError, "did you mean 'energy'"),
        (dict(render_mode="ascii"), OptionError, "render_mode"),
        (dict(max_episode_steps=0), OptionError, "max_episode_steps"),
        (dict(params=str(tmp_path / "missing.json")), ParameterError, "cannot read"),
        (dict(params=42), ParameterError, "dict"),
    ]
    for kw, exc, message in cases:
        with pytest.raises(exc, match=message):
            VBSHoverEnv(**kw)
    bad = tmp_path / "bad.json"
    bad.write_text("{not json")
    with pytest.raises(ParameterError, match="not valid JSON"):
        VBSHoverEnv(params=bad)
    with pytest.raises(OptionError, match="autoreset_mode"):
        VBSHoverVectorEnv(2, autoreset_mode="sometimes")
    with pytest.raises(OptionError, match="num_envs"):
        VBSHoverVectorEnv(0)
    with pytest.raises(OptionError, match="threads"):
        VBSHoverVectorEnv(2, threads=0)


def test_unknown_keyword():
    with pytest.raises(UnknownArgumentError, match="Did you mean 'target_depth'"):
        VBSHoverEnv(target_dept=30.0)
    with pytest.raises(TypeError, match="sensor_nois"):
        gym.make("VBSHover-v1", sensor_nois=False)
    with pytest.raises(UnknownArgumentError, match="num_envs"):
        VBSHoverVectorEnv(2, num_env=3)
    with pytest.raises(UnknownArgumentError, match="sea"):
        VBSHoverEnv(sea=True)  # only the buoy has a sea mode


def test_step_before_reset_and_disabled_autoreset():
    with pytest.raises(vbs_gym.ResetNeeded, match="reset"):
        VBSHoverEnv().step(GOOD)
    v = VBSHoverVectorEnv(2, autoreset_mode="Disabled", max_episode_steps=2)
    v.reset(seed=0)
    a = np.zeros((2, 2), np.float32)
    v.step(a)
    assert v.step(a)[3].all()
    with pytest.raises(vbs_gym.ResetNeeded, match="reset_mask"):
        v.step(a)
    v.reset(options={"reset_mask": np.array([True, True])})
    v.step(a)


def test_no_panic_reaches_python():
    # Whatever the input, the extension raises VBSGymError subclasses, never PanicException.
    b = vbs_gym._core.BatchEnv(None, num_envs=2)
    for bad in (np.full((2, 2), 1e308), np.full((2, 2), -1e308), np.full((2, 2), 5e-324)):
        out = b.step(bad)
        assert np.isfinite(out[0]).all()
    with pytest.raises(vbs_gym.SnapshotError):
        vbs_gym._core.BatchEnv.restore("{}")
    with pytest.raises(vbs_gym.SnapshotError):
        vbs_gym._core.BatchEnv.restore('{"core": "[1,2]", "obs": []}')
    with pytest.raises(OptionError):
        b.state(5)
    with pytest.raises(OptionError):
        b.set_state(0, [0.0, 0.0, 0.0, -1.0, 0.0, 0.0])
