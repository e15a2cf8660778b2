"""Classical baselines for VBSHover: the paper's LQR, an LQG and a PID cascade.

Each policy is built from the same keyword arguments as the environment (``params``,
``target_depth``, ``sensor_noise``, ``obs_mode``, ...) or from an environment, runs in the Rust
core (batched over environments, no allocation per step) and is callable on a batch of
observations::

    import gymnasium as gym
    from vbs_gym.baselines import LQR

    envs = gym.make_vec("vbs_gym:VBSHover-v1", num_envs=16, sensor_noise=False)
    policy = LQR(envs)                      # or LQR(num_envs=16, sensor_noise=False)
    obs, info = envs.reset(seed=0)
    restarted = np.zeros(16, dtype=bool)
    for _ in range(3000):
        obs, reward, terminated, truncated, info = envs.step(policy(obs))
        # Gymnasium's default (next-step) autoreset: the step after an episode ends resets
        # that env and returns its first observation; forget its state before acting on it.
        policy.reset(restarted)
        restarted = terminated | truncated

(With SB3's same-step reset, ``policy.predict(obs, episode_start=dones)`` does the same.)

- :class:`LQR`: eq. 38 of the paper, ``Q = diag(2, 3, 1, 1, 0.9, 0.9) 1e3``, ``R = diag(60,
  60)``, on the linearisation about neutral hover at the target depth, state
  ``[w, q, theta, z, m1, m2]``. ``gain`` is the 2x6 gain it applies: by default the digital LQR
  ``K_d = dlqr(A_d, B_d, Q T, R T)`` at the control period T (docs/model.md section 10);
  ``mode="continuous"`` applies the paper's continuous gain ``K = lqr(A, B, Q, R)`` instead
  (``gain_continuous``). The command ``u = -K (x - x_eq)`` (kg/s) becomes the pump command
  ``u / max_flow`` clipped to [-1, 1]; the state is un-scaled from the observation, the depth
  error taken from it, so per-episode targets work.
- :class:`LQG`: a steady-state Kalman filter at the control period on the sensor model
  (measurement noise from ``params.sensors``, process noise :data:`DEFAULT_PROCESS_NOISE`),
  feeding the same LQR gain.
- :class:`PID`: a cascade, depth -> ballast sum and pitch -> ballast difference, with
  conditional-integration anti-windup, then a proportional ballast loop per tank.
"""

from __future__ import annotations

from collections.abc import Mapping
from typing import Any

import numpy as np

from . import _config, _core
from ._core import OptionError, ShapeError

#: The paper's weights (eq. 38), state order [w, q, theta, z, m1, m2] and the two inputs.
PAPER_Q = tuple(_core.PAPER_Q)
PAPER_R = tuple(_core.PAPER_R)
#: Default process noise of the LQG (sigma per square-root second, state order).
DEFAULT_PROCESS_NOISE = tuple(_core.DEFAULT_PROCESS_NOISE)

_ENV_KWARGS = ("params", "target_depth", "sensor_noise", "obs_mode", "action_mode", "reward_weights", "max_episode_steps")

__all__ = ["LQR", "LQG", "PID", "make", "PAPER_Q", "PAPER_R", "DEFAULT_PROCESS_NOISE", "lqr_design"]


def _config_of(env: Any) -> tuple[_config.EnvConfig, int]:
    """(config, num_envs) of a VBSHover env, vector env, or a wrapper or SyncVectorEnv of them."""
    seen = env
    for _ in range(16):
        config = getattr(seen, "config", None)
        if isinstance(config, _config.EnvConfig):
            n = getattr(seen, "num_envs", None)
            return config, int(n if n is not None else getattr(env, "num_envs", 1) or 1)
        if hasattr(seen, "envs") and seen.envs:  # SyncVectorEnv / AsyncVectorEnv-like
            inner, _ = _config_of(seen.envs[0])
            return inner, len(seen.envs)
        nxt = getattr(seen, "unwrapped", None)
        if nxt is None or nxt is seen:
            nxt = getattr(seen, "env", None)
        if nxt is None or nxt is seen:
            break
        seen = nxt
    raise OptionError(f"cannot find the vbs_gym configuration of {type(env).__name__}: pass a VBSHover environment")


