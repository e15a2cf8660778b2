"""Policy specs of the evaluation, each made into a batched policy for a vector env.

A spec is ``"lqr"``, ``"lqg"`` or ``"pid"`` (the baselines), ``"lqr_tuned"`` / ``"lqg_tuned"``
(the frozen picks of the front, :data:`TUNED`), ``"mpc"`` (the energy-aware MPC,
:mod:`vbs_gym.mpc`), a point of the front's sweep (``"lqr_r30"``, ``"lqg_r1000"``: R = PAPER_R
x scale, Q as eq. 38; ``"pid_db0.02"``: the PID with a 0.02 kg ballast dead band), a
Stable-Baselines3 ``.zip``
(``"model.zip@stats.pkl"`` with VecNormalize statistics), a torch module file (``.pt``/``.pth``),
an importable ``"module:function"``, or a Python callable; :func:`policy_factory` turns it into
a display name and a factory that makes the policy for a vector env.

A trained policy may need environments other than the scenario's defaults: one trained with
``action_mode="heave_trim"`` commands set-points, not pump flows. Its factory then carries
``env_kwargs`` (read from the SB3 zip's ``vbs_env_kwargs`` or the torch module's attribute of
that name, which the trainers save; with the observation and action sections of the training's
``params`` where it set them), and the evaluation builds that policy's environments with them.
A model trained on a shorter observation (the nine entries before the learning entries were
appended) reads the first entries of the row, which are the same quantities.
"""

from __future__ import annotations

import importlib
import json
import os
import re
import warnings
from collections.abc import Callable
from typing import Any

import numpy as np

from .. import _config
from .._core import OptionError
from .batch_policy import BatchPolicy

__all__ = ["BASELINES", "NAMED", "TUNED", "BatchPolicy", "policy_factory", "baseline_kwargs", "policy_kwargs_over"]

BASELINES = ("lqr", "lqg", "pid")

#: The tuned baselines, frozen: the point of the front with the best mean return on the nominal
#: scenario (docs/baselines.md, "The tuned picks", gives the command and the figures). R is
#: PAPER_R x ``r_scale``, Q as eq. 38. Not recomputed per scenario.
TUNED = {
    "lqr_tuned": ("lqr", {"r_scale": 1000.0}),
    "lqg_tuned": ("lqg", {"r_scale": _config.TUNED_LQG_R_SCALE}),
}

#: Every policy name the evaluation knows besides files and module functions.
NAMED = BASELINES + tuple(TUNED) + ("mpc",)

_NUMBER = r"([0-9]+(?:\.[0-9]*)?(?:e[+-]?[0-9]+)?)"
_SWEEP = re.compile(rf"^(lqr|lqg)_r{_NUMBER}$|^pid_db{_NUMBER}$|^pid_g{_NUMBER}$")
_MPC_SWEEP = re.compile(rf"^mpc_e{_NUMBER}$")


#: The environment keywords a trained policy depends on (what its action means): a policy file
#: names them (an SB3 zip's ``vbs_env_kwargs``, a torch module's attribute) so that the
#: evaluation builds the environments it was trained on.
POLICY_ENV_KEYS = ("action_mode", "setpoint_exponent", "preference", "obs_estimate", "obs_history", "params")

#: The parameter sections a trained policy depends on, carried under ``params``: what its
#: observation entries (their scales) and its action (the ballast loop's gain and dead band, the
#: set-point map) mean. The evaluation lays them over each scenario's parameters; the plant,
#: the water and the reward stay the scenario's.
POLICY_PARAM_SECTIONS = ("observation", "action")


