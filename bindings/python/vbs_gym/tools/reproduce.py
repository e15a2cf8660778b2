"""``vbs-gym reproduce``: re-run the paper's experiments in our plant, write docs/reproduction/.

Experiments (Tiwari and Sharma; docs/model.md section 9):

- Figs. 9-11, AUV open loop: both tanks filled equally to a total of 1.5 / 2.0 / 2.5 kg at a
  total of 5 kg/min (each pump at half its 5 kg/min), then held; the fill times and the
  terminal sinking speeds.
- Fig. 13, AUV closed loop: the paper's LQR (eq. 38) to 60 m for tank capacities 1.5 / 2.0 /
  2.5 kg, noise-free: the digital LQR at the env's 1 s control period (the baseline), and the
  paper's continuous gain at a 0.1 s control period (the paper's own design, for reference).
- Figs. 14-15 and Table 3: pitch, heave and depth for z_G = 0.010 / 0.015 / 0.020 m under a
  constant trim moment that the controller does not know (the paper does not give its trim:
  we use one round value, :data:`TRIM_MOMENT`, not tuned to the paper's numbers).
- Figs. 5-6, the stand-alone VBS: open-loop sinking at sea for 1.5 / 2.0 / 2.5 kg (Fig. 5),
  and the fresh-water tank test with 0.5 kg, sinking to 2.0 m and rising (Fig. 6).

Every run is noise-free (the paper's simulations have no sensor model).
"""

from __future__ import annotations

import argparse
import math
import os
from typing import Any

import gymnasium as gym
import numpy as np

from .. import _config

HELP = "re-run the paper's experiments and write docs/reproduction/"

#: Trim moment (N m, nose-up positive) of the pitch study: a 0.5 kg trim error 1 m from the
#: centre of buoyancy. A round value chosen before looking at the results, not tuned.
TRIM_MOMENT = 0.5 * 9.81 * 1.0
CAPACITIES = (1.5, 2.0, 2.5)
CG_Z = (0.010, 0.015, 0.020)

PAPER = {
    "fill_time_s": {2.5: 30.0, 1.5: 18.0},
    "terminal_speed_mps": {1.5: 0.20, 2.0: 0.23, 2.5: 0.27},
    "overshoot_m": 1.5,
    "final_pitch_deg": {0.010: 13.0, 0.020: 6.5},
    "table3_depth_m": {0.010: 0.76, 0.015: 0.55, 0.020: 0.36},
    "table3_heave_mps": {0.010: 0.004, 0.015: 0.003, 0.020: 0.002},
}


def _run(env_id: str, kwargs: dict, controller, steps: int) -> dict[str, np.ndarray]:
    """Step one environment under ``controller(k, obs, info) -> action``; traces."""
    # max_episode_steps explicitly: the registered default (in steps) would cut a run at a
    # shorter control period short.
    env = gym.make_vec(env_id, num_envs=1, max_episode_steps=steps, **kwargs)
    try:
        obs, info = env.reset(seed=0)
        period = env.config.control_period
        keys = ("depth", "heave_velocity", "pitch", "ballast", "pump_flow", "step_energy")
        out: dict[str, list] = {k: [] for k in keys}
        out["action"] = []
        last = {k: np.asarray(v)[0] for k, v in info.items() if k in keys}
        for k in range(steps):
            a = np.asarray(controller(k, obs[0], last), dtype=np.float32).reshape(1, -1)
            obs, _, term, trunc, info = env.step(a)
            last = {key: np.asarray(v)[0] for key, v in info.items() if key in keys}
            for key in keys:
                out[key].append(np.array(last[key], dtype=float))
            out["action"].append(a[0].astype(float))
            if term[0] or trunc[0]:
                break
    finally:
        env.close()
    res = {k: np.array(v) for k, v in out.items()}
    res["time"] = (np.arange(len(res["depth"])) + 1) * period
    return res


# --- AUV open loop (Figs. 9-11) ---------------------------------------------------------------


