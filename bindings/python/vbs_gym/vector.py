"""Native vector environments over the batched Rust core (Gymnasium ``VectorEnv``).

``gym.make_vec("VBSHover-v1", num_envs=N)`` uses these by default. All three of Gymnasium's
autoreset modes are implemented here, over the core's masked reset and masked step, so that
the results equal those of a ``SyncVectorEnv`` of single environments in the same mode, with
the same seeds and actions, bit for bit.
"""

from __future__ import annotations

import warnings
from typing import TYPE_CHECKING, Any, TypedDict

import gymnasium as gym
import numpy as np
from gymnasium.vector import AutoresetMode
from gymnasium.vector.utils import batch_space

from . import _common, _config, _core
from ._core import NonFinitePhysicsError, OptionError, ResetNeeded
from ._config import _check_seed, as_float_action, check_options, check_target, check_weights
from .envs import _COMMON_ARGS, _ERRORS

if TYPE_CHECKING:
    from typing_extensions import Unpack


class VectorOptions(TypedDict, total=False):
    """The vector environments' own keyword arguments (besides ``num_envs``)."""

    autoreset_mode: str | AutoresetMode  # default AutoresetMode.NEXT_STEP
    threads: int  # default 1
    copy: bool  # default True: fresh arrays from every step


class HoverVectorOptions(_config.EnvOptions, VectorOptions, total=False):
    """VBSHoverVectorEnv's keyword arguments: VBSHover's and the vector ones."""


class BuoyVectorOptions(_config.BuoyOptions, VectorOptions, total=False):
    """VBSBuoyVectorEnv's keyword arguments: VBSBuoy's and the vector ones."""

_VECTOR_ARGS = """\
    The vector environment adds:

    * ``num_envs``: the number of environments (default 1).
    * ``autoreset_mode``: ``"next_step"`` (default), ``"same_step"`` or ``"disabled"``
      (or a ``gymnasium.vector.AutoresetMode``); also in ``metadata["autoreset_mode"]`` and
      in the ``autoreset_mode`` attribute (which torchrl reads).
    * ``threads``: worker threads of the core's step (default 1; results do not depend on it).
    * ``copy``: ``True`` (default) returns fresh arrays from every ``reset`` and ``step``;
      ``False`` returns the same persistent buffers every time (observations, rewards,
      terminated, truncated and the info arrays and masks), overwritten by the next ``step``
      or ``reset``: for code that consumes each step at once. Copy what you keep
      (``obs.copy()``). Gymnasium's vector environments take the same keyword.

    Reset options: ``target_depth`` (a depth in m for every selected environment, or an
    array of ``num_envs`` depths, NaN or None for "draw as usual") sets the target of the
    episodes this reset starts; ``reset_mask`` (a bool array of ``num_envs``) selects the
    environments to reset. With ``preference="simplex"``, ``weights`` (3 objective weights
    for every selected environment, or an array of shape ``(num_envs, 3)``) sets the episodes'
    weights. Autoresets draw targets and weights as usual.
"""


_VERSION_HISTORY = """
    ## Version History

    * v1: the objectives' reward (``info["vector_reward"]`` of shape (num_envs, 3), the
      reward its weighted sum), preference-conditioned episodes (``preference="simplex"``,
      ``options={"weights": ...}``); the MO form ``gym.make_vec("mo-vbs-hover-v1")`` returns
      rewards of shape (num_envs, 3). See :class:`vbs_gym.VBSHoverEnv`.
    * v0 (deprecated): initial version (vbs-gym 0.1.0). Since then, within v0 (the next release): the
      default physics step (0.2 s for the AUV, 0.0625 s for the stand-alone VBS),
      goal-conditioned resets (``options={"target_depth": d or an array of num_envs}``, with
      ``reset_mask``), unknown reset options refused, ``copy=False``, the episode length
      following ``episode.max_time`` through ``gym.make_vec``, and learnable as shipped: the
      termination cost, the pitch limit, the observation's learning entries and
      ``action_mode`` (``docs/model.md`` section 12).
"""


def _keywords(options: Any) -> list[str]:
    """The keywords a vector env's constructor takes: ``num_envs`` (by name too) and the keys of ``options``."""
    return ["num_envs", *_config.option_names(options)]


