"""The single environments: ``VBSHover-v1`` (the AUV) and ``VBSBuoy-v1`` (the stand-alone VBS)."""

from __future__ import annotations

import difflib
from typing import TYPE_CHECKING, Any

import gymnasium as gym
import numpy as np

from . import _common, _config, _core
from ._core import DTypeError, NonFinitePhysicsError, OptionError, ResetNeeded, ShapeError

if TYPE_CHECKING:
    from typing_extensions import Unpack

_COMMON_ARGS = """\
    All keyword-only, the same for the single and the vector environment:

    * ``params``: a dict (a partial or whole parameter tree in env-core's JSON format, see
      :func:`vbs_gym.default_params`) or a path to such a JSON file. What it leaves out keeps
      the default. Unknown fields and invalid values raise :class:`vbs_gym.ParameterError`
      naming the field.
    * ``target_depth``: a depth in m, or a ``(low, high)`` range drawn uniformly per episode.
      Default: the parameter tree's (``episode.target_depth``).
    * ``start_depth``: where episodes start, at rest and neutrally ballasted: ``None`` (the
      surface, the default), a depth in m, or a ``(low, high)`` range drawn uniformly per
      episode (``episode.start_depth_range``; in [0, crush depth)). Exploring starts for
      training: the agent meets the hover from its first episodes. The evaluation suite starts
      at the surface.
    * ``sensor_noise``: ``True``/``False`` switches the sensor model (noise, per-episode bias,
      quantisation) on or off. Default: on.
    * ``obs_mode``: ``"sensors"`` (what the vehicle measures, the default) or ``"state"``
      (the true state, privileged).
    * ``action_mode``: ``"flow"`` (a pump command per tank, the default), ``"ballast"`` (a
      ballast set-point per tank, tracked by the core's ballast loop) or ``"heave_trim"``
      (the AUV only: heave and trim set-points). See "Action Space".
    * ``setpoint_exponent``: in the set-point modes, each action entry a sets its set-point as
      sign(a) |a|^p, an integer p in [1, 5] (1, linear, by default; 3 is fine near neutral,
      where the vehicle hovers, and what the recommended configs use). ``"flow"`` takes none.
    * ``reward_weights``: a dict with any of the keys ``arrival_time``, ``hover_error``,
      ``energy``: the objectives' weights in the scalar reward (default 1 each; see "Rewards").
    * ``preference``: ``"fixed"`` (default: every episode uses ``reward_weights``),
      ``"simplex"`` or ``"depth_energy"`` (preference-conditioned: each episode draws its
      weights, uniformly on the simplex times 3, or on the line (3a/2, 3a/2, 3 - 3a) with a
      uniform in [1/3, 1] where the two depth objectives weigh alike against the energy; or
      takes ``reset(options={"weights": [w1, w2, w3]})``; the observation ends with the
      weights over their sum, three entries in [0, 1]).
    * ``obs_estimate``: ``True`` appends the tuned LQG's Kalman estimate (six entries: heave
      velocity, pitch rate, pitch, depth error, both ballasts, as deviations from hover, each
      over its scale and clipped) to the observation: the information state of the classical
      controller, computed in the core beside the step. The AUV only. Default ``False``.
    * ``obs_history``: the observation is the last k rows stacked, oldest first (an int in
      [1, 16]; 1, the latest only, by default); an episode's first row pads the history.
    * ``render_mode``: ``None``, ``"rgb_array"`` or ``"human"``.
    * ``max_episode_steps``: caps the episode length in steps (the core truncates at
      ``min(episode.max_time / timing.control_period, max_episode_steps)``). The ids are
      registered without a ``TimeLimit``: the environment truncates itself at its
      parameters' ``episode.max_time``, so ``gym.make(id, params={"episode": {"max_time":
      2400}})`` runs 2400 steps (``gym.make_vec`` the same). ``gym.make(id,
      max_episode_steps=N)`` adds Gymnasium's ``TimeLimit`` of N steps, which can only
      shorten an episode; lengthen one with ``episode.max_time``.
    * ``on_non_finite``: what a step whose physics goes non-finite (NaN or infinite, e.g. a
      ``timing.physics_step`` far too large for the parameters) does. The environment never
      returns NaN: it keeps its last finite state and its episode terminates. With
      ``"terminate"`` (default) that step's info also holds ``non_finite=True`` (the vector
      environment: a bool array ``info["non_finite"]`` with its mask ``info["_non_finite"]``,
      present only on steps where some environment went non-finite; with
      ``autoreset_mode="same_step"`` in ``info["final_info"]``); with ``"raise"`` the
      step raises :class:`vbs_gym.NonFinitePhysicsError` after it is done (reset the
      environment, or fix the parameters).
"""