def auv_open_loop(total: float, seconds: float) -> dict[str, Any]:
    params = {
        "timing": {"control_period": 0.1, "physics_step": 0.1},
        "episode": {"crush_depth": 1000.0, "max_time": seconds, "target_depth": 60.0},
    }
    kw = {"params": params, "sensor_noise": False}
    half = total / 2.0

    def fill(k, obs, info):
        b = np.asarray(info.get("ballast", [0.0, 0.0]), dtype=float)
        return [0.5 if b[0] < half - 1e-9 else 0.0, 0.5 if b[1] < half - 1e-9 else 0.0]

    # The command stops within one 0.1 s step of the goal; the last step is trimmed by the
    # tank-limited flow only at capacity, so fill with the exact remaining fraction instead.
    max_flow = 5.0 / 60.0

    def fill_exact(k, obs, info):
        b = np.asarray(info.get("ballast", [0.0, 0.0]), dtype=float)
        cmd = []
        for j in range(2):
            left = half - b[j]
            cmd.append(0.0 if left <= 1e-6 else min(0.5, left / (max_flow * 0.1)))
        return cmd

    del fill
    tr = _run("vbs_gym:VBSHover-v1", kw, fill_exact, int(round(seconds / 0.1)))
    tot = tr["ballast"].sum(axis=1)
    reached = np.flatnonzero(tot >= total - 1e-3)
    t_fill = float(tr["time"][reached[0]]) if reached.size else math.nan
    w = tr["heave_velocity"]
    return {"trace": tr, "fill_time_s": t_fill, "terminal_speed_mps": float(w[-1]), "total": total}


# --- AUV closed loop (Figs. 13-15, Table 3) --------------------------------------------------


def auv_closed_loop(plant: dict, design: dict, mode: str, period: float, seconds: float) -> dict[str, Any]:
    from ..baselines import LQR

    timing = {"timing": {"control_period": period, "physics_step": 0.1}, "episode": {"max_time": seconds}}
    plant = _config.merge_params(plant, timing)
    design = _config.merge_params(design, timing)
    pol = LQR(params=design, sensor_noise=False, mode=mode)
    tr = _run(
        "vbs_gym:VBSHover-v1",
        {"params": plant, "sensor_noise": False},
        lambda k, obs, info: pol(obs),
        int(round(seconds / period)),
    )
    z = tr["depth"]
    target = 60.0
    tail = tr["time"] >= tr["time"][-1] - 200.0
    outside = np.flatnonzero(np.abs(z - target) > 0.5)
    settle = float(tr["time"][outside[-1] + 1]) if outside.size and outside[-1] + 1 < z.size else math.nan
    if outside.size == 0:
        settle = 0.0
    a = tr["action"]
    rev = 0
    for j in range(2):
        s = np.sign(a[:, j])
        s = s[s != 0]
        rev += int(np.sum(s[1:] != s[:-1]))
    return {
        "trace": tr,
        "overshoot_m": float(max(0.0, z.max() - target)),
        "max_depth_m": float(z.max()),
        "settling_time_s": settle,
        "steady_depth_error_m": float(np.mean(z[tail] - target)),
        "steady_heave_mps": float(np.mean(np.abs(tr["heave_velocity"][tail]))),
        "max_sink_speed_mps": float(tr["heave_velocity"].max()),
        "final_pitch_deg": float(np.degrees(np.mean(tr["pitch"][tail]))),
        "energy_wh": float(tr["step_energy"].sum() / 3600.0),
        "pump_reversals": rev,
    }


# --- stand-alone VBS (Figs. 5-6) -------------------------------------------------------------


