"""Reliability: non-finite physics is never returned silently (``on_non_finite``), Hypothesis
fuzzing of the API beyond actions (seeds, reset options and masks, keyword arguments), threads
(separate environments in parallel equal one after another; one environment shared between
threads is refused with ConcurrentUseError), and a smoke run of ``vbs-gym soak``."""

from __future__ import annotations

import copy
import json
import math
import threading
import time

import gymnasium as gym
import numpy as np
import pytest
from gymnasium.vector import AutoresetMode, SyncVectorEnv
from hypothesis import HealthCheck, given, settings
from hypothesis import strategies as st
from hypothesis.extra.numpy import array_shapes, arrays

import vbs_gym
from vbs_gym import (
    ConcurrentUseError,
    NonFinitePhysicsError,
    OptionError,
    UnknownArgumentError,
    VBSBuoyEnv,
    VBSBuoyVectorEnv,
    VBSGymError,
    VBSHoverEnv,
    VBSHoverVectorEnv,
    _config,
    _core,
)

from _helpers import assert_same

# A light, strip-theory vehicle with a 10 s RK4 step: far outside RK4's stable region under the
# quadratic drag (env-core/tests/properties.rs), so flooding at full flow blows the state up on
# the second step. Zero commands stay finite.
UNSTABLE = {
    "hydrodynamics": {"preset": "strip"},
    "hull": {"max_diameter": 0.05},
    "vbs": {"tank_capacity": 50.0, "max_flow": 50.0, "slew_time": 0.01, "valve_delay": 0.0},
    "timing": {"physics_step": 10.0, "control_period": 10.0},
    # No pitch limit to speak of: these tests are about the physics going non-finite.
    "episode": {"max_time": 1e5, "pitch_limit": 1e9},
}
FLOOD = np.ones(2, np.float32)
QUIET = np.zeros(2, np.float32)

SETTINGS = dict(deadline=None, suppress_health_check=[HealthCheck.too_slow, HealthCheck.filter_too_much])


def _finite_info(info) -> bool:
    return all(np.isfinite(np.asarray(info[k], dtype=np.float64)).all() for k in vbs_gym._common.INFO_KEYS)


# -- non-finite physics -------------------------------------------------------------------------


def test_batch_faults_flag_the_environment_that_blew_up():
    b = _core.BatchEnv(json.dumps(UNSTABLE), num_envs=2)
    b.reset()
    f = b.faults()
    assert f.dtype == np.bool_ and f.shape == (2,) and not f.any()
    assert b.faults() is not f  # a fresh array each call
    actions = np.array([[1.0, 1.0], [0.0, 0.0]])
    for _ in range(10):
        obs, reward, terminated, _, info = b.step(actions)
        assert np.isfinite(obs).all() and np.isfinite(reward).all() and _finite_info(info)
        if b.faults()[0]:
            break
    assert b.faults().tolist() == [True, False]
    assert terminated[0] and not terminated[1]
    assert np.isfinite(b.state(0)).all()
    b.reset(np.array([True, False]))
    assert not b.faults().any()


def test_single_env_terminates_with_the_flag():
    env = VBSHoverEnv(params=UNSTABLE)
    env.reset(seed=0)
    obs, reward, terminated, truncated, info = env.step(FLOOD)
    assert "non_finite" not in info  # only on the faulting step
    for _ in range(10):
        obs, reward, terminated, truncated, info = env.step(FLOOD)
        if "non_finite" in info:
            break
    assert info["non_finite"] is True
    assert terminated and not truncated
    assert np.isfinite(obs).all() and math.isfinite(reward) and _finite_info(info)
    assert np.isfinite(env.state).all()
    # A reset clears it and the env goes on.
    env.reset(seed=1)
    assert "non_finite" not in env.step(QUIET)[4]


@pytest.mark.parametrize("make", ["class", "gym.make"])
def test_single_env_raise(make):
    if make == "class":
        env = VBSHoverEnv(params=UNSTABLE, on_non_finite="raise")
    else:
        env = gym.make("vbs_gym:VBSHover-v1", params=UNSTABLE, on_non_finite="raise")
    env.reset(seed=0)
    with pytest.raises(NonFinitePhysicsError, match="non-finite") as e:
        for _ in range(10):
            env.step(FLOOD)
    assert isinstance(e.value, VBSGymError) and isinstance(e.value, RuntimeError)
    assert np.isfinite(env.unwrapped.state).all()
    obs, _ = env.reset(seed=0)
    assert np.isfinite(obs).all()
    env.step(QUIET)  # steps on after a reset


