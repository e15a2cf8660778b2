"""Type stubs of the compiled extension ``vbs_gym._core`` (PyO3 bindings of env-core)."""

from collections.abc import Sequence
from typing import Any, final

import numpy as np
import numpy.typing as npt
import gymnasium.error

__all__ = [
    "VBSGymError",
    "ParameterError",
    "ActionError",
    "ShapeError",
    "OptionError",
    "SnapshotError",
    "ResetNeeded",
    "NonFinitePhysicsError",
    "ConcurrentUseError",
    "DTypeError",
    "UnknownArgumentError",
    "EXCEPTIONS",
    "BatchEnv",
    "default_params",
    "resolve_params",
    "linearize",
    "rust_throughput",
    "observation_scales",
    "objective_params",
    "observation_names",
    "AUV_OBS_DIM",
    "BUOY_OBS_DIM",
    "AUV_OBS_NAMES",
    "BUOY_OBS_NAMES",
    "INFO_KEYS",
    "PER_TANK_KEYS",
    "PER_OBJECTIVE_KEYS",
    "OBJECTIVE_NAMES",
    "OBJECTIVE_UNITS",
    "__version__",
    "lqg_estimator",
    "care",
    "dare",
    "lqr",
    "dlqr",
    "lqe",
    "dlqe",
    "c2d",
    "lqr_design",
    "BaselinePolicy",
    "PAPER_Q",
    "PAPER_R",
    "DEFAULT_PROCESS_NOISE",
]

__version__: str
#: The exception classes' names, the root first (errors.rs writes the tree once).
EXCEPTIONS: tuple[str, ...]
AUV_OBS_DIM: int
BUOY_OBS_DIM: int
#: The info keys of every step (and reset), in order.
INFO_KEYS: tuple[str, ...]
#: The info keys holding one value per tank.
PER_TANK_KEYS: tuple[str, ...]
#: The info keys holding one value per objective.
PER_OBJECTIVE_KEYS: tuple[str, ...]
#: The objectives, in the order of the vector reward and the weights, and their SI units.
OBJECTIVE_NAMES: tuple[str, ...]
OBJECTIVE_UNITS: tuple[str, ...]
#: The observation's entries, in order, for the AUV and for the buoy.
AUV_OBS_NAMES: tuple[str, ...]
BUOY_OBS_NAMES: tuple[str, ...]

class VBSGymError(Exception): ...
class ParameterError(VBSGymError, ValueError): ...
class ActionError(VBSGymError, ValueError): ...
class ShapeError(VBSGymError, ValueError): ...
class OptionError(VBSGymError, ValueError): ...
class SnapshotError(VBSGymError, ValueError): ...
class ResetNeeded(VBSGymError, gymnasium.error.ResetNeeded, RuntimeError): ...
class NonFinitePhysicsError(VBSGymError, RuntimeError): ...
class ConcurrentUseError(VBSGymError, RuntimeError): ...
class DTypeError(VBSGymError, TypeError): ...
class UnknownArgumentError(VBSGymError, TypeError): ...

_Actions = npt.NDArray[np.float32] | npt.NDArray[np.float64] | Sequence[float] | Sequence[Sequence[float]]
_Mask = npt.NDArray[np.bool_] | Sequence[bool]
_Info = dict[str, npt.NDArray[np.float64]]
_Obs = npt.NDArray[np.float32]
_Reward = npt.NDArray[np.float64]
_Flags = npt.NDArray[np.bool_]
# (obs, reward, terminated, truncated, info) of a step.
_StepResult = tuple[_Obs, _Reward, _Flags, _Flags, _Info]