def _vec(name: str, v: Any, n: int) -> list[float] | None:
    if v is None:
        return None
    a = np.asarray(v, dtype=float).reshape(-1)
    if a.size != n:
        raise ShapeError(f"{name} must have {n} values, got {a.size}")
    return [float(x) for x in a]


def lqr_design(
    params: Any = None,
    target_depth: float | None = None,
    *,
    q: Any = None,
    r: Any = None,
    control_period: float | None = None,
) -> dict[str, Any]:
    """The LQR design as a dict of NumPy arrays: ``a``, ``b`` (the linearisation),
    ``equilibrium``, ``gain_continuous`` and ``riccati_continuous`` (lqr), ``a_d``, ``b_d``
    (zero-order hold), ``gain_digital`` and ``riccati_digital`` (dlqr with Q T, R T),
    ``closed_loop_poles`` and the Riccati residuals. ``params`` is a (partial) parameter dict
    or a JSON file path; ``target_depth`` defaults to the parameters' target."""
    import json

    config = _config.resolve("lqr_design", "auv", params=params)
    return _core.lqr_design(
        json.dumps(config.params),
        None if target_depth is None else float(target_depth),
        _vec("q", q, 6),
        _vec("r", r, 2),
        None if control_period is None else float(control_period),
    )


class _Baseline:
    """Common machinery: configuration, the native policy, batching and resets."""

    kind = ""
    _name = ""

    def __init__(self, env: Any = None, *, num_envs: int | None = None, **kwargs: Any) -> None:
        env_kwargs = {k: kwargs.pop(k) for k in list(kwargs) if k in _ENV_KWARGS}
        self._options = self._take_options(kwargs)
        if kwargs:
            _config.check_unknown(self._name, kwargs, sorted(_ENV_KWARGS + self._option_names() + ("num_envs",)))
        if env is not None:
            if env_kwargs:
                raise OptionError(f"{self._name}: pass either an environment or its keyword arguments, not both")
            self.config, n_env = _config_of(env)
            n = n_env if num_envs is None else num_envs
        else:
            self.config = _config.resolve(self._name, "auv", **env_kwargs)
            n = 1 if num_envs is None else num_envs
        if self.config.vehicle != "auv":
            raise OptionError(f"{self._name} controls the AUV (VBSHover), not the {self.config.vehicle!r}")
        mode = self.config.params.get("action", {}).get("mode", "flow")
        if mode != "flow":
            raise OptionError(
                f"{self._name} commands the pump flows: it needs action_mode='flow', got {mode!r} "
                "(the set-point modes are for agents; the classical controllers have their own loops)"
            )
        if isinstance(n, bool) or not isinstance(n, (int, np.integer)) or n < 1:
            raise OptionError(f"num_envs must be a positive int, got {n!r}")
        self._build(int(n))

    # Subclasses: option names and how to pass them to the core.
    @classmethod
    def _option_names(cls) -> tuple[str, ...]:
        return ()

    def _take_options(self, kwargs: dict[str, Any]) -> dict[str, Any]:
        return {k: kwargs.pop(k) for k in self._option_names() if k in kwargs}

    def _core_kwargs(self) -> dict[str, Any]:
        return {}

    def _build(self, n: int) -> None:
        self._policy = _core.BaselinePolicy(
            self.kind, num_envs=n, params_json=self.config.params_json, base="auv", **self._core_kwargs()
        )

    @property
    def num_envs(self) -> int:
        return self._policy.num_envs

    @property
    def params(self) -> dict:
        """The whole parameter tree the policy was designed on."""
        return _config.load_params(self.config.params)

    def __call__(self, obs: Any) -> np.ndarray:
        """Pump commands for a batch of observations: (n, 9) -> (n, 2) float32 in [-1, 1]
        (a single observation (9,) gives (2,)). A batch of another size than ``num_envs``
        rebuilds the policy for that size (forgetting its state)."""
        a = np.asarray(obs)
        if a.dtype.kind not in "fiu":
            raise _core.DTypeError(f"observations must be real numbers, got dtype {a.dtype}")
        single = a.ndim == 1
        a = np.ascontiguousarray(a.reshape(1, -1) if single else a, dtype=np.float32)
        if a.ndim != 2 or a.shape[1] != _core.AUV_OBS_DIM:
            raise ShapeError(f"observations must have shape (n, {_core.AUV_OBS_DIM}) or ({_core.AUV_OBS_DIM},), got {np.shape(obs)}")
        if a.shape[0] != self.num_envs:
            self._build(a.shape[0])
        out = self._policy.act(a).astype(np.float32)
        return out[0] if single else out

    act = __call__

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        """Stable-Baselines3 style: ``(actions, None)``; ``episode_start`` resets those envs first."""
        a = np.asarray(obs)
        n = 1 if a.ndim == 1 else a.shape[0]
        if n != self.num_envs:
            self._build(n)
        if episode_start is not None:
            self.reset(np.asarray(episode_start, dtype=bool).reshape(-1))
        return self(obs), None

    def reset(self, mask: Any = None) -> None:
        """Forget the per-environment state (Kalman estimate, integrators): of every
        environment (``None``), where a boolean mask of length ``num_envs`` is true, or of the
        listed environment indices."""
        if mask is None:
            self._policy.reset(None)
            return
        m = np.asarray(mask)
        if m.dtype == bool:
            m = m.reshape(-1)
            if m.size != self.num_envs:
                raise ShapeError(f"reset mask must have {self.num_envs} values, got {m.size}")
            self._policy.reset([bool(x) for x in m])
            return
        idx = np.atleast_1d(m).astype(np.int64)
        if idx.size and (idx.min() < 0 or idx.max() >= self.num_envs):
            raise OptionError(f"environment indices must be in [0, {self.num_envs}), got {idx.tolist()}")
        full = np.zeros(self.num_envs, dtype=bool)
        full[idx] = True
        self._policy.reset([bool(x) for x in full])

    def __repr__(self) -> str:
        return f"{type(self).__name__}(num_envs={self.num_envs})"