def test_the_exception_is_documented():
    assert NonFinitePhysicsError.__module__ == "vbs_gym"
    assert "non-finite" in NonFinitePhysicsError.__doc__
    assert issubclass(ConcurrentUseError, VBSGymError) and issubclass(ConcurrentUseError, RuntimeError)
    for cls in (VBSHoverEnv, VBSBuoyEnv, VBSHoverVectorEnv, VBSBuoyVectorEnv):
        assert "on_non_finite" in cls.__doc__ and "NonFinitePhysicsError" in cls.__doc__
        assert "ConcurrentUseError" in cls.__doc__


def test_on_non_finite_is_validated_and_the_keywords_match():
    for bad in ("ignore", "", 1, True, ["raise"]):
        with pytest.raises(OptionError, match="on_non_finite"):
            VBSHoverEnv(on_non_finite=bad)
        with pytest.raises(OptionError, match="on_non_finite"):
            VBSHoverVectorEnv(2, on_non_finite=bad)
    # The single and the vector env take the same keywords (one TypedDict each, the vector's
    # built from the single's): the vector adds exactly num_envs and its own three.
    vector_only = {"num_envs", "autoreset_mode", "threads", "copy"}
    for single, vector in ((VBSHoverEnv, VBSHoverVectorEnv), (VBSBuoyEnv, VBSBuoyVectorEnv)):
        assert set(single._KWARGS) == set(vector._KWARGS) - vector_only
        assert vector_only <= set(vector._KWARGS)
    assert set(VBSBuoyEnv._KWARGS) - set(VBSHoverEnv._KWARGS) == {"sea"}
    # Every keyword the envs accept is one resolve() knows (none is dropped on the way).
    for name in VBSBuoyEnv._KWARGS:
        with pytest.raises(Exception) as err:
            _config.resolve("test", "buoy", **{name: object()})
        assert not isinstance(err.value, UnknownArgumentError), name
    with pytest.raises(UnknownArgumentError, match="Did you mean 'sea'"):
        _config.resolve("test", "buoy", sae=True)


@pytest.mark.parametrize("mode", [AutoresetMode.NEXT_STEP, AutoresetMode.SAME_STEP, AutoresetMode.DISABLED])
def test_vector_env_flag_matches_sync_vector_env(mode):
    n = 3
    native = VBSHoverVectorEnv(n, params=UNSTABLE, autoreset_mode=mode)
    sync = SyncVectorEnv([lambda: VBSHoverEnv(params=UNSTABLE) for _ in range(n)], autoreset_mode=mode)
    actions = np.array([[1.0, 1.0], [0.0, 0.0], [1.0, 1.0]], np.float32)
    assert_same(native.reset(seed=4), sync.reset(seed=4))
    seen = 0
    for t in range(8):
        out_n, out_s = native.step(actions), sync.step(actions)
        assert_same(out_n, out_s, f"step {t}")
        obs, reward, terminated, truncated, info = out_n
        assert np.isfinite(obs).all() and np.isfinite(reward).all()
        where = info["final_info"] if mode == AutoresetMode.SAME_STEP and "final_info" in info else info
        if "non_finite" in where:
            flags = where["non_finite"]
            assert flags.dtype == np.bool_ and not flags[1]
            assert_same(where["_non_finite"], flags)
            assert terminated[flags].all()
            seen += 1
        if mode == AutoresetMode.DISABLED and (terminated | truncated).any():
            done = terminated | truncated
            assert_same(native.reset(options={"reset_mask": done}), sync.reset(options={"reset_mask": done}))
    assert seen >= 2  # blown up, reset, blown up again


def test_vector_env_raise_through_make_vec():
    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=2, params=UNSTABLE, on_non_finite="raise")
    envs.reset(seed=0)
    actions = np.array([[1.0, 1.0], [0.0, 0.0]], np.float32)
    with pytest.raises(NonFinitePhysicsError, match=r"environments \[0\]"):
        for _ in range(10):
            envs.step(actions)
    # The vector env is consistent: next step autoresets environment 0 and goes on.
    obs, reward, terminated, truncated, info = envs.step(actions)
    assert np.isfinite(obs).all() and reward[0] == 0.0