def baseline_kwargs(spec: str) -> tuple[str, dict[str, Any]] | None:
    """(kind, baseline keyword arguments) of a baseline spec (``"lqr"``, ``"lqr_tuned"``,
    ``"lqg_r30"``, ``"pid_db0.02"``), or None when ``spec`` names none."""
    from ..baselines import PAPER_R

    s = spec.lower()
    if s in BASELINES:
        return s, {}
    if s in TUNED:
        kind, o = TUNED[s]
        return kind, {"r": [x * o["r_scale"] for x in PAPER_R]}
    m = _SWEEP.match(s)
    if m is None:
        return None
    if m.group(1):
        scale = float(m.group(2))
        if not scale > 0:
            raise OptionError(f"{spec!r}: the R scale must be positive")
        return m.group(1), {"r": [x * scale for x in PAPER_R]}
    if m.group(3) is not None:
        return "pid", {"gains": {"ballast_deadband": float(m.group(3))}}
    from ..baselines import PID

    scale = float(m.group(4))
    if not scale > 0:
        raise OptionError(f"{spec!r}: the PID gain scale must be positive")
    defaults = PID(num_envs=1).gains
    return "pid", {"gains": {k: defaults[k] * scale for k in ("depth_kp", "depth_ki", "depth_kd")}}


def _baseline_factory(kind: str, kwargs: dict[str, Any] | None = None, name: str | None = None) -> Callable[[Any], BatchPolicy]:
    def make(envs: Any) -> BatchPolicy:
        from ..baselines import make as make_baseline

        pol = make_baseline(kind, envs, **(kwargs or {}))
        return BatchPolicy(name or kind, pol, pol.reset)

    return make


def _with_env_kwargs(make: Callable[[Any], BatchPolicy], env_kwargs: Any) -> Callable[[Any], BatchPolicy]:
    """Attach the environment keywords a policy needs (validated as a dict of known keys)."""
    kw = dict(env_kwargs or {})
    unknown = set(kw) - set(POLICY_ENV_KEYS)
    if unknown:
        raise OptionError(f"a policy file names unknown environment keywords {sorted(unknown)}")
    params = kw.get("params", {})
    if not isinstance(params, dict) or set(params) - set(POLICY_PARAM_SECTIONS):
        raise OptionError(
            f"a policy file's params may hold only the sections {list(POLICY_PARAM_SECTIONS)}, got "
            f"{sorted(params) if isinstance(params, dict) else type(params).__name__}"
        )
    make.env_kwargs = kw  # type: ignore[attr-defined]
    return make


def policy_kwargs_over(kwargs: dict[str, Any], policy_kwargs: dict[str, Any]) -> dict[str, Any]:
    """A scenario's environment keywords with a policy's (:data:`POLICY_ENV_KEYS`) laid over
    them; the policy's ``params`` sections are merged into the scenario's parameters, not put
    in their place."""
    from .._config import load_params, merge_params

    out = {**kwargs, **{k: v for k, v in policy_kwargs.items() if k != "params"}}
    if policy_kwargs.get("params"):
        out["params"] = merge_params(load_params(kwargs.get("params")), policy_kwargs["params"])
    return out


def _prefix(obs: np.ndarray, n: int) -> np.ndarray:
    """The first ``n`` entries of each row (a model trained on the shorter observation)."""
    if obs.shape[1] < n:
        raise OptionError(f"the policy expects {n} observation entries, the environment gives {obs.shape[1]}")
    return obs[:, :n]


def _zip_data(path: str) -> dict[str, Any]:
    """The JSON ``data`` of an SB3 zip (empty when it has none)."""
    import zipfile

    try:
        with zipfile.ZipFile(path) as z:
            data = json.loads(z.read("data").decode())
    except (KeyError, ValueError, zipfile.BadZipFile) as e:
        raise OptionError(f"{path!r} is not a Stable-Baselines3 model file (a zip with its 'data'): {e}") from None
    except OSError as e:
        raise OptionError(f"cannot read the policy file {path!r}: {e.strerror or e}") from None
    return data if isinstance(data, dict) else {}