def buoy_open_loop(excess: float, seconds: float) -> dict[str, Any]:
    params = {
        "timing": {"control_period": 0.1, "physics_step": 0.1},
        "episode": {"crush_depth": 1000.0, "max_time": seconds, "target_depth": 60.0},
    }
    max_flow = 5.0 / 60.0

    def fill(k, obs, info):
        b = float(np.asarray(info.get("ballast", [0.0]), dtype=float).reshape(-1)[0])
        left = excess - b
        return [0.0 if left <= 1e-6 else min(1.0, left / (max_flow * 0.1))]

    tr = _run("vbs_gym:VBSBuoy-v1", {"params": params, "sensor_noise": False, "sea": True}, fill, int(round(seconds / 0.1)))
    p = _config.resolve("reproduce", "buoy", sea=True).params
    b = p["buoy"]
    rho = p["water"]["density"]
    theory = math.sqrt(2 * excess * p["water"]["gravity"] / (b["drag_coefficient"] * rho * b["projected_area"]))
    return {"trace": tr, "terminal_speed_mps": float(tr["heave_velocity"][-1]), "theory_mps": theory, "excess": excess}


def _tank_run(excess: float, turn_depth: float, seconds: float, crush: float | None = None) -> dict[str, np.ndarray]:
    params: dict[str, Any] = {"timing": {"control_period": 0.1, "physics_step": 0.1}, "episode": {"max_time": seconds}}
    if crush is not None:
        params["episode"]["crush_depth"] = crush
    max_flow = 5.0 / 60.0
    state = {"rising": False}

    def ctl(k, obs, info):
        z = float(np.asarray(info.get("depth", 0.0)).reshape(-1)[0])
        b = float(np.asarray(info.get("ballast", [0.0]), dtype=float).reshape(-1)[0])
        if z >= turn_depth:
            state["rising"] = True
        goal = -excess if state["rising"] else excess
        left = goal - b
        if abs(left) <= 1e-6:
            return [0.0]
        return [float(np.clip(left / (max_flow * 0.1), -1.0, 1.0))]

    return _run("vbs_gym:VBSBuoy-v1", {"params": params, "sensor_noise": False}, ctl, int(round(seconds / 0.1)))


def buoy_tank_test(excess: float = 0.5, turn_depth: float = 2.0, seconds: float = 60.0) -> dict[str, Any]:
    """The paper's tank test in fresh water: flood ``excess`` kg and, once at ``turn_depth``, expel
    to -``excess``. Run in a 10 m deep tank (the paper's is 2.5 m) to see how far past the
    turn the vehicle goes."""
    turn = turn_depth
    tr = _tank_run(excess, turn, seconds, crush=10.0)
    z, t = tr["depth"], tr["time"]

    def first(cond):
        i = np.flatnonzero(cond)
        return float(t[i[0]]) if i.size else math.nan

    t_deep = float(t[int(np.argmax(z))])
    after = t > t_deep
    return {
        "trace": tr,
        "turn_depth_m": turn,
        "start_sinking_s": first(z >= 0.01),
        "t_0p5_m_s": first(z >= 0.5),
        "t_1p5_m_s": first(z >= 1.5),
        "t_deepest_s": t_deep,
        "max_depth_m": float(z.max()),
        "t_surface_s": first(after & (z <= 0.0)),
    }


# --- driver ----------------------------------------------------------------------------------


def _fmt(x: Any, nd: int = 2) -> str:
    if x is None or (isinstance(x, float) and not math.isfinite(x)):
        return "-"
    return f"{x:.{nd}f}"