_ERRORS = """\
    ## Errors

    Every error derives from :class:`vbs_gym.VBSGymError`, and nothing changes when one is
    raised (the environment steps on as if the call had not been made):

    * :class:`vbs_gym.ParameterError` (``ValueError``): an unknown or invalid parameter, an
      unreadable parameter file, or a bad keyword value (``target_depth``, ``obs_mode``...).
    * :class:`vbs_gym.UnknownArgumentError` (``TypeError``): an unknown keyword argument.
    * :class:`vbs_gym.ActionError` (``ValueError``): a NaN or infinite action.
    * :class:`vbs_gym.ShapeError` (``ValueError``): an action (or reset mask, or seed list) of
      the wrong shape or length; the single environment takes shape ``(tanks,)`` only, not
      ``(1, tanks)``.
    * :class:`vbs_gym.DTypeError` (``TypeError``): an action array that is not a real
      number array (bool, object, complex...), a list holding non-numbers, a seed that is
      not an int (or None), reset ``options`` that are not a dict, an
      ``options["target_depth"]`` that is not a number, or a ``reset_mask`` that is not a
      NumPy bool array. Integer actions (a list of ints or an int array) are taken as floats.
    * :class:`vbs_gym.OptionError` (``ValueError``): an unknown reset option (named, with the
      closest valid one), an ``options["target_depth"]`` not finite or outside
      [0, ``episode.crush_depth``], a ``reset_mask`` that selects no environment, a seed
      outside [0, 2**64), a bad ``render_mode``, ``autoreset_mode``, ``num_envs``,
      ``threads``, ``copy`` or ``on_non_finite``.
    * :class:`vbs_gym.ResetNeeded` (``RuntimeError``, and Gymnasium's ``ResetNeeded``):
      ``step()`` or ``render()`` before ``reset()``, or
      stepping a finished environment with ``autoreset_mode="disabled"``.
    * :class:`vbs_gym.NonFinitePhysicsError` (``RuntimeError``), only with
      ``on_non_finite="raise"``: the physics went non-finite in the step (raised after the
      step, which terminated the episode; see ``on_non_finite``). A bad ``on_non_finite``
      value raises :class:`vbs_gym.OptionError`.
    * :class:`vbs_gym.ConcurrentUseError` (``RuntimeError``): the environment was used from a
      second thread while a step or reset ran in another. Give each thread its own
      environment (separate environments step in parallel, the step releases the GIL).
"""


# The call-time checks (seeds, reset options, targets, weights, integer actions) live with the
# keyword checks in _config; these names stay importable from here.
from ._config import (  # noqa: E402
    RESET_OPTIONS,
    _check_seed,
    as_float_action,
    check_options,
    check_target,
    check_weights,
)


