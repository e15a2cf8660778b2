"""A plain NumPy-vectorised implementation of the vbs-gym AUV plant, for the benchmark only.

This is what a Python user would otherwise write: the equations of docs/model.md sections 3-5
with the ``paper`` preset and the default parameters (no pycnocline, rigid hull, still water),
vectorised over N environments with NumPy arrays:

- hull geometry by Gauss-Legendre quadrature (nose mapped as in env-core's ``hull_rule``),
- cross-flow drag by a fixed Gauss-Legendre quadrature over the hull (``drag_nodes`` per
  segment; the Rust core instead splits exactly at the kink of w_l |w_l|),
- the pump with valve delay, slew limit, pressure limit and tank limits (the same phase logic as
  env-core/src/pump.rs, with masks), electrical energy,
- classic RK4 at 0.2 s, five physics steps per 1 s control step (the default), the surface condition,
- observation from the true state (scaled and clipped, float32, with the learning entries: fine
  depth error and heave velocity, last command, depth-error integral) and the default reward
  (the three objectives' costs with the arrival flag, bounded, the termination costs, the pitch
  limit).

No sensor noise (the Rust core in the benchmark does draw it, so this side does less work).
The ``numpy`` row of ``vbs-gym bench`` (:mod:`vbs_gym.tools.bench`); ``tests/test_bench.py``
checks it against the core.
"""

from __future__ import annotations

import numpy as np

G = 9.81
RHO0 = 1025.0
# Hull (docs/model.md section 1).
L, DMAX, LN, LM, LT, NN, NT = 3.0, 0.35, 0.6, 1.6, 0.8, 2.0, 2.0
# Mass (section 2).
XG, ZG, XB, ZB = 0.0, 0.015, 0.0, 0.0
# Primed derivatives, paper preset (section 3).
ZQDOT, ZWDOT, ZQ, ZW = -0.00253, -0.0934, -0.0701, -0.7844
MQDOT, MWDOT, MQ, MW = -0.00625, -0.00253, -0.0153, 0.0512
CD = 0.8
# VBS (section 5).
CAP, L1, L2 = 2.5, 1.0, 1.0
QMAX = 5.0 / 60.0
VALVE_DELAY, SLEW_TIME = 0.5, 0.5
P_RATED, KNEE, P0, ETA = 6.5e5, 0.9, 10.0, 0.5
TIME_EPS = 1e-9
# Timing, episode, reward, observation scales.
DT, SUBSTEPS = 0.2, 5
CRUSH, MAX_STEPS = 100.0, 1200
TARGET = 60.0
OBS_SCALES = np.array([100.0, 100.0, 0.5, np.deg2rad(30.0), 0.1, CAP, CAP, QMAX, QMAX])
FINE_DEPTH, FINE_VELOCITY, INTEGRAL_BAND, INTEGRAL_LIMIT = 1.0, 0.05, 3.0, 100.0
PITCH_LIMIT = np.deg2rad(30.0)
# docs/model.md section 12: the objectives' scales (arrival time s, hover error m^2 s, energy J),
# per-step bounds and termination costs at the defaults, the arrival band (m), weights 1.
BAND = 1.0
SCALES = np.array([1.0, 1.0, 500.0])
BOUNDS = np.array([1.0, BAND * BAND, 2 * (P0 + P_RATED * QMAX / (RHO0 * ETA))])
TERMINATION_COSTS = (MAX_STEPS + 1) * BOUNDS


def radius(s):
    s = np.asarray(s, dtype=float)
    rmax = 0.5 * DMAX
    nose = rmax * np.maximum(1.0 - ((LN - s) / LN) ** NN, 0.0) ** (1.0 / NN)
    tail = rmax * (1.0 - np.minimum((s - LN - LM) / LT, 1.0) ** NT)
    r = np.where(s < LN, nose, np.where(s <= LN + LM, rmax, tail))
    return np.where((s < 0.0) | (s > L), 0.0, r)


def hull_rule(nodes):
    """Stations s (from the nose) and weights of a Gauss-Legendre rule over the three segments."""
    x, w = np.polynomial.legendre.leggauss(nodes)
    t = 0.5 * (x + 1.0)
    p = max(NN, 1.0)
    s = [LN * t**p]
    ws = [0.5 * w * p * LN * t ** (p - 1.0)]
    for a, b in ((LN, LN + LM), (LN + LM, L)):
        s.append(0.5 * (a + b) + 0.5 * (b - a) * x)
        ws.append(0.5 * (b - a) * w)
    return np.concatenate(s), np.concatenate(ws)