def reproduce(out: str | os.PathLike = "docs/reproduction", horizon: float | None = None) -> list[str]:
    """Run everything, write the PNG plots and README.md into ``out``; the written paths.
    ``horizon`` shortens the closed-loop runs (s) and the open-loop ones proportionally (for tests)."""
    from matplotlib.backends.backend_agg import FigureCanvasAgg
    from matplotlib.figure import Figure

    out = os.fspath(out)
    os.makedirs(out, exist_ok=True)
    closed = 1200.0 if horizon is None else float(horizon)
    opened = 300.0 if horizon is None else max(40.0, min(300.0, float(horizon)))
    written: list[str] = []

    def subplots(*grid, figsize):
        # A Figure on its own Agg canvas: pyplot and matplotlib's global backend stay untouched.
        fig = Figure(figsize=figsize)
        FigureCanvasAgg(fig)
        return fig, fig.subplots(*grid)

    def save(fig, name):
        path = os.path.join(out, name)
        fig.tight_layout()
        fig.savefig(path, dpi=110)
        written.append(path)

    # Figs. 9-11.
    ol = {c: auv_open_loop(c, opened) for c in CAPACITIES}
    fig, axes = subplots(1, 3, figsize=(13, 3.8))
    for c, r in ol.items():
        tr = r["trace"]
        axes[0].plot(tr["time"], tr["ballast"].sum(axis=1), label=f"{c} kg")
        axes[1].plot(tr["time"], tr["heave_velocity"], label=f"{c} kg")
        axes[2].plot(tr["time"], tr["depth"], label=f"{c} kg")
    for c, v in PAPER["terminal_speed_mps"].items():
        axes[1].axhline(v, ls=":", lw=0.8, color="k")
    axes[0].set(xlabel="time (s)", ylabel="ballast added, both tanks (kg)", title="Fig. 9: fill at 5 kg/min", xlim=(0, 60))
    axes[1].set(xlabel="time (s)", ylabel="heave velocity (m/s)", title="Fig. 10A/11A (dotted: paper's speeds)")
    axes[2].set(xlabel="time (s)", ylabel="depth (m)", title="Fig. 10B/11B")
    axes[2].invert_yaxis()
    for ax in axes:
        ax.legend()
        ax.grid(alpha=0.3)
    save(fig, "fig09-11_open_loop.png")

    # Fig. 13: capacities, digital LQR at 1 s and the paper's continuous gain at 0.1 s.
    cl: dict[tuple[str, float], dict] = {}
    for c in CAPACITIES:
        p = {"vbs": {"tank_capacity": c}}
        cl[("digital", c)] = auv_closed_loop(p, p, "digital", 1.0, closed)
        cl[("continuous", c)] = auv_closed_loop(p, p, "continuous", 0.1, closed)
    fig, axes = subplots(1, 2, figsize=(12, 4))
    for (mode, c), r in cl.items():
        tr = r["trace"]
        ls = "-" if mode == "digital" else "--"
        lab = f"{c} kg, {'digital LQR, T = 1 s' if mode == 'digital' else 'paper K, T = 0.1 s'}"
        axes[0].plot(tr["time"], tr["heave_velocity"], ls, label=lab)
        axes[1].plot(tr["time"], tr["depth"], ls, label=lab)
    axes[0].set(xlabel="time (s)", ylabel="heave velocity (m/s)", title="Fig. 13A: closed loop, LQR")
    axes[1].set(xlabel="time (s)", ylabel="depth (m)", title="Fig. 13B: target 60 m")
    axes[1].invert_yaxis()
    axes[1].legend(fontsize=7)
    for ax in axes:
        ax.grid(alpha=0.3)
    save(fig, "fig13_closed_loop_capacity.png")

    # Figs. 14-15, Table 3: z_G under an unknown trim moment, capacity 2.5 kg.
    zg: dict[float, dict] = {}
    for g in CG_Z:
        plant = {"mass": {"cg_z": g, "trim_moment": TRIM_MOMENT}}
        design = {"mass": {"cg_z": g}}
        zg[g] = auv_closed_loop(plant, design, "digital", 1.0, closed)
    fig, axes = subplots(1, 3, figsize=(14, 3.8))
    for g, r in zg.items():
        tr = r["trace"]
        axes[0].plot(tr["time"], np.degrees(tr["pitch"]), label=f"z_G = {g:.3f} m")
        axes[1].plot(tr["time"], tr["heave_velocity"], label=f"z_G = {g:.3f} m")
        axes[2].plot(tr["time"], tr["depth"], label=f"z_G = {g:.3f} m")
    axes[0].set(xlabel="time (s)", ylabel="pitch (deg)", title=f"Fig. 14C: pitch, trim {TRIM_MOMENT:.2f} N m")
    axes[1].set(xlabel="time (s)", ylabel="heave velocity (m/s)", title="Fig. 15A")
    axes[2].set(xlabel="time (s)", ylabel="depth (m)", title="Fig. 15B")
    axes[2].invert_yaxis()
    for ax in axes:
        ax.legend()
        ax.grid(alpha=0.3)
    save(fig, "fig14-15_pitch_cg.png")

    # Fig. 14A/B: pitch for the three capacities at z_G = 0.015 (same trim).
    cap_pitch = {}
    for c in CAPACITIES:
        plant = {"vbs": {"tank_capacity": c}, "mass": {"trim_moment": TRIM_MOMENT}}
        cap_pitch[c] = auv_closed_loop(plant, {"vbs": {"tank_capacity": c}}, "digital", 1.0, closed)
    fig, ax = subplots(figsize=(6, 3.8))
    for c, r in cap_pitch.items():
        ax.plot(r["trace"]["time"], np.degrees(r["trace"]["pitch"]), label=f"{c} kg")
    ax.set(xlabel="time (s)", ylabel="pitch (deg)", title="Fig. 14A: pitch at z_G = 0.015 m, capacities")
    ax.legend()
    ax.grid(alpha=0.3)
    save(fig, "fig14a_pitch_capacity.png")

    # Figs. 5-6: the stand-alone VBS.
    bo = {c: buoy_open_loop(c, min(opened, 120.0)) for c in CAPACITIES}
    tank = buoy_tank_test()
    fig, axes = subplots(1, 3, figsize=(14, 3.8))
    for c, r in bo.items():
        tr = r["trace"]
        axes[0].plot(tr["time"], tr["heave_velocity"], label=f"{c} kg (theory {r['theory_mps']:.2f} m/s)")
        axes[1].plot(tr["time"], tr["depth"], label=f"{c} kg")
    tr = tank["trace"]
    axes[2].plot(tr["time"], tr["depth"], label="0.5 kg, fresh water")
    axes[0].set(xlabel="time (s)", ylabel="heave velocity (m/s)", title="Fig. 5A: stand-alone VBS at sea")
    axes[1].set(xlabel="time (s)", ylabel="depth (m)", title="Fig. 5B")
    axes[2].axhline(2.5, color="k", lw=0.8, ls="--")
    axes[2].set(xlabel="time (s)", ylabel="depth (m)", title="Fig. 6B: expel from 2.0 m (dashed: tank floor)")
    for ax in axes[1:]:
        ax.invert_yaxis()
    for ax in axes:
        ax.legend(fontsize=8)
        ax.grid(alpha=0.3)
    save(fig, "fig05-06_standalone_vbs.png")

    readme = os.path.join(out, "README.md")
    with open(readme, "w", encoding="utf-8") as f:
        f.write(_readme(ol, cl, zg, cap_pitch, bo, tank, closed, opened))
    written.append(readme)
    return written