class _VBSEnv(gym.Env[np.ndarray, np.ndarray]):
    metadata = {"render_modes": list(_config.RENDER_MODES), "render_fps": _common.RENDER_FPS}

    _vehicle = "auv"
    _env_name = "VBSHover-v1"

    #: The keywords the constructor takes (``_config.EnvOptions`` or ``BuoyOptions``).
    _KWARGS: list[str] = _config.option_names(_config.EnvOptions)

    def _setup(self, options: dict[str, Any]) -> None:
        _config.check_options_known(f"{type(self).__name__}.__init__", options, self._KWARGS)
        self.config = _config.resolve(self._env_name, self._vehicle, **options)
        self.render_mode = self.config.render_mode
        self.observation_space, self.action_space = _common.spaces_for(self.config)
        self._core = _core.BatchEnv(self.config.params_json, base=self.config.base, num_envs=1, seed=0)
        self._seeded = False
        self._has_reset = False
        self._last_info: dict[str, np.ndarray] | None = None
        self._renderer = None
        k = self.config.obs_history
        self._history = _common.History(1, len(self.config.core_obs_names), k) if k > 1 else None

    # -- Gymnasium API -------------------------------------------------------------------------

    def reset(self, *, seed: int | None = None, options: dict[str, Any] | None = None):
        where = f"{self._env_name} reset"
        seed = _check_seed(where, seed)
        options = check_options(where, options)
        target = options.get("target_depth")
        targets = None if target is None else [check_target(where, target)]
        if targets is not None:
            # The core checks the range; a refused target changes nothing (not even np_random).
            _config.check_target_range(where, targets[0], self.config)
        weights = None if options.get("weights") is None else [check_weights(where, options["weights"], self.config)]
        super().reset(seed=seed)
        if seed is not None:
            core_seed: int | None = seed
        elif not self._seeded:
            # First reset without a seed: a seed from np_random (OS entropy unless seeded).
            core_seed = _common.draw_seed(self.np_random)
        else:
            core_seed = None  # continue the stream
        self._seeded = True
        obs, info = self._core.reset(None, [core_seed], target_depths=targets, weights=weights)
        self._has_reset = True
        self._last_info = info
        if self._history is not None:
            obs = self._history.restart(obs, np.ones(1, dtype=bool))
        if self.render_mode == "human":
            self.render()
        return obs[0].copy(), _common.info_row(info, 0)

    def step(self, action):
        if not self._has_reset:
            raise ResetNeeded(f"{self._env_name}: call reset() before step()")
        if isinstance(action, np.ndarray):
            if action.ndim != 1 and action.ndim != 0:
                raise ShapeError(
                    f"{self._env_name}: actions must have shape ({self.config.tanks},) (one command per pump), "
                    f"got {action.shape}"
                )
            action = as_float_action(action)
        elif isinstance(action, (list, tuple)) and any(isinstance(a, (list, tuple, np.ndarray)) for a in action):
            raise ShapeError(
                f"{self._env_name}: actions must have shape ({self.config.tanks},) (one command per pump), "
                f"got a nested sequence"
            )
        obs, reward, terminated, truncated, info = self._core.step(action)
        self._last_info = info
        if self._history is not None:
            obs = self._history.push(obs)
        out_info = _common.info_row(info, 0)
        non_finite = bool(self._core.faults()[0])
        if non_finite:
            # The core kept the last finite state and terminated the episode.
            out_info["non_finite"] = True
        if self.render_mode == "human":
            self.render()
        if non_finite and self.config.on_non_finite == "raise":
            raise NonFinitePhysicsError(
                f"{self._env_name}: the physics went non-finite in this step; the episode terminated at the "
                "last finite state (reset the environment). The parameters are the usual cause, e.g. a "
                "timing.physics_step too large for them."
            )
        return obs[0].copy(), float(reward[0]), bool(terminated[0]), bool(truncated[0]), out_info

    def render(self):
        if self.render_mode is None:
            gym.logger.warn(
                "You are calling render method without specifying any render mode. "
                f'You can specify the render_mode at initialization, e.g. gym.make("{self._env_name}", '
                'render_mode="rgb_array")'
            )
            return None
        if self._last_info is None:
            raise ResetNeeded(f"{self._env_name}: call reset() before render()")
        if self._renderer is None:
            self._renderer = _common.make_renderer(self.config)
        image = self._renderer.draw(_common.frame(self.config, self._core, self._last_info, 0))
        if self.render_mode == "human":
            self._renderer.show(image)
            return None
        return image

    def close(self):
        # getattr: Gymnasium's __del__ closes an env whose constructor raised before this was set.
        renderer = getattr(self, "_renderer", None)
        if renderer is not None:
            renderer.close()
            self._renderer = None

    # -- extras --------------------------------------------------------------------------------

    @property
    def params(self) -> dict:
        """The whole parameter tree in use (a copy)."""
        return _config.load_params(self.config.params)

    @property
    def max_episode_steps(self) -> int:
        """Steps until the core truncates the episode."""
        return self.config.max_episode_steps

    @property
    def target_depth(self) -> float:
        """This episode's target depth (m)."""
        return float(self._core.target_depths()[0])

    @property
    def state(self) -> np.ndarray:
        """The true plant state [w, q, theta, z, m1, m2] (m1 only, padded with 0, for the buoy)."""
        return self._core.state(0)

    def set_state(self, state) -> None:
        """Overwrite the plant state [w, q, theta, z, m1, m2] (pumps, clock and draws are kept)."""
        self._core.set_state(0, [float(x) for x in state])

    def __getstate__(self):
        d = self.__dict__.copy()
        d["_renderer"] = None
        return d

    def __setstate__(self, d):
        self.__dict__.update(d)