def _threads(threads: Any) -> int:
    """A positive int thread count (the core checks the upper bound); OptionError otherwise."""
    if (
        isinstance(threads, (bool, np.bool_))
        or not isinstance(threads, (int, np.integer))
        or not 1 <= threads < 2**32
    ):
        raise OptionError(f"threads must be a positive int (the core allows up to 256), got {threads!r}")
    return int(threads)


def _autoreset_mode(mode: Any) -> AutoresetMode:
    """An AutoresetMode from itself or a name: "NextStep", "next_step", "SAME_STEP"..."""
    if isinstance(mode, AutoresetMode):
        return mode
    if isinstance(mode, str):
        key = mode.replace("_", "").replace("-", "").lower()
        for m in AutoresetMode:
            if key in (m.value.lower(), m.name.replace("_", "").lower()):
                return m
    raise OptionError(
        f"autoreset_mode must be an AutoresetMode or one of 'next_step', 'same_step', 'disabled', got {mode!r}"
    )


class _States(np.ndarray):
    """The batch's states (:attr:`_VBSVectorEnv.state`); calling it with an environment index
    is the deprecated spelling of ``state[i]`` (the vector env's ``state`` was a method)."""

    _core: Any = None

    def __call__(self, i: int) -> np.ndarray:
        warnings.warn(
            "VectorEnv.state(i) is deprecated: state is a property, as on the single env; use state[i]",
            DeprecationWarning,
            stacklevel=2,
        )
        if self._core is None:
            raise OptionError("this array is not a vector env's state")
        return self._core.state(int(i))