@final
class BatchEnv:
    """N environments stepped together by the Rust core.

    A call made while another thread is inside a method of the same batch raises
    ConcurrentUseError (and changes nothing); separate batches step in parallel.
    """

    def __new__(
        cls,
        params_json: str | None = None,
        *,
        base: str = "auv",
        num_envs: int = 1,
        seed: int = 0,
        threads: int = 1,
    ) -> BatchEnv: ...
    @property
    def num_envs(self) -> int: ...
    @property
    def obs_dim(self) -> int: ...
    @property
    def tanks(self) -> int: ...
    @property
    def vehicle(self) -> str: ...
    @property
    def threads(self) -> int: ...
    @threads.setter
    def threads(self, threads: int) -> None: ...
    @property
    def params_json(self) -> str: ...
    def reset(
        self,
        mask: _Mask | None = None,
        seeds: Sequence[int | None] | None = None,
        target_depths: Sequence[float | None] | None = None,
        weights: Sequence[Sequence[float] | None] | None = None,
    ) -> tuple[npt.NDArray[np.float32], _Info]: ...
    def step(self, actions: _Actions, active: _Mask | None = None) -> _StepResult: ...
    def step_autoreset(
        self, actions: _Actions, reset: _Mask, out: _StepResult | None = None
    ) -> tuple[_Obs, _Reward, _Flags, _Flags, _Info, _Flags]:
        """Gymnasium's next-step autoreset in one call: the environments where ``reset`` is set
        start a new episode (their actions ignored), the others step. Returns ``(obs, reward,
        terminated, truncated, info, faults)``; the same bits as ``step(actions, ~reset)`` then
        ``reset(reset)``. ``out``: the first five items of an earlier call, overwritten in place
        and returned again (no allocation), or None for fresh arrays."""
        ...
    def faults(self) -> npt.NDArray[np.bool_]: ...
    def observations(self) -> npt.NDArray[np.float32]: ...
    def state(self, i: int) -> npt.NDArray[np.float64]: ...
    def set_state(self, i: int, state: Sequence[float]) -> None: ...
    def target_depths(self) -> npt.NDArray[np.float64]: ...
    def times(self) -> npt.NDArray[np.float64]: ...
    def episode_energies(self) -> npt.NDArray[np.float64]: ...
    def snapshot(self) -> str: ...
    @staticmethod
    def restore(snapshot: str) -> BatchEnv: ...
    def __reduce__(self) -> tuple[Any, tuple[str]]: ...
    def __copy__(self) -> BatchEnv: ...
    def __deepcopy__(self, memo: Any) -> BatchEnv: ...

def default_params(base: str = "auv") -> str: ...
def objective_params(params_json: str | None = None, base: str = "auv") -> dict[str, Any]:
    """The objectives: ``scales``, ``bounds`` (largest per-step cost on a surviving step) and
    ``termination_costs``, each a list in ``OBJECTIVE_NAMES`` order in SI units, and
    ``weights``, ``arrival_band`` (m), ``observed_weights`` (preference-conditioned)."""
    ...

def lqg_estimator(params_json: str | None = None, base: str = "auv", r: Sequence[float] | None = None) -> str:
    """The LQG's design (R = ``r``, the paper's Q, the default Kalman filter) as the parameters'
    ``estimator``, JSON text: what the residual action mode and the estimate observation run."""
    ...

def observation_names(params_json: str | None = None, base: str = "auv") -> list[str]:
    """The observation's entry names in row order (the weights last when preference-conditioned)."""
    ...

def observation_scales(params_json: str | None = None, base: str = "auv") -> dict[str, float]:
    """Observation entry name -> the divisor the env applies to it (SI units), from the
    parameters over the defaults of ``base``."""
    ...
def resolve_params(params_json: str | None = None, base: str = "auv") -> str: ...
def linearize(
    params_json: str | None = None, target_depth: float = 60.0, base: str = "auv"
) -> tuple[npt.NDArray[np.float64], npt.NDArray[np.float64]]: ...
def rust_throughput(
    num_envs: int,
    steps: int,
    threads: int = 1,
    repeats: int = 1,
    params_json: str | None = None,
    base: str = "auv",
) -> tuple[list[float], str]: ...

# -- the baselines (baselines crate): Riccati solvers, the paper's designs, batched policies --