def sb3_env_kwargs(path: str) -> dict[str, Any] | None:
    """The environment keywords an SB3 model file records: the trainer's ``vbs_env_kwargs``, or
    else those its observation space carries (any model trained on a vbs_gym env, saved with a
    plain ``model.save``); None when it records none (a model from before, or from another
    environment)."""
    data = _zip_data(path)
    if isinstance(data.get("vbs_env_kwargs"), dict):
        return dict(data["vbs_env_kwargs"])
    space = data.get("observation_space")
    if isinstance(space, dict) and ":serialized:" in space:
        import base64

        import cloudpickle

        try:
            obj = cloudpickle.loads(base64.b64decode(space[":serialized:"].encode()))
        except Exception:  # noqa: BLE001 - an unreadable space records nothing
            return None
        kw = getattr(obj, "vbs_env_kwargs", None)
        if isinstance(kw, dict):
            return dict(kw)
    return None


def find_vecnormalize(path: str) -> str | None:
    """The VecNormalize statistics beside a policy file, by the names the trainer, the shipped
    policies and rl-zoo3 use: ``<stem>_vecnormalize.pkl``, ``vecnormalize.pkl`` in the same
    folder (a ``vbs-gym train`` run's ``model.zip``), or ``<stem>/vecnormalize.pkl`` (rl-zoo3's
    ``VBSHover-v1.zip`` beside its ``VBSHover-v1/`` folder). None when there is none."""
    stem, _ = os.path.splitext(path)
    candidates = (
        stem + "_vecnormalize.pkl",
        os.path.join(os.path.dirname(path) or ".", "vecnormalize.pkl"),
        os.path.join(stem, "vecnormalize.pkl"),
    )
    for candidate in candidates:
        if os.path.isfile(candidate):
            return candidate
    return None


def load_vecnormalize_stats(path: str) -> Any:
    """A pickled ``VecNormalize`` (``VecNormalize.save``), checked; OptionError otherwise."""
    import pickle

    try:
        with open(path, "rb") as f:
            stats = pickle.load(f)
    except FileNotFoundError:
        raise OptionError(f"no such VecNormalize statistics file: {path!r}") from None
    except OSError as e:
        raise OptionError(f"cannot read the VecNormalize statistics {path!r}: {e.strerror or e}") from None
    except Exception as e:  # noqa: BLE001 - any unpickling failure is a bad file
        raise OptionError(
            f"{path!r} is not a VecNormalize statistics file (VecNormalize.save writes one): {type(e).__name__}: {e}"
        ) from None
    if not hasattr(stats, "obs_rms"):
        raise OptionError(f"{path!r} holds a {type(stats).__name__}, not VecNormalize statistics (VecNormalize.save)")
    return stats


def load_sb3_model(path: str) -> Any:
    """An SB3 model file, with the algorithm its policy class names (PPO, SAC, TD3, A2C, DDPG;
    sb3-contrib's and SBX's when installed), on the CPU; OptionError when none loads it."""
    import stable_baselines3 as sb3

    data = _zip_data(path)
    hint = json.dumps(data.get("policy_class", ""))
    algos = [sb3.PPO, sb3.SAC, sb3.TD3, sb3.A2C, sb3.DDPG]
    if "sbx." in hint:
        # A model of SBX (SB3's JAX port; vbs-gym train --backend sbx): its own classes.
        try:
            import sbx
        except ImportError as e:
            raise OptionError(f"{path!r} is an SBX model: its evaluation needs sbx-rl: pip install 'vbs-gym[sbx]'") from e
        algos = [sbx.PPO, sbx.SAC, sbx.CrossQ, sbx.TQC, sbx.TD3, sbx.DDPG]
    if hint:
        # The policy class path names the algorithm's module (e.g. sac.policies).
        algos.sort(key=lambda c: c.__name__.lower() not in hint.lower())
    errors = []
    for algo in algos:
        try:
            with warnings.catch_warnings():
                # SB3 2.x warns on loading any model trained with n-step returns (its saved
                # replay_buffer_class and n_steps meet again in the constructor); the buffer
                # is not used for acting.
                warnings.filterwarnings("ignore", message=r"`n_steps=\d+` is ignored because a custom")
                return algo.load(path, device="cpu")
        except Exception as e:  # noqa: BLE001 - try the next algorithm
            errors.append(f"{algo.__name__}: {type(e).__name__}: {e}")
    raise OptionError(f"cannot load {path!r} as a Stable-Baselines3 model ({'; '.join(errors)})")