def test_sb3_adapter_flags_and_raises():
    pytest.importorskip("stable_baselines3")
    from vbs_gym.sb3 import VBSVecEnv

    venv = VBSVecEnv(2, params=UNSTABLE)
    venv.reset()
    actions = np.array([[1.0, 1.0], [0.0, 0.0]], np.float32)
    for _ in range(10):
        obs, reward, dones, infos = venv.step(actions)
        assert np.isfinite(obs).all() and np.isfinite(reward).all()
        if dones[0]:
            break
    assert infos[0]["non_finite"] is True and "non_finite" not in infos[1]
    assert np.isfinite(infos[0]["terminal_observation"]).all()
    venv = VBSVecEnv(2, params=UNSTABLE, on_non_finite="raise")
    venv.reset()
    with pytest.raises(NonFinitePhysicsError):
        for _ in range(10):
            venv.step(actions)


# -- Hypothesis: seeds, reset options and masks --------------------------------------------------

_HOVER = VBSHoverEnv()
_VEC = VBSHoverVectorEnv(3, autoreset_mode="disabled")

_numpy_ints = st.one_of(
    *[
        st.integers(np.iinfo(t).min, np.iinfo(t).max).map(t)
        for t in (np.int8, np.int16, np.int32, np.int64, np.uint8, np.uint32, np.uint64)
    ]
)
_seeds = st.one_of(
    st.none(),
    st.integers(-(2**70), 2**70),
    st.integers(2**64 - 4, 2**64 + 4),
    _numpy_ints,
    st.floats(),
    st.booleans(),
    st.text(max_size=3),
    st.lists(st.one_of(st.none(), st.integers(-5, 2**65)), max_size=5),
)


def _check_step(env, vector: bool) -> None:
    a = env.action_space.sample() if not vector else np.zeros(env.action_space.shape, np.float32)
    obs, reward, terminated, truncated, info = env.step(a)
    assert np.isfinite(obs).all() and np.isfinite(reward).all()
    assert env.observation_space.contains(obs)


@settings(max_examples=80, **SETTINGS)
@given(seed=_seeds)
def test_single_env_seeds(seed):
    env = _HOVER
    try:
        obs, info = env.reset(seed=seed)
    except VBSGymError:
        env.reset(seed=0)
        ok = False
    else:
        ok = True
        assert env.observation_space.contains(obs)
        # An accepted seed is the stream of int(seed).
        again, _ = VBSHoverEnv().reset(seed=int(seed)) if seed is not None else (obs, None)
        assert_same(obs, again)
    valid = (
        seed is None
        or (isinstance(seed, (int, np.integer)) and not isinstance(seed, (bool, np.bool_)) and 0 <= int(seed) < 2**64)
    )
    assert ok == valid
    _check_step(env, False)


@settings(max_examples=80, **SETTINGS)
@given(seed=st.one_of(_seeds, st.lists(_seeds, min_size=3, max_size=3)))
def test_vector_env_seeds(seed):
    v = _VEC
    try:
        obs, _ = v.reset(seed=seed)
    except VBSGymError:
        v.reset(seed=0)
    else:
        assert v.observation_space.contains(obs)
    _check_step(v, True)


_masks = st.one_of(
    arrays(st.sampled_from([np.bool_, np.int8, np.int64, np.float32, np.float64, object]), array_shapes(min_dims=0, max_dims=2, max_side=4)),
    arrays(np.bool_, 3),
    st.lists(st.booleans(), max_size=5),
    st.none(),
    st.integers(),
    st.text(max_size=3),
)
_options = st.one_of(
    st.none(),
    st.fixed_dictionaries({"reset_mask": _masks}),
    st.dictionaries(st.text(max_size=5), st.integers(), max_size=2),
    st.integers(),
    st.text(max_size=10),
    st.lists(st.integers(), max_size=2),
)


@settings(max_examples=120, **SETTINGS)
@given(options=_options)
def test_vector_env_reset_options(options):
    v = _VEC
    v.reset(seed=0)
    before = v._core.snapshot()
    try:
        obs, info = v.reset(options=options)
    except VBSGymError:
        assert v._core.snapshot() == before  # refused: nothing changed
    else:
        assert v.observation_space.contains(obs)
        mask = options.get("reset_mask") if isinstance(options, dict) else None
        if mask is not None:
            assert isinstance(mask, np.ndarray) and mask.dtype == np.bool_ and mask.shape == (3,) and mask.any()
            assert_same(info["_depth"], mask)
    _check_step(v, True)


