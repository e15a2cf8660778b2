"""Type stubs of the compiled extension ``vbs_gym._core`` (PyO3 bindings of env-core)."""

from collections.abc import Sequence
from typing import Any

import numpy as np
import numpy.typing as npt

__version__: str
AUV_OBS_DIM: int
BUOY_OBS_DIM: int
#: The info keys of every step (and reset), in order.
INFO_KEYS: tuple[str, ...]
#: The info keys holding one value per tank.
PER_TANK_KEYS: tuple[str, ...]
#: The observation's entries, in order, for the AUV and for the buoy.
AUV_OBS_NAMES: tuple[str, ...]
BUOY_OBS_NAMES: tuple[str, ...]

class VBSGymError(Exception): ...
class ParameterError(VBSGymError, ValueError): ...
class ActionError(VBSGymError, ValueError): ...
class ShapeError(VBSGymError, ValueError): ...
class OptionError(VBSGymError, ValueError): ...
class SnapshotError(VBSGymError, ValueError): ...
class ResetNeeded(VBSGymError, RuntimeError): ...
class NonFinitePhysicsError(VBSGymError, RuntimeError): ...
class ConcurrentUseError(VBSGymError, RuntimeError): ...
class DTypeError(VBSGymError, TypeError): ...
class UnknownArgumentError(VBSGymError, TypeError): ...

_Actions = npt.NDArray[np.float32] | npt.NDArray[np.float64] | Sequence[float] | Sequence[Sequence[float]]
_Mask = npt.NDArray[np.bool_] | Sequence[bool]
_Info = dict[str, npt.NDArray[np.float64]]

class BatchEnv:
    """N environments stepped together by the Rust core.

    A call made while another thread is inside a method of the same batch raises
    ConcurrentUseError (and changes nothing); separate batches step in parallel.
    """

    def __init__(
        self,
        params_json: str | None = None,
        *,
        base: str = "auv",
        num_envs: int = 1,
        seed: int = 0,
        threads: int = 1,
    ) -> None: ...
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
    ) -> tuple[npt.NDArray[np.float32], _Info]: ...
    def step(
        self, actions: _Actions, active: _Mask | None = None
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        _Info,
    ]: ...
    def step_autoreset(
        self,
        actions: _Actions,
        reset: _Mask,
        out: tuple[
            npt.NDArray[np.float32], npt.NDArray[np.float64], npt.NDArray[np.bool_], npt.NDArray[np.bool_], _Info
        ]
        | None = None,
    ) -> tuple[
        npt.NDArray[np.float32],
        npt.NDArray[np.float64],
        npt.NDArray[np.bool_],
        npt.NDArray[np.bool_],
        _Info,
        npt.NDArray[np.bool_],
    ]:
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
def step_cost_bounds(params_json: str | None = None, base: str = "auv") -> list[float]:
    """The largest per-step value of each reward cost term, [depth, energy, pitch]."""
    ...

def termination_cost(params_json: str | None = None, base: str = "auv") -> float:
    """The cost charged on the step that terminates an episode."""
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