#: What an evaluation assumes of a policy file that records no environment keywords.
ASSUMED = "the scenario's own environments (action_mode='flow', the sensors' observation, no estimate or preference)"


def _warn_unrecorded(path: str) -> None:
    warnings.warn(
        f"{path}: the policy file records no environment keywords (a model trained before vbs-gym recorded them, "
        f"or on another environment); evaluating it in {ASSUMED}. If it was trained otherwise, its results "
        "are wrong: retrain, or build the environment yourself",
        UserWarning,
        stacklevel=3,
    )


def _sb3_factory(path: str, vecnormalize: str | None) -> Callable[[Any], BatchPolicy]:
    env_kwargs = sb3_env_kwargs(path)
    if env_kwargs is None:
        _warn_unrecorded(path)
    stats_path = vecnormalize or find_vecnormalize(path)
    stats = load_vecnormalize_stats(stats_path) if stats_path else None
    if stats is None and _zip_data(path).get("vbs_vecnormalize"):
        raise OptionError(
            f"{path!r} was trained on normalised observations and no VecNormalize statistics were found beside it: "
            f"pass them as {path}@STATS.pkl"
        )

    def make(envs: Any) -> BatchPolicy:
        model = load_sb3_model(path)
        rms = getattr(stats, "obs_rms", None) if stats is not None and getattr(stats, "norm_obs", True) else None
        n_obs = int(np.prod(model.observation_space.shape))

        def act(obs: np.ndarray) -> np.ndarray:
            x = _prefix(obs, n_obs).astype(np.float32)
            if rms is not None:
                x = np.clip(
                    (x - rms.mean) / np.sqrt(rms.var + getattr(stats, "epsilon", 1e-8)),
                    -getattr(stats, "clip_obs", 10.0),
                    getattr(stats, "clip_obs", 10.0),
                ).astype(np.float32)
            a, _ = model.predict(x, deterministic=True)
            return np.clip(a, -1.0, 1.0)

        return BatchPolicy(os.path.basename(path), act)

    return _with_env_kwargs(make, env_kwargs)


def _load_torch(path: str) -> Any:
    """A torch module file, or OptionError saying why it is not one."""
    try:
        return _load_torch_module(path)
    except OptionError:
        raise
    except ImportError as e:
        raise OptionError(f"a torch policy file ({path}) needs torch: pip install 'vbs-gym[torchrl]' ({e})") from e
    except Exception as e:  # noqa: BLE001 - any failure to unpickle is a bad policy file
        raise OptionError(
            f"{path!r} is not a torch policy module (torch.save of a module, or a TorchScript archive): "
            f"{type(e).__name__}: {e}"
        ) from None


def _load_torch_module(path: str) -> Any:
    import warnings
    import zipfile

    import torch

    # A TorchScript archive (torch.jit.save; the RLlib export) holds a "constants.pkl";
    # anything else is a pickled module (torch.save; the torchrl trainer's policy.pt).
    scripted = zipfile.is_zipfile(path) and any(n.endswith("/constants.pkl") for n in zipfile.ZipFile(path).namelist())
    if scripted:
        with warnings.catch_warnings():
            warnings.simplefilter("ignore", FutureWarning)
            module = torch.jit.load(path, map_location="cpu")
    else:
        module = torch.load(path, map_location="cpu", weights_only=False)
    if hasattr(module, "eval"):
        module.eval()
    return module


def _torch_factory(path: str) -> Callable[[Any], BatchPolicy]:
    first = _load_torch(path)
    if not callable(first):
        raise OptionError(f"{path!r} holds a {type(first).__name__}, not a torch module that maps observations to actions")
    env_kwargs = getattr(first, "vbs_env_kwargs", None)
    if env_kwargs is None:
        _warn_unrecorded(path)

    def make(envs: Any) -> BatchPolicy:
        import torch

        module = _load_torch(path)
        in_keys = getattr(module, "in_keys", None)

        def act(obs: np.ndarray) -> np.ndarray:
            x = torch.as_tensor(obs, dtype=torch.float32)
            with torch.no_grad():
                if in_keys:  # a TensorDictModule (torchrl)
                    from tensordict import TensorDict

                    td = TensorDict({in_keys[0]: x}, batch_size=[x.shape[0]])
                    out = module(td)
                    y = out.get("action")
                else:
                    y = module(x)
                    if isinstance(y, (tuple, list)):
                        y = y[0]
            return np.clip(y.detach().cpu().numpy(), -1.0, 1.0)

        return BatchPolicy(os.path.basename(path), act)

    return _with_env_kwargs(make, env_kwargs)