@settings(max_examples=40, **SETTINGS)
@given(options=_options)
def test_single_env_reset_options(options):
    # None or {} reset as usual; anything else (not a dict, an unknown key) is refused,
    # changing nothing.
    _HOVER.reset(seed=5)
    before = _HOVER._core.snapshot()
    if options is None or options == {}:
        obs, _ = _HOVER.reset(seed=5, options=options)
        assert_same(obs, VBSHoverEnv().reset(seed=5)[0])
    else:
        with pytest.raises(VBSGymError):
            _HOVER.reset(seed=5, options=options)
        assert _HOVER._core.snapshot() == before


# -- Hypothesis: keyword arguments --------------------------------------------------------------


def _leaves(tree, prefix=()):
    for k, v in tree.items():
        if isinstance(v, dict):
            yield from _leaves(v, prefix + (k,))
        else:
            yield prefix + (k,), v


_DEFAULTS = {v: vbs_gym.default_params(v) for v in ("auv", "buoy")}
_LEAVES = {v: list(_leaves(t)) for v, t in _DEFAULTS.items()}
_junk = st.one_of(
    st.sampled_from([0, -1, 1e30, -1e30, math.nan, math.inf, -math.inf, "x", None, True, [], {}, [1.0]]),
    st.floats(),
    st.integers(-(2**70), 2**70),
)


@st.composite
def _params(draw, vehicle):
    """A partial parameter tree: some leaves changed (scaled, or junk), perhaps an unknown key."""
    out: dict = {}
    leaves = _LEAVES[vehicle]
    for i in draw(st.lists(st.integers(0, len(leaves) - 1), max_size=4, unique=True)):
        path, value = leaves[i]
        if isinstance(value, bool):
            new = draw(st.one_of(st.booleans(), _junk))
        elif isinstance(value, (int, float)) and draw(st.booleans()):
            new = value * draw(st.floats(0.25, 4.0)) if value else draw(st.floats(-1.0, 1.0))
            if isinstance(value, int):
                new = int(new)
        elif isinstance(value, list) and value and draw(st.booleans()):
            scale = draw(st.floats(0.5, 2.0))
            new = [x * scale for x in value]
        else:
            new = draw(_junk)
        node = out
        for k in path[:-1]:
            node = node.setdefault(k, {})
        node[path[-1]] = new
    if draw(st.integers(0, 9)) == 0:
        section = draw(st.sampled_from([None] + [k for k, v in _DEFAULTS[vehicle].items() if isinstance(v, dict)]))
        node = out if section is None else out.setdefault(section, {})
        if isinstance(node, dict):
            node[draw(st.sampled_from(["bogus", "Tank_capacity", "", "vbs "]))] = 1.0
    return out


_target = st.one_of(
    st.none(),
    st.floats(),
    st.floats(-10, 120).map(np.float32),
    st.tuples(st.floats(-10, 120), st.floats(-10, 120)),
    st.lists(st.floats(0, 100), max_size=3),
    st.text(max_size=2),
)
_kwargs = dict(
    target_depth=_target,
    sensor_noise=st.one_of(st.none(), st.booleans(), st.integers(0, 1)),
    obs_mode=st.one_of(st.none(), st.sampled_from(["sensors", "state"]), st.text(max_size=6)),
    reward_weights=st.one_of(
        st.none(),
        st.dictionaries(
            st.sampled_from(["depth", "energy", "pitch", "bogus"]), st.one_of(st.floats(), st.text(max_size=1)), max_size=3
        ),
        st.integers(),
    ),
    max_episode_steps=st.one_of(st.none(), st.integers(-3, 3000), st.booleans()),
    on_non_finite=st.one_of(st.none(), st.sampled_from(["terminate", "raise"]), st.text(max_size=4)),
)