class _VBSVectorEnv(gym.vector.VectorEnv):
    metadata = {
        "render_modes": list(_config.RENDER_MODES),
        "render_fps": _common.RENDER_FPS,
        "autoreset_mode": AutoresetMode.NEXT_STEP,
    }

    _vehicle = "auv"
    _env_name = "VBSHover-v1"

    #: The keywords the constructor takes (``num_envs`` may be passed by name too).
    _KWARGS: list[str] = _keywords(HoverVectorOptions)

    def _setup(self, num_envs: int, options: dict[str, Any]) -> None:
        _config.check_options_known(f"{type(self).__name__}.__init__", options, self._KWARGS)
        options = dict(options)
        autoreset_mode = options.pop("autoreset_mode", AutoresetMode.NEXT_STEP)
        threads = options.pop("threads", 1)
        copy = options.pop("copy", True)
        if not isinstance(copy, (bool, np.bool_)):
            raise OptionError(f"copy must be True or False, got {copy!r}")
        if isinstance(num_envs, bool) or not isinstance(num_envs, (int, np.integer)) or num_envs < 1:
            raise OptionError(f"num_envs must be a positive int, got {num_envs!r}")
        self.config = _config.resolve(self._env_name, self._vehicle, **options)
        self.num_envs = int(num_envs)
        self.autoreset_mode = _autoreset_mode(autoreset_mode)
        self.metadata = dict(type(self).metadata)
        self.metadata["autoreset_mode"] = self.autoreset_mode
        self.render_mode = self.config.render_mode
        self.single_observation_space, self.single_action_space = _common.spaces_for(self.config)
        self.observation_space = batch_space(self.single_observation_space, self.num_envs)
        self.action_space = batch_space(self.single_action_space, self.num_envs)
        self._core = _core.BatchEnv(
            self.config.params_json, base=self.config.base, num_envs=self.num_envs, seed=0, threads=_threads(threads)
        )
        self._seeded = np.zeros(self.num_envs, dtype=np.bool_)
        self._has_reset = False
        self._autoreset = np.zeros(self.num_envs, dtype=np.bool_)
        self._last_info: dict[str, np.ndarray] | None = None
        self._renderer = None
        self.copy = bool(copy)
        self._buffers: dict[str, Any] | None = None
        k = self.config.obs_history
        self._history = _common.History(self.num_envs, len(self.config.core_obs_names), k) if k > 1 else None

    # -- helpers -------------------------------------------------------------------------------

    def _masks(self, mask: np.ndarray, info: dict[str, np.ndarray]) -> dict[str, Any]:
        out: dict[str, Any] = {}
        # With copy=False the masks go straight into their persistent buffers.
        kept = self._buffers["info"] if not self.copy and self._buffers is not None else {}
        for k in _common.INFO_KEYS:
            out[k] = info[k]
            buf = kept.get(f"_{k}")
            if buf is not None and buf.shape == mask.shape:
                np.copyto(buf, mask)
                out[f"_{k}"] = buf
            else:
                out[f"_{k}"] = mask.copy()
        return out

    def _out(self, obs, reward, terminated, truncated, info):
        """With copy=False, the results written into the persistent buffers (and those returned)."""
        if self.copy:
            return obs, reward, terminated, truncated, info
        if self._buffers is None:
            self._buffers = {"obs": obs.copy(), "reward": np.zeros(self.num_envs), "terminated": np.zeros(
                self.num_envs, np.bool_), "truncated": np.zeros(self.num_envs, np.bool_), "info": {}}
        b = self._buffers
        # (`is`: what the core or `_masks` wrote in place needs no copy.)
        if obs is not b["obs"]:
            np.copyto(b["obs"], obs)
        out = [b["obs"]]
        for name, v in (("reward", reward), ("terminated", terminated), ("truncated", truncated)):
            if v is None:
                out.append(None)
            else:
                if v is not b[name]:
                    np.copyto(b[name], v)
                out.append(b[name])
        out_info: dict[str, Any] = {}
        kept = b["info"]
        for k, v in info.items():
            buf = kept.get(k)
            if buf is v:
                out_info[k] = v
            elif isinstance(v, np.ndarray) and v.dtype.kind != "O":
                if buf is None or buf.shape != v.shape or buf.dtype != v.dtype:
                    buf = kept[k] = v.copy()
                else:
                    np.copyto(buf, v)
                out_info[k] = buf
            else:
                out_info[k] = v
        out.append(out_info)
        return tuple(out)

    def _core_buffers(self):
        """With copy=False, once a reset has made them, the persistent buffers as the core's
        step takes them (it overwrites them in place); otherwise None (fresh arrays). With an
        observation history the core's rows are not the returned ones: fresh arrays too."""
        if self.copy or self._buffers is None or self._history is not None:
            return None
        b = self._buffers
        return (b["obs"], b["reward"], b["terminated"], b["truncated"], b["info"])

    def _reset_rows(self, mask: np.ndarray, seeds: list[int | None] | None = None, targets=None, weights=None):
        obs, info = self._core.reset(mask, seeds, target_depths=targets, weights=weights)
        self._autoreset[mask] = False
        if self.render_mode is not None:
            if self._last_info is None:
                self._last_info = {k: v.copy() for k, v in info.items()}
            else:
                for k in _common.INFO_KEYS:
                    self._last_info[k][mask] = info[k][mask]
        return obs, info

    def _keep_info(self, info: dict[str, Any]) -> None:
        # What render() draws; a copy, since the caller may change the arrays it was given. Only
        # with a render mode: the copies cost 0.3 ms a step at 4096 environments.
        if self.render_mode is not None:
            self._last_info = {k: info[k].copy() for k in _common.INFO_KEYS}

    # -- the SB3 adapter's path: the arrays, without Gymnasium's info dict -----------------------

    def _step_raw(self, actions):
        """The DISABLED step's arrays ``(obs, reward, terminated, truncated, info, faults)``, the
        core's info arrays as they are, without Gymnasium's info dict and its masks:
        :class:`vbs_gym.sb3.VBSVecEnv` reads them at once and builds its own per-environment
        infos. The same checks, bits, render and non-finite handling as :meth:`step`."""
        if not self._has_reset:
            raise ResetNeeded(f"{self._env_name} vector env: call reset() before step()")
        out = self._step_disabled(as_float_action(actions))
        self._after_step(out[-1])
        return out

    def _step_disabled(self, actions):
        """The DISABLED mode's step (``actions`` already taken as floats): the core's arrays and
        its faults; a finished environment that was not reset is refused."""
        if self._autoreset.any():
            idx = np.flatnonzero(self._autoreset).tolist()
            raise ResetNeeded(
                f"environments {idx} have terminated or truncated: with autoreset_mode=DISABLED reset "
                "them first, with reset(options={'reset_mask': mask})"
            )
        obs, reward, terminated, truncated, info = self._core.step(actions)
        faults = self._core.faults()
        if self._history is not None:
            obs = self._history.push(obs).copy()
        self._keep_info(info)
        self._autoreset = terminated | truncated
        return obs, reward, terminated, truncated, info, faults

    def _reset_raw(self, mask: np.ndarray):
        """Reset the environments of ``mask`` (a bool array selecting at least one, already
        reset once), continuing their random streams: ``(obs, info)`` of the whole batch, the
        core's info arrays as they are (the adapter's same-step reset)."""
        obs, info = self._reset_rows(mask, None)
        if self._history is not None:
            obs = self._history.restart(obs, mask).copy()
        if self.render_mode == "human":
            self.render()
        return obs, info

    def _after_step(self, faults: np.ndarray) -> None:
        """What every step does last: the human window, and the non-finite physics raised when
        ``on_non_finite="raise"``."""
        if self.render_mode == "human":
            self.render()
        if faults.any() and self.config.on_non_finite == "raise":
            idx = np.flatnonzero(faults).tolist()
            raise NonFinitePhysicsError(
                f"{self._env_name} vector env: the physics of environments {idx} went non-finite in this step; "
                "their episodes terminated at the last finite state (they are reset as the autoreset mode "
                "says). The parameters are the usual cause, e.g. a timing.physics_step too large for them."
            )

    # -- Gymnasium API -------------------------------------------------------------------------

    def reset(self, *, seed: int | list[int | None] | None = None, options: dict[str, Any] | None = None):
        n = self.num_envs
        int_seed = isinstance(seed, (int, np.integer)) and not isinstance(seed, bool)
        where = f"{self._env_name} vector env reset"
        if seed is None:
            seeds: list[Any] = [None] * n
        elif int_seed:
            # Environment i uses seed + i.
            seed = _check_seed(where, seed, high=2**64 - (n - 1))
            seeds = [seed + i for i in range(n)]
        else:
            try:
                seeds = list(seed)
            except TypeError:
                raise _core.DTypeError(f"seed must be an int, a list of ints (or None) or None, got {seed!r}") from None
            if len(seeds) != n:
                raise _core.ShapeError(
                    f"if seeds are passed as a list the length must match num_envs={n}, got length {len(seeds)}"
                )
            seeds = [_check_seed(where, s) for s in seeds]
        options = check_options(where, options, ("target_depth", "weights", "reset_mask"))
        selected = np.ones(n, dtype=np.bool_)
        if "reset_mask" in options:
            mask = options["reset_mask"]
            if not isinstance(mask, np.ndarray):
                raise _core.DTypeError(
                    f"options['reset_mask'] must be a NumPy bool array of shape ({n},), got {type(mask).__name__}"
                )
            if mask.dtype != np.bool_:
                raise _core.DTypeError(f"options['reset_mask'] must have dtype=np.bool_, got {mask.dtype}")
            if mask.shape != (n,):
                raise _core.ShapeError(f"options['reset_mask'] must have shape ({n},), got {mask.shape}")
            if not mask.any():
                raise OptionError(
                    "options['reset_mask'] is all False: it must select at least one environment to reset"
                )
            selected = mask.copy()
        targets = self._targets(where, options.get("target_depth"), selected)
        weights = self._weights(where, options.get("weights"), selected)
        if int_seed:
            super().reset(seed=int(seed))
        # First reset of an environment without a seed: draw one (OS entropy unless seeded).
        chosen = list(seeds)
        for i in range(n):
            if selected[i] and chosen[i] is None and not self._seeded[i]:
                chosen[i] = _common.draw_seed(self.np_random)
        obs, info = self._reset_rows(selected, chosen, targets, weights)
        if self._history is not None:
            obs = self._history.restart(obs, selected).copy()
        self._seeded[selected] = True
        self._has_reset = True
        if self.render_mode == "human":
            self.render()
        obs, _, _, _, out_info = self._out(obs, None, None, None, self._masks(selected, info))
        return obs, out_info

    def _targets(self, where: str, value: Any, selected: np.ndarray) -> list[float | None] | None:
        """Per-environment targets from options['target_depth'] (None: draw as usual), checked
        before anything changes."""
        if value is None:
            return None
        n = self.num_envs
        if isinstance(value, (list, tuple, np.ndarray)):
            arr = np.asarray(value, dtype=object)
            if arr.shape != (n,):
                raise _core.ShapeError(
                    f"{where}: options['target_depth'] must be a number or have shape ({n},), got shape {arr.shape}"
                )
            out: list[float | None] = []
            for i, v in enumerate(arr.tolist()):
                if v is None or not selected[i]:
                    out.append(None)
                    continue
                f = check_target(where, v)
                out.append(None if np.isnan(f) else f)
        else:
            f = check_target(where, value)
            out = [f if selected[i] else None for i in range(n)]
        for i, f in enumerate(out):
            if f is not None:
                try:
                    _config.check_target_range(where, f, self.config)
                except OptionError as e:
                    raise OptionError(f"{e} for environment {i}") from None
        return out if any(f is not None for f in out) else None

    def _weights(self, where: str, value: Any, selected: np.ndarray) -> list[list[float] | None] | None:
        """Per-environment objective weights from options['weights'] (one row for all, or
        num_envs rows), checked before anything changes."""
        if value is None:
            return None
        n = self.num_envs
        arr = np.asarray(value, dtype=object)
        if arr.ndim == 2:
            if arr.shape[0] != n:
                raise _core.ShapeError(
                    f"{where}: options['weights'] must have shape (3,) or ({n}, 3), got shape {arr.shape}"
                )
            rows = [check_weights(where, r, self.config) if selected[i] else None for i, r in enumerate(value)]
        else:
            row = check_weights(where, value, self.config)
            rows = [row if selected[i] else None for i in range(n)]
        return rows

    def step(self, actions):
        if not self._has_reset:
            raise ResetNeeded(f"{self._env_name} vector env: call reset() before step()")
        n = self.num_envs
        mode = self.autoreset_mode
        all_true = np.ones(n, dtype=np.bool_)
        actions = as_float_action(actions)
        if mode == AutoresetMode.NEXT_STEP:
            # One core call: the environments that ended at the last step start a new episode
            # and ignore their action (as in SyncVectorEnv), the others step; their faults
            # come back with it (a reset clears an environment's flag).
            # With copy=False the core writes straight into the persistent buffers.
            restarted = self._autoreset
            obs, reward, terminated, truncated, info, faults = self._core.step_autoreset(
                actions, self._autoreset, self._core_buffers()
            )
            if self._history is not None:
                obs = self._history.push(obs, restarted).copy()
            self._keep_info(info)
            self._autoreset = terminated | truncated
            out_info = self._masks(all_true, info)
        elif mode == AutoresetMode.SAME_STEP:
            obs, reward, terminated, truncated, info = self._core.step(actions)
            faults = self._core.faults()
            done = terminated | truncated
            out_info = self._masks(all_true, info)
            if self._history is not None:
                core_obs, obs = obs, self._history.push(obs).copy()
            if done.any():
                final_obs = np.full(n, None, dtype=object)
                final_info: dict[str, Any] = {}
                for i in np.flatnonzero(done):
                    final_obs[i] = obs[i].copy()
                for k in _common.INFO_KEYS:
                    v = np.zeros_like(info[k])
                    v[done] = info[k][done]
                    final_info[k] = v
                    final_info[f"_{k}"] = done.copy()
                r_obs, r_info = self._core.reset(done, None)
                if self._history is not None:
                    core_obs[done] = r_obs[done]
                    obs = self._history.restart(core_obs, done).copy()
                else:
                    obs[done] = r_obs[done]
                for k in _common.INFO_KEYS:
                    out_info[k] = info[k].copy()
                    out_info[k][done] = r_info[k][done]
                out_info["final_obs"] = final_obs
                out_info["_final_obs"] = done.copy()
                if faults.any():
                    final_info["non_finite"] = faults.copy()
                    final_info["_non_finite"] = faults.copy()
                out_info["final_info"] = final_info
                out_info["_final_info"] = done.copy()
            self._keep_info(out_info)
            self._autoreset = done
        else:  # DISABLED
            obs, reward, terminated, truncated, info, faults = self._step_disabled(actions)
            out_info = self._masks(all_true, info)
        if faults.any() and mode != AutoresetMode.SAME_STEP:
            # Those environments kept their last finite state and terminated (with SAME_STEP
            # they are reset already, and the flag is in final_info, as SyncVectorEnv has it).
            out_info["non_finite"] = faults.copy()
            out_info["_non_finite"] = faults.copy()
        self._after_step(faults)
        return self._out(obs, reward, terminated, truncated, out_info)

    def render(self):
        if self.render_mode is None:
            gym.logger.warn("You are calling render method without specifying any render mode.")
            return None
        if self._last_info is None:
            raise ResetNeeded(f"{self._env_name} vector env: call reset() before render()")
        if self._renderer is None:
            self._renderer = _common.make_renderer(self.config)
        if self.render_mode == "human":
            image = self._renderer.draw(_common.frame(self.config, self._core, self._last_info, 0))
            self._renderer.show(image)
            return None
        return tuple(
            self._renderer.draw(_common.frame(self.config, self._core, self._last_info, i))
            for i in range(self.num_envs)
        )

    def close_extras(self, **kwargs):
        # getattr: Gymnasium's __del__ closes an env whose constructor raised before this was set.
        renderer = getattr(self, "_renderer", None)
        if renderer is not None:
            renderer.close()
            self._renderer = None

    # -- extras --------------------------------------------------------------------------------

    @property
    def threads(self) -> int:
        return self._core.threads

    @threads.setter
    def threads(self, value: int) -> None:
        self._core.threads = _threads(value)

    @property
    def params(self) -> dict:
        return _config.load_params(self.config.params)

    @property
    def max_episode_steps(self) -> int:
        return self.config.max_episode_steps

    @property
    def target_depths(self) -> np.ndarray:
        return self._core.target_depths()

    @property
    def state(self) -> np.ndarray:
        """The true plant states, one row [w, q, theta, z, m1, m2] per environment (m1 only,
        padded with 0, for the buoy): the single env's ``state``, batched. Row ``i`` is
        ``state[i]``; the old spelling ``state(i)`` still works, with a DeprecationWarning."""
        rows = np.stack([self._core.state(i) for i in range(self.num_envs)])
        out = rows.view(_States)
        out._core = self._core
        return out

    def __getstate__(self):
        d = self.__dict__.copy()
        d["_renderer"] = None
        return d

    def __setstate__(self, d):
        self.__dict__.update(d)


