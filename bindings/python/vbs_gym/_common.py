"""Pieces shared by the single and the vector environments."""

from __future__ import annotations

from collections.abc import Sequence
from typing import Any

import numpy as np
from gymnasium import spaces

from . import _config, _core
from ._config import EnvConfig

#: Keys of every step's (and reset's) info, in this order (the core's list).
INFO_KEYS = _core.INFO_KEYS
#: Keys holding one value per tank.
PER_TANK = _core.PER_TANK_KEYS
#: Keys holding one value per objective.
PER_OBJECTIVE = _core.PER_OBJECTIVE_KEYS
#: Keys holding an array per environment (per tank or per objective).
PER_ROW = PER_TANK + PER_OBJECTIVE

RENDER_FPS = 30
UINT63 = 2**63 - 1


class History:
    """The last ``k`` observation rows of each of ``n`` environments, oldest first, flattened
    per row (``obs_history``); a restarted environment's history is its first row, k times
    (Gymnasium's FrameStackObservation pads the same way)."""

    def __init__(self, n: int, dim: int, k: int):
        self.rows = np.zeros((n, k, dim), dtype=np.float32)

    def restart(self, obs: np.ndarray, mask: np.ndarray) -> np.ndarray:
        self.rows[mask] = obs[mask][:, None, :]
        return self.view()

    def push(self, obs: np.ndarray, restarted: np.ndarray | None = None) -> np.ndarray:
        self.rows[:, :-1] = self.rows[:, 1:]
        self.rows[:, -1] = obs
        if restarted is not None and restarted.any():
            self.rows[restarted] = obs[restarted][:, None, :]
        return self.view()

    def view(self) -> np.ndarray:
        return self.rows.reshape(self.rows.shape[0], -1)


def spaces_for(config: EnvConfig) -> tuple[spaces.Box, spaces.Box]:
    """(observation space, action space) of one environment."""
    dim = len(config.obs_names)
    obs = spaces.Box(low=-1.0, high=1.0, shape=(dim,), dtype=np.float32)
    # What a policy trained on these observations depends on, carried by the space into every
    # model that pickles it (SB3's model.save): see _config.policy_keywords.
    obs.vbs_env_kwargs = _config.policy_keywords(config)  # type: ignore[attr-defined]
    act = spaces.Box(low=-1.0, high=1.0, shape=(config.tanks,), dtype=np.float32)
    return obs, act


_ROW_TEMPLATE = dict.fromkeys(INFO_KEYS)


def info_row(info: dict[str, np.ndarray], i: int, keys: Sequence[str] = INFO_KEYS) -> dict[str, Any]:
    """Environment i's info from the batch's info arrays (``keys``, all by default): floats, and
    arrays per tank or per objective."""
    out: dict[str, Any] = {}
    for k in keys:
        v = info[k]
        out[k] = v[i].copy() if k in PER_ROW else float(v[i])
    return out


def info_rows(info: dict[str, np.ndarray], keys: Sequence[str] = INFO_KEYS) -> list[dict[str, Any]]:
    """Every environment's info (``[info_row(info, i, keys) for i in range(n)]``, the same values
    and types), built column by column: SB3 wants one dict per environment per step, and this is
    several times quicker than indexing the arrays environment by environment."""
    n = len(info[INFO_KEYS[0]])
    # Copies of a dict that has every key already: no dict grows key by key (1.4x quicker at
    # 4096 environments than dict(zip(keys, row)) per row).
    template = _ROW_TEMPLATE if tuple(keys) == tuple(INFO_KEYS) else dict.fromkeys(keys)
    rows = [template.copy() for _ in range(n)]
    for k in keys:
        column = list(info[k].copy()) if k in PER_ROW else info[k].tolist()
        for row, value in zip(rows, column):
            row[k] = value
    return rows


def make_renderer(config: EnvConfig):
    """The renderer of an environment, drawing the vehicle its parameters describe."""
    from .render import Renderer

    return Renderer(config.vehicle, config.render_mode, render_fps=RENDER_FPS, params=config.params)


def frame(config: EnvConfig, core: _core.BatchEnv, last_info: dict[str, np.ndarray], i: int) -> dict[str, Any]:
    """The frame dict that render.Renderer.draw takes, for environment i of `core`."""
    p = config.params
    state = core.state(i)
    target = float(core.target_depths()[i])
    pyc = p["water"]["pycnocline"]
    tanks = config.tanks
    return {
        "time": float(core.times()[i]),
        "depth": float(state[3]),
        "pitch": float(state[2]),
        "target_depth": target,
        "crush_depth": float(p["episode"]["crush_depth"]),
        "ballast": [float(x) for x in state[4 : 4 + tanks]],
        "pump_flow": [float(x) for x in last_info["pump_flow"][i]],
        "tank_capacity": float(p["vbs"]["tank_capacity"]),
        "max_flow": float(p["vbs"]["max_flow"]),
        "energy": float(core.episode_energies()[i]),
        "depth_error": float(state[3] - target),
        "pycnocline": (
            {
                "density_jump": float(pyc["density_jump"]),
                "center_depth": float(pyc["center_depth"]),
                "thickness": float(pyc["thickness"]),
            }
            if pyc["enabled"]
            else None
        ),
    }


def draw_seed(rng: np.random.Generator) -> int:
    return int(rng.integers(0, UINT63))