def _run(env, steps: int = 3) -> None:
    """reset + a few random steps: valid results, or a documented exception."""
    obs, info = env.reset(seed=0)
    assert np.isfinite(obs).all() and env.observation_space.contains(obs)
    rng = np.random.default_rng(0)
    for _ in range(steps):
        a = rng.uniform(-1, 1, env.action_space.shape).astype(np.float32)
        try:
            obs, reward, terminated, truncated, info = env.step(a)
        except NonFinitePhysicsError:
            assert env.unwrapped.config.on_non_finite == "raise"
            return
        except vbs_gym.ResetNeeded:
            return
        assert np.isfinite(obs).all() and np.isfinite(reward).all() and _finite_info(info)
        assert env.observation_space.contains(obs)
        faulted = np.any(info.get("non_finite", False))
        assert not faulted or np.all(np.asarray(terminated)[np.asarray(info["non_finite"])])


@settings(max_examples=150, **SETTINGS)
@given(data=st.data(), vehicle=st.sampled_from(["auv", "buoy"]), kw=st.fixed_dictionaries({}, optional=_kwargs))
def test_random_keyword_arguments(data, vehicle, kw):
    kw = dict(kw)
    if data.draw(st.booleans()):
        kw["params"] = data.draw(_params(vehicle))
    if data.draw(st.integers(0, 9)) == 0:
        kw[data.draw(st.sampled_from(["param", "seed", "num_env", "obsmode"]))] = 1
    given_kw = copy.deepcopy(kw)
    single = VBSHoverEnv if vehicle == "auv" else VBSBuoyEnv
    vector = VBSHoverVectorEnv if vehicle == "auv" else VBSBuoyVectorEnv
    outcomes = []
    for make in (lambda: single(**kw), lambda: vector(2, **kw)):
        try:
            env = make()
        except VBSGymError as e:
            outcomes.append(type(e))
            continue
        outcomes.append(None)
        _run(env)
    # The same keyword arguments mean the same to both, and were not modified.
    assert outcomes[0] == outcomes[1], outcomes
    assert repr(kw) == repr(given_kw)


@settings(max_examples=40, **SETTINGS)
@given(
    autoreset_mode=st.one_of(st.sampled_from(["next_step", "SameStep", "DISABLED", AutoresetMode.SAME_STEP]), st.text(max_size=4), st.integers()),
    threads=st.one_of(st.integers(-1, 4), st.none(), st.floats(0, 3)),
    num_envs=st.one_of(st.integers(-1, 5), st.booleans(), st.floats(0, 3), st.integers(1, 3).map(np.int64)),
)
def test_random_vector_options(autoreset_mode, threads, num_envs):
    try:
        env = VBSHoverVectorEnv(num_envs, autoreset_mode=autoreset_mode, threads=threads)
    except VBSGymError:
        return
    except TypeError as e:  # PyO3's own argument conversion (threads: usize)
        pytest.fail(f"not a VBSGymError: {e!r}")
    _run(env)


# -- threads ------------------------------------------------------------------------------------


def _trajectory(env: _core.BatchEnv, actions: np.ndarray) -> list:
    out = []
    for a in actions:
        obs, reward, terminated, truncated, info = env.step(a)
        out.append((obs, reward, terminated, truncated, info))
    return out


def test_separate_envs_in_threads_equal_sequential():
    k, n, steps = 4, 256, 40
    rng = np.random.default_rng(3)
    actions = [rng.uniform(-1, 1, (steps, n, 2)) for _ in range(k)]
    params = json.dumps({"randomization": {"enabled": True}, "water": {"current": {"enabled": True}}})

    def make(i):
        b = _core.BatchEnv(params, num_envs=n, seed=100 * i)
        b.reset()
        return b

    sequential = [_trajectory(make(i), actions[i]) for i in range(k)]
    envs = [make(i) for i in range(k)]
    results: list = [None] * k
    errors: list = []
    start = threading.Barrier(k)

    def work(i):
        try:
            start.wait()
            results[i] = _trajectory(envs[i], actions[i])
        except BaseException as e:  # pragma: no cover - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(k)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    assert not errors, errors
    for i in range(k):
        assert_same(results[i], sequential[i], f"env {i}")