class VBSHoverVectorEnv(_VBSVectorEnv):
    __doc__ = "Native vector environment of VBSHover-v1 (the batched Rust core).\n\n" + (
        "    Same dynamics, spaces, rewards and keyword arguments as :class:`vbs_gym.VBSHoverEnv`\n"
        "    (one row per environment).\n\n    ## Arguments\n\n" + _COMMON_ARGS + "\n" + _VECTOR_ARGS + "\n" + _ERRORS
        + _VERSION_HISTORY
    )
    _vehicle = "auv"
    _env_name = "VBSHover-v1"

    def __init__(self, num_envs: int = 1, **options: Unpack[HoverVectorOptions]) -> None:
        self._setup(num_envs, options)


class VBSBuoyVectorEnv(_VBSVectorEnv):
    __doc__ = "Native vector environment of VBSBuoy-v1 (the batched Rust core).\n\n" + (
        "    Same dynamics, spaces, rewards and keyword arguments as :class:`vbs_gym.VBSBuoyEnv`\n"
        "    (one row per environment).\n\n    ## Arguments\n\n"
        "    * ``sea``: ``False`` (the tank test, default) or ``True`` (at sea).\n"
        + _COMMON_ARGS
        + "\n"
        + _VECTOR_ARGS
        + "\n"
        + _ERRORS
        + _VERSION_HISTORY
    )
    _vehicle = "buoy"
    _env_name = "VBSBuoy-v1"
    _KWARGS = _keywords(BuoyVectorOptions)

    def __init__(self, num_envs: int = 1, **options: Unpack[BuoyVectorOptions]) -> None:
        self._setup(num_envs, options)
