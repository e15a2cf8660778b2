"""Diagnose an SB3 policy's hover: is its action a period-2 cycle?

    python agents/curves/trials/sac_action_change/action_cycle.py RUN_DIR [SETPOINT_EXPONENT]

RUN_DIR holds model.zip and vecnormalize.pkl (e.g. a run's best/). One nominal episode (seed
10000, 60 m, 1200 s, heave/trim set-points) with the sensor noise on and one with it off; over
the hover (t > 600 s) it prints the energy, the depth RMSE, the action's mean and standard
deviation, the standard deviation of its step-to-step change (about 1.4 x the first for white
noise, about 2 x for a period-2 cycle), the fraction of steps with each pump running and the
pump-flow sign reversals, and 20 steps of the actions.
"""

from __future__ import annotations

import pickle
import sys

import gymnasium as gym
import numpy as np
from stable_baselines3 import SAC

import vbs_gym  # noqa: F401  (registers VBSHover-v0)


def episode(model, stats, exponent: int, noise: bool, seed: int = 10000) -> np.ndarray:
    env = gym.make("VBSHover-v0", action_mode="heave_trim", setpoint_exponent=exponent, sensor_noise=noise)
    obs, _ = env.reset(seed=seed)
    actions, flows, depths, energy = [], [], [], 0.0
    for _ in range(1200):
        a, _ = model.predict(stats.normalize_obs(obs[None].astype(np.float32)), deterministic=True)
        obs, _, terminated, truncated, info = env.step(a[0])
        actions.append(a[0])
        flows.append(np.asarray(info["pump_flow"]).copy())
        depths.append(float(info["depth"]))
        energy += float(info["step_energy"])
        if terminated or truncated:
            break
    a, q, z = np.array(actions), np.array(flows), np.array(depths)
    h = slice(600, None)
    target = float(env.unwrapped.config.params["episode"]["target_depth"])
    print(f"noise {noise}: {len(a)} steps, {energy / 3600:.2f} Wh, hover RMSE {np.sqrt(np.mean((z[h] - target) ** 2)):.3f} m")
    print(f"  action mean {a[h].mean(0).round(3)}, std {a[h].std(0).round(3)}, change std {np.diff(a[h], axis=0).std(0).round(3)}")
    reversals = [int(np.sum(np.diff(np.sign(q[h][:, i])) != 0)) for i in range(q.shape[1])]
    print(f"  pumps running {(np.abs(q[h]) > 1e-6).mean(0).round(3)}, flow reversals {reversals}")
    return a


def main() -> None:
    run = sys.argv[1]
    exponent = int(sys.argv[2]) if len(sys.argv) > 2 else 3
    model = SAC.load(f"{run}/model.zip", device="cpu", custom_objects={"n_steps": 1})
    with open(f"{run}/vecnormalize.pkl", "rb") as f:
        stats = pickle.load(f)
    a = episode(model, stats, exponent, True)
    episode(model, stats, exponent, False)
    print("  heave action, t = 700-719 s:", a[700:720, 0].round(2))
    print("  trim action,  t = 700-719 s:", a[700:720, 1].round(2))


if __name__ == "__main__":
    main()