class VBSHoverEnv(_VBSEnv):
    """Depth control of a 3 m AUV by two pump-driven variable-buoyancy systems, propeller off.

    ## Description

    The vehicle of Tiwari and Sharma hovers with its propeller off and changes depth only by
    pumping water into or out of two ballast tanks, one forward (x = +1 m) and one aft
    (x = -1 m). Pumping differently fore and aft pitches it. The plant (Myring hull, the
    paper's hydrodynamic derivatives, cross-flow drag, pumps with a valve delay, slew and
    pressure limits, sensors with noise and bias, optional pycnocline, current and payload
    release) is integrated by RK4 in Rust; see ``docs/model.md``. The task: reach and hold
    the target depth (default 60 m) with little pump energy and little pitch.

    ## Action Space

    ``Box(-1, 1, (2,), float32)``, by ``action_mode`` (``docs/model.md`` section 12):

    * ``"flow"`` (default): one command per pump (forward, aft), the fraction of the maximum
      flow (5 kg/min); positive floods (takes water in, heavier), negative expels.
    * ``"ballast"``: one ballast set-point per tank, the fraction of the tank capacity (2.5 kg
      either side of neutral). A ballast loop in the core drives each pump toward its
      set-point on the measured ballast, at up to the maximum flow, and leaves it off within a
      0.03 kg dead band (``action.ballast_deadband``) so that it does not chase sensor noise.
    * ``"heave_trim"``: a heave set-point h and a trim set-point t; tank 1 tracks clip(h + t),
      tank 2 clip(h - t), through the same loop. The recommended plain-MLP configurations use
      this mode.
    * ``"residual"``: one residual per pump, added to the command of the tuned LQG (its Kalman
      filter and gain run in the core beside the step, on the same observation): the pump
      command is clip(c_LQG + a x ``action.residual_scale``), so a zero action is the LQG and a
      policy learns where to depart from it.

    ``params={"action": {"command_weight": w}}`` (w in [0.001, 1], default 1) smooths the
    command in effect in any mode, c = c + w (a - c) from 0 at a reset; entries 11-12 of the
    observation are c. ``sac_mlp.yaml`` trains with w = 0.5.

    Values outside [-1, 1] are clipped; NaN or infinite values raise
    :class:`vbs_gym.ActionError`. A float32/float64 array or a list of numbers of shape
    ``(2,)``; integers (in a list or an int array) are taken as floats.

    ## Observation Space

    ``Box(-1, 1, (14,), float32)``, each quantity divided by its scale and clipped to [-1, 1]
    (the fine entries: tanh of the ratio):

    | Num | Observation                                   | Scale (default)      |
    |-----|-----------------------------------------------|----------------------|
    | 0   | depth error (measured - target), m            | 100 m                |
    | 1   | depth, m                                      | 100 m                |
    | 2   | heave velocity, m/s                           | 0.5 m/s              |
    | 3   | pitch, rad (nose-up positive)                 | 30 deg               |
    | 4   | pitch rate, rad/s                             | 0.1 rad/s            |
    | 5-6 | ballast of tank 1 / 2, kg                     | tank capacity 2.5 kg |
    | 7-8 | pump flow 1 / 2, kg/s                         | max flow 5 kg/min    |
    | 9   | depth error, fine: tanh(e / 1 m)              | 1 m                  |
    | 10  | heave velocity, fine: tanh(w / 0.05 m/s)      | 0.05 m/s             |
    | 11-12 | the command in effect: the last action, clipped (smoothed with ``action.command_weight`` < 1); 0 after a reset | 1 |
    | 13  | depth-error integral, m s (while abs(e) < 3 m)| 100 m s (clamped)    |

    With ``preference="simplex"`` or ``"depth_energy"`` three entries follow (14-16): the
    episode's objective weights over their sum, ``Box(-1, 1, (17,))``. With
    ``obs_estimate=True`` six more: the tuned LQG's Kalman estimate. With ``obs_history=k``
    the row is the last k such rows, oldest first.

    With ``obs_mode="sensors"`` (default) these are sensor readings; with ``"state"`` the
    true values. Entries 0-8 are the measured quantities on their dive scales; 9-13 are there
    so that a plain MLP can read the hover (errors of centimetres) and act against a steady
    offset.

    ## Rewards

    The benchmark's three objectives (``vbs_gym.OBJECTIVES``, ``docs/model.md`` section 12),
    each a cost per step whose episode sum is the objective's metric:

    * ``arrival_time`` (s): 1 s for every step until the true depth is first within 1 m
      (``reward.arrival_band``) of the target;
    * ``hover_error`` (m^2 s): from that first arrival on, the squared depth error times the
      step, the error counted up to the band (a step outside it after arriving costs what a
      step before arriving does);
    * ``energy`` (J): the pumps' electrical energy.

    ``info["vector_reward"]`` is minus each cost over its scale (1 s, 1 m^2 s, 500 J); the
    reward is its weighted sum, ``reward_weights`` (default 1 each: the reward is then the
    sum), in ``info["reward_weights"]``. ``mo-vbs-hover-v1`` returns the vector itself
    (MO-Gymnasium's API); ``VBSHover-v1`` is its linear scalarisation. On the step that
    terminates the episode each objective is charged (horizon steps + 1) x its largest
    per-step cost (``info["reward_termination"]`` holds the scalar charge, 2,958 for 1200 steps
    at the default weights): in every objective no terminated episode does as well as any
    episode that survives, and at the step where an episode ends, ending is worth less than
    going on, for every discount factor. The pitch is not scored: the pitch limit ends the
    episode.

    ## Starting State

    At the surface, at rest, level, neutrally ballasted (both tanks half full), pumps off with
    the valves set for neither direction. The target depth is fixed or drawn per episode, or
    given by the reset: ``reset(options={"target_depth": 30.0})`` starts an episode to 30 m
    (goal-conditioned; the episode's other random draws are those of the same seed). It must
    be finite and within [0, ``episode.crush_depth``]. With a preference-conditioned ``preference``,
    ``reset(options={"weights": [1, 2, 0]})`` sets the episode's objective weights. Other
    option keys are refused by name.

    ## Episode End

    * Termination: the depth reaches ``episode.crush_depth`` (seabed / crush depth, 100 m),
      the pitch magnitude reaches ``episode.pitch_limit`` (30 deg: AUVs of this class keep
      within a few tens of degrees; a policy once found a hover at 46 deg), or the physics
      went non-finite (see ``on_non_finite``). Each ends with the termination cost.
    * Truncation: the episode time reaches ``episode.max_time`` (1200 s = 1200 steps of 1 s
      by default); the environment truncates itself, from its parameters (no registered
      ``TimeLimit``).

    ## Info

    Every step: ``depth``, ``heave_velocity``, ``pitch``, ``pitch_rate`` (true values),
    ``ballast`` and ``pump_flow`` (arrays, kg and kg/s per tank), ``step_energy`` (J),
    ``depth_error`` (m, true depth - target), ``vector_reward`` and ``reward_weights`` (arrays
    of 3), ``reward_termination``, ``arrived`` (1 from the first step within the band), and
    ``payload_released`` (kg released so far; 0 before a release or without a payload). Reset
    gives the same keys (energy and rewards 0). A step whose physics went non-finite adds ``non_finite=True``
    (see ``on_non_finite``).

    ## Arguments

    ```python
    import gymnasium as gym
    env = gym.make("vbs_gym:VBSHover-v1", target_depth=(20.0, 60.0), sensor_noise=False)
    ```

{args}
    ## Seeding

    ``reset(seed=s)`` restarts the environment's own random stream (ChaCha8, portable) at seed
    s; ``reset()`` continues it (the first reset without a seed draws one from the OS).

    ## Version History

    * v1: the reward is the weighted sum of the three objectives the benchmark scores (arrival
      time, hover squared error, pump energy), the vector in ``info["vector_reward"]`` and in
      ``mo-vbs-hover-v1``; termination is charged in every objective; ``reward_weights`` takes
      the objectives' names; ``preference="simplex"`` (preference-conditioned episodes, the
      weights observed); info keys ``vector_reward``, ``reward_weights`` and ``arrived`` replace
      ``reward_depth``, ``reward_energy`` and ``reward_pitch``. Dynamics, observations and
      actions are those of v0, bit for bit.
    * v0 (deprecated: ``gym.make`` still builds it, as v1, with a ``DeprecationWarning``):
      initial version (vbs-gym 0.1.0). Since then, within v0 (the next release): the
      default physics step is 0.2 s (five RK4 steps per control step, against ten; numbers
      move in their last digits), ``reset(options={"target_depth": ...})`` sets the
      episode's target (goal-conditioned resets), unknown reset options are refused, and the
      episode length follows ``episode.max_time`` through ``gym.make`` (registered without a
      ``TimeLimit``). Learnable as shipped: the termination cost, the 30 deg pitch limit, the
      observation's learning entries 9-13 (14 entries, against 9), ``action_mode`` and
      ``setpoint_exponent``; returns of episodes that survive are unchanged. ``start_depth``
      (exploring starts, off by default). ``action.command_weight`` (command smoothing, off
      by default).
    """

    _vehicle = "auv"
    _env_name = "VBSHover-v1"

    def __init__(self, **options: Unpack[_config.EnvOptions]) -> None:
        self._setup(options)