class _LqrBase(_Baseline):
    @classmethod
    def _option_names(cls) -> tuple[str, ...]:
        return ("mode", "q", "r", "design_depth")

    def _core_kwargs(self) -> dict[str, Any]:
        o = self._options
        mode = o.get("mode", "digital")
        if mode not in ("digital", "continuous"):
            raise OptionError(f"mode must be 'digital' or 'continuous', got {mode!r}")
        depth = o.get("design_depth")
        return dict(
            mode=mode,
            q=_vec("q", o.get("q"), 6),
            r=_vec("r", o.get("r"), 2),
            target_depth=None if depth is None else float(depth),
        )

    @property
    def design(self) -> dict[str, Any]:
        """The LQR design (see :func:`lqr_design`)."""
        return self._policy.design()

    @property
    def gain(self) -> np.ndarray:
        """The 2x6 gain applied, u = -K (x - x_eq), state [w, q, theta, z, m1, m2], u in kg/s."""
        return self._policy.gain()

    @property
    def gain_continuous(self) -> np.ndarray:
        """The paper's continuous-time gain K = lqr(A, B, Q, R)."""
        return self.design["gain_continuous"]

    @property
    def gain_digital(self) -> np.ndarray:
        """The digital gain K_d = dlqr(A_d, B_d, Q T, R T) at the control period T."""
        return self.design["gain_digital"]

    @property
    def mode(self) -> str:
        return self._options.get("mode", "digital")