def test_separate_gym_envs_in_threads_equal_sequential():
    k, steps = 3, 60
    rng = np.random.default_rng(5)
    actions = rng.uniform(-1, 1, (k, steps, 2)).astype(np.float32)

    def run(i):
        env = VBSHoverEnv()
        out = [env.reset(seed=i)]
        out += [env.step(a) for a in actions[i]]
        return out

    sequential = [run(i) for i in range(k)]
    results: list = [None] * k

    def work(i):
        results[i] = run(i)

    threads = [threading.Thread(target=work, args=(i,)) for i in range(k)]
    for t in threads:
        t.start()
    for t in threads:
        t.join()
    for i in range(k):
        assert_same(results[i], sequential[i], f"env {i}")


def test_one_env_shared_between_threads_is_refused_cleanly():
    n = 4096
    b = _core.BatchEnv(num_envs=n, seed=0)
    b.reset()
    a = np.full((n, 2), 0.3)
    steps = {"worker": 0, "main": 0}
    refused = {"worker": 0, "main": 0}
    others: list = []
    stop = threading.Event()

    def worker():
        while not stop.is_set():
            try:
                b.step(a)
                steps["worker"] += 1
            except ConcurrentUseError:
                refused["worker"] += 1
            except BaseException as e:  # pragma: no cover - reported below
                others.append(e)
                return

    calls = [
        ("step", lambda: b.step(a)),
        ("reset", lambda: b.reset(np.zeros(n, np.bool_))),  # refused either way: all False
        ("state", lambda: b.state(0)),
        ("faults", b.faults),
        ("observations", b.observations),
        ("snapshot", b.snapshot),
        ("times", b.times),
        ("threads", lambda: b.threads),
    ]
    t = threading.Thread(target=worker)
    t.start()
    deadline = time.monotonic() + 10.0
    try:
        while time.monotonic() < deadline and (refused["main"] < 5 or steps["worker"] < 3):
            for name, call in calls:
                try:
                    call()
                    steps["main"] += name == "step"
                except ConcurrentUseError as e:
                    refused["main"] += 1
                    assert "another thread" in str(e)
                except OptionError:
                    assert name == "reset"
                except BaseException as e:  # pragma: no cover - reported below
                    others.append(e)
    finally:
        stop.set()
        t.join()
    assert not others, others
    assert refused["main"] > 0, (steps, refused)
    assert "BatchEnv" in repr(b)  # never refused
    # A refused call changed nothing: the batch equals a fresh one stepped as often.
    ref = _core.BatchEnv(num_envs=n, seed=0)
    ref.reset()
    for _ in range(steps["worker"] + steps["main"]):
        ref.step(a)
    assert_same(b.observations(), ref.observations())
    assert_same(b.state(n - 1), ref.state(n - 1))


def test_one_gym_env_shared_between_threads_is_refused_cleanly():
    env = VBSHoverVectorEnv(4096)
    env.reset(seed=0)
    a = np.zeros((4096, 2), np.float32)
    errors: list = []
    stop = threading.Event()

    def worker():
        while not stop.is_set():
            try:
                env.step(a)
            except BaseException as e:
                errors.append(e)

    t = threading.Thread(target=worker)
    t.start()
    deadline = time.monotonic() + 10.0
    try:
        while time.monotonic() < deadline and not errors:
            try:
                env.step(a)
            except BaseException as e:
                errors.append(e)
    finally:
        stop.set()
        t.join()
    assert errors and all(isinstance(e, ConcurrentUseError) for e in errors), errors[:3]


# -- soak ---------------------------------------------------------------------------------------


def test_soak_smoke(tmp_path, capsys):
    from vbs_gym import cli

    out = tmp_path / "soak.json"
    code = cli.main(["soak", "--steps", "3000", "--envs", "300", "--sets", "4", "--no-progress", "--json", str(out)])
    text = capsys.readouterr().out
    assert code == 0, text
    assert "soak: OK" in text and "RSS before" in text and "steps/s" in text
    result = json.loads(out.read_text())
    assert result["ok"] and result["steps"] >= 3000 and result["faults"] == 0 and result["non_finite"] == 0
    assert result["rss_before_kib"] > 0 and result["rss_after_kib"] > 0


def test_soak_detects_faults():
    from vbs_gym.tools import soak

    result = soak.SoakResult()
    obs = np.zeros((2, 14), np.float32)
    obs[1, 0] = np.nan
    info = {k: np.zeros(2) for k in vbs_gym._common.INFO_KEYS}
    soak._check(result, "g", obs, np.zeros(2), info, np.array([False, True]))
    assert result.non_finite == 1 and result.faults == 1 and not result.ok