_Matrix = npt.NDArray[np.float64]
_ArrayIn = npt.ArrayLike

#: The paper's LQR weights (eq. 38): Q's diagonal (6) and R's (2).
PAPER_Q: list[float]
PAPER_R: list[float]
#: The Kalman filter's default process noise intensities (6).
DEFAULT_PROCESS_NOISE: list[float]

def care(a: _ArrayIn, b: _ArrayIn, q: _ArrayIn, r: _ArrayIn) -> _Matrix:
    """Stabilising solution X of A'X + XA - XBR^-1B'X + Q = 0."""
    ...

def dare(a: _ArrayIn, b: _ArrayIn, q: _ArrayIn, r: _ArrayIn) -> _Matrix:
    """Stabilising solution X of X = A'XA - A'XB(R + B'XB)^-1B'XA + Q."""
    ...

def lqr(a: _ArrayIn, b: _ArrayIn, q: _ArrayIn, r: _ArrayIn) -> tuple[_Matrix, _Matrix]:
    """python-control's ``lqr(A, B, Q, R)``: (K, X)."""
    ...

def dlqr(a: _ArrayIn, b: _ArrayIn, q: _ArrayIn, r: _ArrayIn) -> tuple[_Matrix, _Matrix]:
    """python-control's ``dlqr(A, B, Q, R)``: (K, X)."""
    ...

def lqe(a: _ArrayIn, g: _ArrayIn, c: _ArrayIn, qn: _ArrayIn, rn: _ArrayIn) -> tuple[_Matrix, _Matrix]:
    """python-control's ``lqe(A, G, C, QN, RN)``: (L, P)."""
    ...

def dlqe(a: _ArrayIn, g: _ArrayIn, c: _ArrayIn, qn: _ArrayIn, rn: _ArrayIn) -> tuple[_Matrix, _Matrix]:
    """python-control's ``dlqe(A, G, C, QN, RN)``: (L, P), L the predictor gain."""
    ...

def c2d(a: _ArrayIn, b: _ArrayIn, t: float) -> tuple[_Matrix, _Matrix]:
    """Zero-order hold at period ``t`` (s): (A_d, B_d)."""
    ...

def lqr_design(
    params_json: str | None = None,
    target_depth: float | None = None,
    q: Sequence[float] | None = None,
    r: Sequence[float] | None = None,
    control_period: float | None = None,
    base: str = "auv",
) -> dict[str, Any]:
    """The paper's LQR design (or other diagonal weights) as a dict of arrays."""
    ...

@final
class BaselinePolicy:
    """A classical controller over a batch ("lqr", "lqg" or "pid"), run in Rust."""

    def __new__(
        cls,
        kind: str,
        num_envs: int = 1,
        params_json: str | None = None,
        target_depth: float | None = None,
        mode: str = "digital",
        q: Sequence[float] | None = None,
        r: Sequence[float] | None = None,
        process_noise: Sequence[float] | None = None,
        measurement_noise: Sequence[float] | None = None,
        pid: dict[str, float] | None = None,
        base: str = "auv",
    ) -> BaselinePolicy: ...
    @property
    def kind(self) -> str: ...
    @property
    def num_envs(self) -> int: ...
    def act(self, obs: npt.NDArray[np.float32]) -> npt.NDArray[np.float64]:
        """Pump commands (n, tanks) for the observations (n, obs entries), float32."""
        ...
    def reset(self, mask: Sequence[bool] | None = None) -> None: ...
    def design(self) -> dict[str, Any] | None:
        """The LQR design (dict of arrays); None for the PID."""
        ...
    def kalman(self) -> dict[str, Any] | None:
        """The Kalman filter design of the LQG (dict of arrays); None otherwise."""
        ...
    def gain(self) -> _Matrix | None:
        """The applied 2x6 gain (LQR, LQG); None for the PID."""
        ...
    def pid_gains(self) -> dict[str, float] | None:
        """The PID gains as a dict; None otherwise."""
        ...