class VBSBuoyEnv(_VBSEnv):
    """Depth control of the stand-alone variable-buoyancy system (one pump), in heave only.

    ## Description

    The VBS of Tiwari and Sharma on its own: two 150 mm hemispheres with one ballast tank and
    one pump, moving only up and down (``docs/model.md`` section 8). By default the paper's
    fresh-water tank test: a 2.0 m target in a 2.5 m tank; ``sea=True`` puts it at sea
    (1025 kg/m^3, 100 m water column, 60 m target).

    ## Action Space

    ``Box(-1, 1, (1,), float32)``: with ``action_mode="flow"`` (default) the pump command, the
    fraction of the maximum flow, positive floods (heavier); with ``"ballast"`` a ballast
    set-point, the fraction of the tank capacity, tracked by the core's ballast loop (as
    VBSHover). Clipped to [-1, 1]; NaN or infinite values raise :class:`vbs_gym.ActionError`.

    ## Observation Space

    ``Box(-1, 1, (9,), float32)``: ``[depth error, depth, heave velocity, ballast, pump flow,
    depth error fine, heave velocity fine, last action, depth-error integral]``, each divided
    by its scale (2.5 m, 2.5 m, 0.5 m/s, tank capacity, max flow; tanh(e / 0.1 m),
    tanh(w / 0.05 m/s), 1, 10 m s in the tank; 100 m, 1 m and 100 m s at sea) and clipped to
    [-1, 1].

    ## Rewards

    The three objectives of VBSHover (arrival time, hover squared error, pump energy), with the
    arrival band 0.1 m in the tank (1 m at sea) and the hover scale 0.01 m^2 s in the tank
    (1 m^2 s at sea), and the termination charge on the step that reaches the floor.

    ## Starting State

    At the surface, at rest, neutrally ballasted, pump off.

    ## Episode End

    * Termination: the depth reaches ``episode.crush_depth`` (the tank floor, 2.5 m; 100 m at
      sea), or the physics went non-finite (see ``on_non_finite``).
    * Truncation: ``episode.max_time`` (300 s in the tank; 1200 s at sea, registered as
      ``VBSBuoySea-v1``); the environment truncates itself from its parameters.

    ## Starting target

    As VBSHover: fixed, drawn per episode, or ``reset(options={"target_depth": d})``.

    ## Info

    As VBSHover: ``depth``, ``heave_velocity``, ``pitch`` and ``pitch_rate`` (0),
    ``ballast`` and ``pump_flow`` (arrays of one value), ``step_energy``, ``depth_error``,
    ``vector_reward``, ``reward_weights``, ``reward_termination``, ``arrived`` and
    ``payload_released``.

    ## Arguments

    ```python
    import gymnasium as gym
    env = gym.make("vbs_gym:VBSBuoy-v1")            # tank test
    env = gym.make("vbs_gym:VBSBuoySea-v1")         # at sea (sea=True)
    ```

    * ``sea``: ``False`` (the tank test, default) or ``True`` (at sea).
{args}
    ## Version History

    * v1: the objectives' reward of VBSHover-v1 (arrival time, hover squared error, energy;
      ``mo-vbs-buoy-v1`` returns the vector); dynamics and observations as v0.
    * v0 (deprecated, built as v1 with a ``DeprecationWarning``): initial version (vbs-gym
      0.1.0; ``VBSBuoySea-v0`` is ``sea=True``). Since then,
      within v0 (the next release): the default physics step is 0.0625 s (the old 0.1 s left
      1.5e-3 m of error under full-flow bang-bang in the tank), goal-conditioned resets
      (``options={"target_depth": ...}``), unknown reset options refused, the episode length
      follows ``episode.max_time`` through ``gym.make``; the termination cost, the learning
      entries of the observation (9 entries, against 5), ``action_mode``,
      ``setpoint_exponent`` and ``start_depth`` (exploring starts, off by default).
"""

    _vehicle = "buoy"
    _env_name = "VBSBuoy-v1"
    _KWARGS = _config.option_names(_config.BuoyOptions)

    def __init__(self, **options: Unpack[_config.BuoyOptions]) -> None:
        self._setup(options)


VBSHoverEnv.__doc__ = VBSHoverEnv.__doc__.replace("{args}", _COMMON_ARGS + "\n" + _ERRORS)
VBSBuoyEnv.__doc__ = VBSBuoyEnv.__doc__.replace("{args}", _COMMON_ARGS + "\n" + _ERRORS)