class NumpyAUV:
    """N AUV environments, stepped together by NumPy array operations."""

    def __init__(self, num_envs: int, drag_nodes: int = 32):
        self.n = num_envs
        s, w = hull_rule(48)
        r = radius(s)
        area = np.pi * r * r
        self.volume = float(np.sum(w * area))
        self.cb = float(np.sum(w * area * s)) / self.volume
        x = self.cb - s
        self.mass = RHO0 * self.volume
        self.iy = RHO0 * float(np.sum(w * area * (x * x + 0.25 * r * r)))
        h = 0.5 * RHO0
        u = 0.0
        self.u = u
        self.z_wdot, self.z_qdot = ZWDOT * h * L**3, ZQDOT * h * L**4
        self.m_wdot, self.m_qdot = MWDOT * h * L**4, MQDOT * h * L**5
        self.z_w, self.z_q = ZW * h * L**2 * u, ZQ * h * L**3 * u
        self.m_w, self.m_q = MW * h * L**3 * u, MQ * h * L**4 * u
        m11 = self.mass - self.z_wdot
        m12 = -(self.mass * XG + self.z_qdot)
        m21 = -(self.mass * XG + self.m_wdot)
        m22 = self.iy - self.m_qdot
        det = m11 * m22 - m12 * m21
        self.minv = np.array([[m22, -m12], [-m21, m11]]) / det
        # Drag quadrature: body x of the stations, b(x) w_k and b(x) w_k x.
        ds, dw = hull_rule(drag_nodes)
        self.dx = self.cb - ds
        self.bw = 2.0 * radius(ds) * dw
        self.bwx = self.bw * self.dx
        self.slew = QMAX / SLEW_TIME
        self.reset()

    # -- state ---------------------------------------------------------------------------------

    def reset(self, mask=None):
        n = self.n
        if mask is None:
            mask = np.ones(n, dtype=bool)
            self.s = np.zeros((6, n))
            self.flow = np.zeros((2, n))
            self.valve = np.zeros((2, n))
            self.switch_left = np.zeros((2, n))
            self.switch_to = np.zeros((2, n))
            self.steps = np.zeros(n)
            self.last_cmd = np.zeros((2, n))
            self.integral = np.zeros(n)
            self.arrived = np.zeros(n, dtype=bool)
        else:
            self.s[:, mask] = 0.0
            for a in (self.flow, self.valve, self.switch_left, self.switch_to):
                a[:, mask] = 0.0
            self.steps[mask] = 0.0
            self.last_cmd[:, mask] = 0.0
            self.integral[mask] = 0.0
            self.arrived[mask] = False
        return self.observation()

    def observation(self):
        s = self.s
        e = s[3] - TARGET
        rows = np.stack([e, s[3], s[0], s[2], s[1], s[4], s[5], self.flow[0], self.flow[1]], axis=1)
        coarse = np.clip(rows / OBS_SCALES, -1.0, 1.0)
        learning = np.stack([np.tanh(e / FINE_DEPTH), np.tanh(s[0] / FINE_VELOCITY), self.last_cmd[0],
                             self.last_cmd[1], self.integral / INTEGRAL_LIMIT], axis=1)
        return np.concatenate([coarse, learning], axis=1).astype(np.float32)

    # -- physics -------------------------------------------------------------------------------

    def derivatives(self, s, flow):
        w, q, theta, z, m1, m2 = s
        sin_t, cos_t = np.sin(theta), np.cos(theta)
        rho = RHO0
        weight = self.mass * G
        buoyancy = rho * G * self.volume
        net_weight = G * (self.mass - rho * self.volume)
        # Cross-flow drag by quadrature: w_l = w_r - x q at each station.
        wl = w[:, None] - q[:, None] * self.dx[None, :]
        wa = wl * np.abs(wl)
        drag_f = wa @ self.bw
        drag_m = wa @ self.bwx
        half = 0.5 * rho * CD
        force = (
            self.z_w * w
            + (self.mass * self.u + self.z_q) * q
            + (net_weight + G * (m1 + m2)) * cos_t
            - half * drag_f
        )
        moment = (
            self.m_w * w
            + (self.m_q - self.mass * XG * self.u) * q
            + (XG * weight - XB * buoyancy) * cos_t
            - (ZG * weight - ZB * buoyancy) * sin_t
            + G * (-L1 * m1 + L2 * m2) * cos_t
            + half * drag_m
        )
        mi = self.minv
        return np.stack(
            [
                mi[0, 0] * force + mi[0, 1] * moment,
                mi[1, 0] * force + mi[1, 1] * moment,
                q,
                -self.u * sin_t + w * cos_t,
                flow[0],
                flow[1],
            ]
        )

    def rk4(self, flow):
        s = self.s
        k1 = self.derivatives(s, flow)
        k2 = self.derivatives(s + 0.5 * DT * k1, flow)
        k3 = self.derivatives(s + 0.5 * DT * k2, flow)
        k4 = self.derivatives(s + DT * k3, flow)
        s = s + DT / 6.0 * (k1 + 2.0 * k2 + 2.0 * k3 + k4)
        s[4:6] = np.clip(s[4:6], -CAP, CAP)
        surfaced = s[3] <= 0.0
        s[3] = np.where(surfaced, 0.0, s[3])
        s[0] = np.where(surfaced, np.maximum(s[0], 0.0), s[0])
        self.s = s

    def pump(self, cmd, ballast, pressure):
        """Advance both pumps by DT (arrays of shape (2, n)); returns the mean flow over the step."""
        flow, valve, sl, to = self.flow, self.valve, self.switch_left, self.switch_to
        target = cmd * QMAX
        want = np.sign(target)
        time = np.full(cmd.shape, DT)
        moved = np.zeros(cmd.shape)
        done = np.zeros(cmd.shape, dtype=bool)
        for _ in range(4):
            act = ~done & (time > 0.0)
            if not act.any():
                break
            # Finish a valve switch.
            a = act & (sl > 0.0)
            used = np.minimum(time, sl)
            sl = np.where(a, sl - used, sl)
            time = np.where(a, time - used, time)
            fin = a & (sl <= TIME_EPS)
            sl = np.where(fin, 0.0, sl)
            valve = np.where(fin, to, valve)
            time = np.where(fin & (time <= TIME_EPS), 0.0, time)
            done |= a & ~fin
            # Reverse: slew to zero, then start the switch.
            b = act & ~a & (want != 0.0) & (want != valve)
            b0 = b & (flow == 0.0)
            sl = np.where(b0, VALVE_DELAY, sl)
            to = np.where(b0, want, to)
            b1 = b & (flow != 0.0)
            to_zero = np.abs(flow) / self.slew
            b1a = b1 & (to_zero <= time)
            b1b = b1 & ~b1a
            nxt = flow - np.sign(flow) * self.slew * time
            moved = np.where(b1a, moved + 0.5 * flow * to_zero, moved)
            moved = np.where(b1b, moved + 0.5 * (flow + nxt) * time, moved)
            time = np.where(b1a, time - to_zero, time)
            flow = np.where(b1a, 0.0, np.where(b1b, nxt, flow))
            done |= b1b
            # Slew toward the command.
            c = act & ~a & ~b
            ramp = np.abs(target - flow) / self.slew
            ca = c & (ramp <= time)
            cb = c & ~ca
            nxt = flow + np.sign(target - flow) * self.slew * time
            moved = np.where(ca, moved + (0.5 * (flow + target) * ramp + target * (time - ramp)), moved)
            moved = np.where(cb, moved + 0.5 * (flow + nxt) * time, moved)
            flow = np.where(ca, target, np.where(cb, nxt, flow))
            done |= c
        mean = moved / DT
        limit = -QMAX * np.clip((P_RATED - pressure) / (P_RATED * (1.0 - KNEE)), 0.0, 1.0)
        flow = np.maximum(flow, limit)
        mean = np.maximum(mean, limit)
        hi = np.maximum((CAP - ballast) / DT, 0.0)
        lo = np.minimum((-CAP - ballast) / DT, 0.0)
        flow = np.where((mean >= hi) | (mean <= lo), 0.0, flow)
        self.flow, self.valve, self.switch_left, self.switch_to = flow, valve, sl, to
        return np.clip(mean, lo, hi)

    def step(self, actions):
        """One control step under actions (n x 2 in [-1, 1]): (obs, reward, terminated, truncated)."""
        cmd = np.clip(np.asarray(actions, dtype=float), -1.0, 1.0).T
        energy = np.zeros(self.n)
        for _ in range(SUBSTEPS):
            s = self.s
            pressure = RHO0 * G * np.maximum(s[3] + 0.5 * DT * s[0], 0.0)
            mean = self.pump(cmd, s[4:6], pressure)
            q = np.abs(mean)
            head = np.where(mean < 0.0, pressure, 0.0)
            energy += np.sum(P0 * q / QMAX + head * q / (RHO0 * ETA), axis=0) * DT
            self.rk4(mean)
        self.steps += 1.0
        self.last_cmd = cmd
        s = self.s
        e = s[3] - TARGET
        self.integral = np.where(np.abs(e) < INTEGRAL_BAND,
                                 np.clip(self.integral + e, -INTEGRAL_LIMIT, INTEGRAL_LIMIT), self.integral)
        self.arrived |= np.abs(e) <= BAND
        hover = np.minimum(np.abs(e), BAND)
        costs = np.stack([np.where(self.arrived, 0.0, 1.0), np.where(self.arrived, hover * hover, 0.0),
                          np.minimum(energy, BOUNDS[2])])
        terminated = (s[3] >= CRUSH) | (np.abs(s[2]) >= PITCH_LIMIT)
        costs = costs + np.where(terminated, TERMINATION_COSTS[:, None], 0.0)
        reward = -(costs / SCALES[:, None]).sum(axis=0)
        truncated = self.steps >= MAX_STEPS
        obs = self.observation()
        done = terminated | truncated
        if done.any():
            obs[done] = self.reset(done)[done]
        self.last_energy = energy
        return obs, reward, terminated, truncated