class LQR(_LqrBase):
    """The paper's LQR on the observed state (see the module docstring).

    ``LQR(env)`` or ``LQR(num_envs=..., params=..., target_depth=..., sensor_noise=..., ...)``
    (the environment's keyword arguments). Options: ``mode`` ("digital", the default, or
    "continuous"), ``q`` (6 diagonal weights) and ``r`` (2), ``design_depth`` (the depth of the
    linearisation; default the target depth, or the middle of a target range).
    """

    kind = "lqr"
    _name = "LQR"


class LQG(_LqrBase):
    """The LQR fed by a steady-state Kalman filter at the control period.

    The filter runs on the discretised linearisation with every state measured (depth, heave
    velocity, pitch, pitch rate, both ballasts), in current-estimate form:
    ``x[k|k] = x[k|k-1] + M (y[k] - x[k|k-1])``, ``u[k] = sat(-K x[k|k])``,
    ``x[k+1|k] = A_d x[k|k] + B_d u[k]``; after a reset the first measurement is the prior.
    Options as :class:`LQR`, plus ``process_noise`` (6 sigmas per square-root second, default
    :data:`DEFAULT_PROCESS_NOISE`) and ``measurement_noise`` (6 sigmas, default from
    ``params.sensors``: white noise, with the depth quantisation as q²/12).
    """

    kind = "lqg"
    _name = "LQG"

    @classmethod
    def _option_names(cls) -> tuple[str, ...]:
        return _LqrBase._option_names() + ("process_noise", "measurement_noise")

    def _core_kwargs(self) -> dict[str, Any]:
        kw = super()._core_kwargs()
        kw["process_noise"] = _vec("process_noise", self._options.get("process_noise"), 6)
        kw["measurement_noise"] = _vec("measurement_noise", self._options.get("measurement_noise"), 6)
        return kw

    @property
    def kalman(self) -> dict[str, Any]:
        """The filter: ``predictor_gain`` L = dlqe(A_d, I, I, QN, RN), ``filter_gain`` M
        (L = A_d M), ``covariance`` (a-priori P), ``qn``, ``rn``, and the sigmas."""
        return self._policy.kalman()


class PID(_Baseline):
    """The PID cascade: depth -> ballast sum, pitch -> ballast difference.

    ``s* = -(kp e + ki int e + kd w)`` with ``e = z - target`` (clipped to ``sum_limit``),
    ``d* = m1* - m2* = kp theta + ki int theta + kd q`` (clipped to ``diff_limit``), tank
    setpoints ``(s* +- d*)/2`` within the tanks, pump command
    ``ballast_gain (m_i* - m_i) / max_flow`` clipped to [-1, 1]. Anti-windup by conditional
    integration (the depth integral runs only within ``depth_integral_band`` of the target and
    neither integral runs while its setpoint is saturated the way it pushes). Override any gain
    with ``gains={...}`` (see :attr:`gains` for the names and defaults).
    """

    kind = "pid"
    _name = "PID"

    @classmethod
    def _option_names(cls) -> tuple[str, ...]:
        return ("gains",)

    def _core_kwargs(self) -> dict[str, Any]:
        g = self._options.get("gains")
        if g is None:
            return {}
        if not isinstance(g, Mapping):
            raise OptionError(f"gains must be a dict, got {type(g).__name__}")
        return {"pid": {str(k): float(v) for k, v in g.items()}}

    @property
    def gains(self) -> dict[str, float]:
        return self._policy.pid_gains()


_KINDS = {"lqr": LQR, "lqg": LQG, "pid": PID}


def make(kind: str, env: Any = None, **kwargs: Any) -> _Baseline:
    """A baseline by name: ``"lqr"``, ``"lqg"`` or ``"pid"``."""
    try:
        cls = _KINDS[kind.lower()]
    except (KeyError, AttributeError):
        raise OptionError(f"unknown baseline {kind!r}: use one of {', '.join(_KINDS)}") from None
    return cls(env, **kwargs)