def _pct(ours: float, paper: float) -> str:
    if not (math.isfinite(ours) and paper):
        return "-"
    return f"{100.0 * (ours - paper) / paper:+.0f} %"


def _readme(ol, cl, zg, cap_pitch, bo, tank, closed, opened) -> str:
    L: list[str] = []
    a = L.append
    a("# Reproduction of Tiwari and Sharma in the vbs-gym plant")
    a("")
    a("Generated by `vbs-gym reproduce` (`bindings/python/vbs_gym/tools/reproduce.py`); do not edit by hand.")
    a(f"Noise-free runs; closed loop {closed:.0f} s, open loop {opened:.0f} s. The plant is [docs/model.md](../model.md)'s;")
    a("the controller of the closed-loop runs is the paper's LQR (eq. 38) as the `lqr` baseline applies it:")
    a("the digital gain K_d = dlqr(A_d, B_d, Q T, R T) at the env's 1 s control period, and, for reference,")
    a("the paper's continuous gain K = lqr(A, B, Q, R) at a 0.1 s control period. Nothing here is tuned to")
    a("the paper's numbers.")
    a("")
    a("## Numbers beside the paper's")
    a("")
    a("| experiment | quantity | paper | ours | difference |")
    a("|---|---|---|---|---|")
    for c in (2.5, 1.5):
        a(f"| Fig. 9, fill at 5 kg/min | time to add {c} kg (s) | {PAPER['fill_time_s'][c]:.0f} | "
          f"{_fmt(ol[c]['fill_time_s'], 1)} | {_pct(ol[c]['fill_time_s'], PAPER['fill_time_s'][c])} |")
    a(f"| Fig. 9 | time to add 2.0 kg (s) | (24 at 5 kg/min) | {_fmt(ol[2.0]['fill_time_s'], 1)} | "
      f"{_pct(ol[2.0]['fill_time_s'], 24.0)} |")
    for c in CAPACITIES:
        a(f"| Fig. 10A, open loop | terminal sinking speed, {c} kg (m/s) | {PAPER['terminal_speed_mps'][c]:.2f} | "
          f"{_fmt(ol[c]['terminal_speed_mps'], 3)} | {_pct(ol[c]['terminal_speed_mps'], PAPER['terminal_speed_mps'][c])} |")
    for c in CAPACITIES:
        d, k = cl[("digital", c)], cl[("continuous", c)]
        a(f"| Fig. 13, LQR to 60 m, capacity {c} kg | overshoot (m), digital T = 1 s / paper K at 0.1 s | "
          f"about {PAPER['overshoot_m']:.1f} | {_fmt(d['overshoot_m'])} / {_fmt(k['overshoot_m'])} | |")
    for c in CAPACITIES:
        d, k = cl[("digital", c)], cl[("continuous", c)]
        a(f"| Fig. 13, capacity {c} kg | steady-state depth error (m), last 200 s | 0 (no noise) | "
          f"{_fmt(d['steady_depth_error_m'], 3)} / {_fmt(k['steady_depth_error_m'], 3)} | |")
    for c in CAPACITIES:
        d = cl[("digital", c)]
        a(f"| Fig. 13A, capacity {c} kg | largest sinking speed (m/s) | grows with capacity | "
          f"{_fmt(d['max_sink_speed_mps'], 3)} | |")
    for g in CG_Z:
        r = zg[g]
        paper = PAPER["final_pitch_deg"].get(g)
        a(f"| Fig. 14C, z_G = {g:.3f} m | final pitch (deg) | {'-' if paper is None else f'about {paper:g}'} | "
          f"{_fmt(r['final_pitch_deg'])} | {_pct(r['final_pitch_deg'], paper) if paper else ''} |")
    for g in CG_Z:
        r = zg[g]
        a(f"| Table 3, z_G = {g:.3f} m | steady-state depth error (m) | {PAPER['table3_depth_m'][g]:.2f} | "
          f"{_fmt(r['steady_depth_error_m'], 3)} | |")
    for g in CG_Z:
        r = zg[g]
        a(f"| Table 3, z_G = {g:.3f} m | steady-state heave velocity (m/s) | {PAPER['table3_heave_mps'][g]:.3f} | "
          f"{_fmt(r['steady_heave_mps'], 4)} | |")
    for c in CAPACITIES:
        r = bo[c]
        a(f"| Fig. 5A, stand-alone VBS at sea, {c} kg | terminal speed (m/s) | (plot only) | "
          f"{_fmt(r['terminal_speed_mps'], 3)} (formula {r['theory_mps']:.3f}) | |")
    a(f"| Fig. 6, tank test, 0.5 kg | time to start sinking (s) | about 2 | {_fmt(tank['start_sinking_s'], 1)} | |")
    a(f"| Fig. 6B | time to 0.5 m (s) | about 5 | {_fmt(tank['t_0p5_m_s'], 1)} | |")
    a(f"| Fig. 6B | time to 1.5 m (s) | about 9 | {_fmt(tank['t_1p5_m_s'], 1)} | |")
    a(f"| Fig. 6B | deepest point (m), reached at (s), pump reversed at {_fmt(tank['turn_depth_m'], 1)} m | "
      f"2.0 (tank 2.5 m deep) | {_fmt(tank['max_depth_m'])} at {_fmt(tank['t_deepest_s'], 1)} (in a 10 m tank) | |")
    a(f"| Fig. 6B | back at the surface (s) | (plot only) | {_fmt(tank['t_surface_s'], 1)} | |")
    a("")
    a("Other closed-loop figures (digital LQR at 1 s / paper K at 0.1 s):")
    a("")
    a("| capacity (kg) | settling time to 0.5 m (s) | pump energy (Wh) | pump reversals |")
    a("|---|---|---|---|")
    for c in CAPACITIES:
        d, k = cl[("digital", c)], cl[("continuous", c)]
        a(f"| {c} | {_fmt(d['settling_time_s'], 0)} / {_fmt(k['settling_time_s'], 0)} | "
          f"{_fmt(d['energy_wh'])} / {_fmt(k['energy_wh'])} | {d['pump_reversals']} / {k['pump_reversals']} |")
    a("")
    a(f"Fig. 14A (pitch for the three capacities at z_G = 0.015 m, trim {TRIM_MOMENT:.2f} N m): final pitch "
      + ", ".join(f"{c} kg: {_fmt(r['final_pitch_deg'])} deg" for c, r in cap_pitch.items()) + ".")
    a("")
    a("## The differences, one by one")
    a("")
    fills = [ol[c]["fill_time_s"] - c / (5.0 / 60.0) for c in CAPACITIES]
    span = f"{min(fills):.1f}" if abs(max(fills) - min(fills)) < 0.05 else f"{min(fills):.1f} to {max(fills):.1f}"
    a(f"- **Fill times (Fig. 9).** Ours take {span} s longer than total / (5 kg/min):")
    a("  the valve's 0.5 s switch before the first flow and the pump's slew from zero")
    a("  ([docs/model.md section 5](../model.md#5-variable-buoyancy-system)), which the paper's figure does not show.")
    v15 = PAPER["terminal_speed_mps"][1.5]
    law = {c: v15 * math.sqrt(c / 1.5) for c in CAPACITIES}
    a(f"- **Terminal sinking speeds (Fig. 10).** Ours follow the square-root law of a quadratic drag")
    a(f"  (from the paper's own {v15:.2f} m/s at 1.5 kg it predicts {law[2.0]:.3f} and {law[2.5]:.3f} m/s for 2.0 and")
    a(f"  2.5 kg); the paper's {PAPER['terminal_speed_mps'][2.5]:.2f} m/s at 2.5 kg lies above that law, so our")
    a(f"  2.5 kg speed is the one that differs most ({_pct(ol[2.5]['terminal_speed_mps'], PAPER['terminal_speed_mps'][2.5])}).")
    a("  [docs/model.md section 9](../model.md#9-what-the-paper-reports) asks for 7 %; the drag is the cross-flow integral over the Myring hull with")
    a("  C_D = 0.8, not fitted to these speeds.")
    d = {c: cl[("digital", c)] for c in CAPACITIES}
    k = {c: cl[("continuous", c)] for c in CAPACITIES}
    a(f"- **Closed-loop overshoot (Fig. 13).** Ours grows with the capacity ({', '.join(_fmt(d[c]['overshoot_m']) for c in CAPACITIES)} m")
    a(f"  for the digital LQR, {', '.join(_fmt(k[c]['overshoot_m']) for c in CAPACITIES)} m for the paper's gain at 0.1 s): a larger")
    a("  capacity dives faster and has more ballast to pump back at the pump's 5 kg/min, after the")
    a("  valve's 0.5 s switch and the slew, which the paper's plant does not have. The paper reports")
    a("  about 1.5 m and does not say how it sampled its continuous gain. No run goes below")
    a(f"  {max(r['max_depth_m'] for r in cl.values()):.2f} m, above the 65 m where the pump can no longer expel.")
    a("- **Steady state (Fig. 13).** Noise-free, ours settles with no steady-state error, as the paper")
    a("  says of Fig. 13. The paper's continuous gain applied every 0.1 s reverses the pumps more often")
    a("  than the digital gain at 1 s (table above); applied every 1 s it chatters ([docs/model.md section 10](../model.md#10-the-papers-lqr-at-the-control-period)).")
    a("- **Table 3.** The paper's depth errors of 0.36 to 0.76 m and heave errors of 0.002 to 0.004 m/s")
    a("  come with a trim it does not give. Ours, under the unknown trim moment of")
    a(f"  {TRIM_MOMENT:.2f} N m, are {', '.join(_fmt(zg[g]['steady_depth_error_m'], 3) for g in CG_Z)} m and zero heave velocity: with")
    a("  the symmetric tanks of [docs/model.md](../model.md) a trim moment is balanced by a ballast difference, which")
    a("  adds no net weight, so it hardly moves the depth. We do not reproduce Table 3 and do not know")
    a("  what in the paper's model makes the depth depend on z_G.")
    prod = [zg[g]["final_pitch_deg"] * g for g in CG_Z]
    a(f"- **Pitch against z_G (Fig. 14C).** The trend is the paper's: the final pitch falls as z_G grows,")
    a(f"  close to inversely (pitch x z_G = {', '.join(f'{x:.3f}' for x in prod)} deg m; the LQR's own pitch")
    a("  feedback makes it less than exactly inverse). The magnitudes depend on the trim moment, which")
    a(f"  the paper does not give; ours ({TRIM_MOMENT:.2f} N m, a 0.5 kg trim error 1 m from the centre of")
    a("  buoyancy, chosen before the runs) happens to land near the paper's 13 and 6.5 degrees.")
    a("- **Pitch against capacity (Fig. 14A).** The same final pitch for every capacity, as the paper")
    a("  finds (it reports small differences): the capacity limits the ballast, not the trim balance.")
    a("- **Stand-alone VBS (Figs. 5-6).** Our terminal speeds at sea match the closed form")
    a("  sqrt(2 m_b g / (C_D rho A_p)) of [docs/model.md section 8](../model.md#8-stand-alone-vbs) (the paper's Fig. 5 gives no numbers). In")
    a(f"  the tank test ours starts sinking at {_fmt(tank['start_sinking_s'], 1)} s (the paper: about 2 s for the critical")
    a(f"  mass) and passes 0.5 m and 1.5 m at {_fmt(tank['t_0p5_m_s'], 1)} and {_fmt(tank['t_1p5_m_s'], 1)} s (the paper: about 5 and")
    a(f"  9 s). Reversing the pump at 2.0 m, ours sinks on to {_fmt(tank['max_depth_m'])} m before it rises: the valve")
    a("  switch, the slew and 6 s of expelling just to get back to neutral at 5 kg/min, all at about")
    a("  0.4 m/s. The paper's tank is 2.5 m deep, so its pump must have reversed earlier or flowed")
    a("  faster than [docs/model.md](../model.md)'s 5 kg/min; the paper does not say which.")
    a("")
    a("## Figures")
    a("")
    for name, title in [
        ("fig09-11_open_loop.png", "Figs. 9-11: open loop, fill and sinking"),
        ("fig13_closed_loop_capacity.png", "Fig. 13: closed loop for three capacities"),
        ("fig14a_pitch_capacity.png", "Fig. 14A: pitch for three capacities"),
        ("fig14-15_pitch_cg.png", "Figs. 14C-15: pitch, heave and depth for three z_G"),
        ("fig05-06_standalone_vbs.png", "Figs. 5-6: the stand-alone VBS"),
    ]:
        a(f"### {title}")
        a("")
        a(f"![{title}]({name})")
        a("")
    return "\n".join(L)


def add_arguments(p: argparse.ArgumentParser) -> None:
    p.add_argument("--out", default="docs/reproduction", help="output directory (default docs/reproduction)")
    p.add_argument("--horizon", type=float, default=None, help="shorter closed-loop horizon in s (for tests)")


def run(args: argparse.Namespace) -> int:
    """``vbs-gym reproduce``: write the figures and the README, print their paths."""
    for path in reproduce(args.out, horizon=args.horizon):
        print(path)
    return 0