def _check_signature(fn: Any, name: str) -> None:
    """OptionError when ``fn`` cannot take the one argument a policy gets (the observations, or
    for a class the vector env)."""
    import inspect

    try:
        sig = inspect.signature(fn)
    except (TypeError, ValueError):
        return  # no signature to read (some builtins): the first call tells
    try:
        sig.bind(None)
    except TypeError:
        what = "a class taking the vector env" if isinstance(fn, type) else "a function of the observations"
        raise OptionError(
            f"the policy {name!r} takes {sig}, but a policy is {what} (one argument), or an object with act(obs)"
        ) from None


def _callable_factory(fn: Any, name: str) -> Callable[[Any], BatchPolicy]:
    if not callable(fn):
        raise OptionError(f"the policy {name!r} is a {type(fn).__name__}, not a function, class or policy object")
    if isinstance(fn, type) or not hasattr(fn, "act"):
        _check_signature(fn, name)

    def make(envs: Any) -> BatchPolicy:
        obj = fn
        # A class or factory taking the env gives a policy object; a plain function acts.
        if isinstance(fn, type):
            obj = fn(envs)
        reset = getattr(obj, "reset", None)
        act = obj.act if hasattr(obj, "act") and not callable(obj) else obj
        return BatchPolicy(name, act, (lambda m: reset(m)) if callable(reset) else None)

    return make


def policy_factory(spec: Any, vecnormalize: str | None = None) -> tuple[str, Callable[[Any], BatchPolicy]]:
    """(display name, factory) of a policy spec (see the module docstring)."""
    if callable(spec) and not isinstance(spec, str):
        return getattr(spec, "__name__", type(spec).__name__), _callable_factory(spec, "callable")
    if not isinstance(spec, str):
        raise OptionError(f"a policy is a name, a path, 'module:function' or a callable, got {type(spec).__name__}")
    if spec.lower() == "mpc":
        from ..mpc import mpc_factory

        return "mpc", mpc_factory()
    m = _MPC_SWEEP.match(spec.lower())
    if m is not None:
        from ..mpc import mpc_factory

        return spec.lower(), mpc_factory(energy_weight=float(m.group(1)))
    named = baseline_kwargs(spec)
    if named is not None:
        return spec.lower(), _baseline_factory(named[0], named[1], spec.lower())
    path, _, stats = spec.partition("@")
    if path.endswith(".zip"):
        if not os.path.isfile(path):
            raise OptionError(f"no such SB3 model file: {path!r}")
        if stats and not os.path.isfile(stats):
            raise OptionError(f"no such VecNormalize statistics file: {stats!r} (in {spec!r})")
        return os.path.basename(path), _sb3_factory(path, stats or vecnormalize)
    if path.endswith((".pt", ".pth")):
        if not os.path.isfile(path):
            raise OptionError(f"no such torch module file: {path!r}")
        return os.path.basename(path), _torch_factory(path)
    if ":" in spec:
        mod, _, attr = spec.partition(":")
        try:
            fn = getattr(importlib.import_module(mod), attr)
        except (ImportError, AttributeError) as e:
            raise OptionError(f"cannot import the policy {spec!r}: {e}") from e
        return spec, _callable_factory(fn, spec)
    raise OptionError(
        f"unknown policy {spec!r}: use {', '.join(NAMED)}, a sweep point (lqr_r30, lqg_r1000, pid_db0.02, "
        "pid_g1.4, mpc_e2), "
        "an SB3 .zip, a torch .pt file or 'module:function'"
    )
