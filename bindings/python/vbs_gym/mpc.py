"""An energy-aware linear MPC for VBSHover, solved with OSQP (``pip install vbs-gym[mpc]``).

The model is the LQR's: the zero-order-hold discretisation (A_d, B_d) at the control period T
of the linearisation about neutral hover at the design depth (:func:`vbs_gym.baselines.lqr_design`),
state x = [w, q, theta, z - target, m1, m2] - x_eq, input u = [Q1, Q2] (kg/s). The state comes
from the LQG's steady-state Kalman filter (the same filter gain, current-estimate form, fed the
applied flow), so the MPC sees what the LQG sees under sensor noise.

At every control step, per environment, over a horizon of ``sum(blocks)`` steps with the input
held over each block (move blocking; default blocks 1, 2, 4, 8, 16, 32: 63 s), with each
block's flow split into two non-negative parts u = u_f - u_e (flooding, expelling):

    minimise   sum_k T (x_k' Q x_k + u_k' R u_k)  +  x_N' P x_N  +  rho |u_0 - u_prev|^2
               + lambda T sum_k (c_f . u_f,k + c_e(z) . u_e,k)
    subject to 0 <= u_f, u_e <= Q_max                           (the pump's flow limit)
               u_e <= Q_max cap(z)                               (the pressure limit)
               -cap_tank <= m_i + T sum_j<=k u_i,j <= cap_tank   (the tank limits, at block ends)

with Q = eq. 38's, R = PAPER_R x ``r_scale``, P the digital LQR's Riccati solution for those
weights (the unconstrained tail), c_f = P_0 / Q_max and c_e(z) = P_0 / Q_max + p(z) / (rho
eta) the pump's electrical energy per kg moved (J/kg, docs/model.md section 5: expelling at
depth costs the head, flooding only the idle power), cap(z) the expelling cap of the head at
the estimated depth (1 down to 58.2 m, 0 below 64.6 m at the defaults), rho = ``smoothing`` a
penalty on the change of the applied flow from the last step's (it halves the pump reversals
that the sensor noise causes; above about 2e5 the loop limit-cycles). The first block's flow
is applied as the command u / Q_max. The valve delay and the slew are not modelled (the slew
is 0.5 s of a 1 s step); the linear cost on |u| gives the MPC a dead band of its own, so it
does not chase the sensor noise.

All environments are one block-diagonal QP (one OSQP problem: the Hessian and the constraint
matrix are the same for every step; only the linear cost and the bounds are updated), warm
started from the previous step's solution.
"""

from __future__ import annotations

from typing import Any

import numpy as np

from . import _config, _core
from ._core import OptionError, ShapeError
from .baselines import _ENV_KWARGS, LQG, PAPER_Q, PAPER_R

__all__ = ["MPC", "DEFAULT_BLOCKS", "mpc_factory"]

#: Move-blocking of the horizon (steps per block).
DEFAULT_BLOCKS = (1, 2, 4, 8, 16, 32)
#: Defaults of the tuning (chosen on a short nominal run; docs/baselines.md).
DEFAULT_R_SCALE = 300.0
DEFAULT_ENERGY_WEIGHT = 0.5

DEFAULT_SMOOTHING = 1e5

_OPTIONS = ("blocks", "r_scale", "energy_weight", "smoothing", "q", "process_noise", "measurement_noise", "tank_margin",
            "eps", "max_iter")


def _osqp():
    try:
        import osqp
    except ImportError as e:  # pragma: no cover - depends on the install
        raise OptionError("the MPC needs OSQP: pip install 'vbs-gym[mpc]' (or pip install osqp)") from e
    return osqp


class MPC:
    """The energy-aware MPC (see the module docstring), batched over environments.

    ``MPC(env)`` or ``MPC(num_envs=..., **env_kwargs)`` like the baselines. Options:
    ``blocks`` (steps per input block), ``r_scale`` (R = PAPER_R x r_scale), ``energy_weight``
    (lambda, per J), ``q`` (6 state weights, default eq. 38), ``process_noise`` /
    ``measurement_noise`` (the Kalman filter's, as :class:`vbs_gym.baselines.LQG`),
    ``smoothing`` (rho, default 1e5), ``tank_margin`` (fraction of the tank kept free, default
    0.02), ``eps`` (OSQP's absolute
    and relative tolerance, default 1e-4), ``max_iter`` (default 1000; a step whose solve stops unconverged applies its last iterate and counts in ``solve_failures``).
    """

    def __init__(self, env: Any = None, *, num_envs: int | None = None, **kwargs: Any) -> None:
        opts = {k: kwargs.pop(k) for k in list(kwargs) if k in _OPTIONS}
        unknown = {k: v for k, v in kwargs.items() if k not in _ENV_KWARGS}
        if unknown:
            _config.check_unknown("MPC", unknown, sorted(_OPTIONS + _ENV_KWARGS + ("num_envs",)))
        blocks = opts.get("blocks", DEFAULT_BLOCKS)
        try:
            blocks = tuple(int(b) for b in blocks)
        except (TypeError, ValueError):
            raise OptionError(f"blocks must be a sequence of positive ints, got {blocks!r}") from None
        if not blocks or any(b < 1 for b in blocks) or sum(blocks) > 600:
            raise OptionError(f"blocks must be positive ints with a horizon of at most 600 steps, got {blocks!r}")
        r_scale = float(opts.get("r_scale", DEFAULT_R_SCALE))
        lam = float(opts.get("energy_weight", DEFAULT_ENERGY_WEIGHT))
        self.smoothing = float(opts.get("smoothing", DEFAULT_SMOOTHING))
        if not (np.isfinite(self.smoothing) and self.smoothing >= 0):
            raise OptionError(f"smoothing must be >= 0, got {self.smoothing!r}")
        margin = float(opts.get("tank_margin", 0.02))
        self._eps = float(opts.get("eps", 1e-4))
        self._max_iter = int(opts.get("max_iter", 1000))
        if not (np.isfinite(r_scale) and r_scale > 0):
            raise OptionError(f"r_scale must be positive, got {r_scale!r}")
        if not (np.isfinite(lam) and lam >= 0):
            raise OptionError(f"energy_weight must be >= 0, got {lam!r}")
        if not 0 <= margin < 0.5:
            raise OptionError(f"tank_margin must be in [0, 0.5), got {margin!r}")
        if not (self._eps > 0 and self._max_iter > 0):
            raise OptionError("eps and max_iter must be positive")
        q = PAPER_Q if opts.get("q") is None else opts["q"]
        r = [x * r_scale for x in PAPER_R]
        lqg_kw = {k: opts[k] for k in ("process_noise", "measurement_noise") if opts.get(k) is not None}
        self._lqg = LQG(env, num_envs=num_envs, q=q, r=r, **lqg_kw, **kwargs)
        self.config = self._lqg.config
        self.blocks, self.r_scale, self.energy_weight = blocks, r_scale, lam
        p = self._lqg.params
        vbs, water = p["vbs"], p["water"]
        self.max_flow = float(vbs["max_flow"])
        self.cap = float(vbs["tank_capacity"]) * (1.0 - margin)
        rho_g = float(water["density"]) * float(water["gravity"])
        self._zero_expel = float(vbs["rated_pressure"]) / rho_g
        self._full_expel = self._zero_expel * float(vbs["pressure_knee"])
        self._c_flood = float(vbs["idle_power"]) / self.max_flow
        self._head_per_m = rho_g / (float(water["density"]) * float(vbs["efficiency"]))  # J/kg per m of depth
        d = self._lqg.design
        self.period = float(d["control_period"])
        self._a, self._b = np.asarray(d["a_d"]), np.asarray(d["b_d"])
        self._x_eq = np.asarray(d["equilibrium"], dtype=float).copy()
        self._x_eq[3] = 0.0  # the depth error is measured directly
        self._m_filter = np.asarray(self._lqg.kalman["filter_gain"])
        self._scales = np.array([_core.observation_scales()[k] for k in _core.AUV_OBS_NAMES])
        self._condense(np.diag(np.asarray(q, dtype=float)), np.diag(r), np.asarray(d["riccati_digital"]))
        self._n = 0
        self._build(self._lqg.num_envs)

    # -- the QP of one environment ---------------------------------------------------------
    def _condense(self, Q: np.ndarray, R: np.ndarray, P: np.ndarray) -> None:
        A, B, T = self._a, self._b, self.period
        nb = len(self.blocks)
        N = sum(self.blocks)
        # Input of each step from the block inputs (2 nb signed flows).
        E = np.zeros((2 * N, 2 * nb))
        k = 0
        for j, L in enumerate(self.blocks):
            for _ in range(L):
                E[2 * k : 2 * k + 2, 2 * j : 2 * j + 2] = np.eye(2)
                k += 1
        Phi = np.zeros((6 * N, 6))
        Gam = np.zeros((6 * N, 2 * N))
        AkB = [B]
        for _ in range(N - 1):
            AkB.append(A @ AkB[-1])
        Ak = np.eye(6)
        for i in range(N):
            Ak = A @ Ak
            Phi[6 * i : 6 * i + 6] = Ak
            for j in range(i + 1):
                Gam[6 * i : 6 * i + 6, 2 * j : 2 * j + 2] = AkB[i - j]
        Qbar = np.kron(np.eye(N), Q * T)
        Qbar[-6:, -6:] = P
        Rbar = np.kron(np.eye(N), R * T)
        GE = Gam @ E
        Hv = GE.T @ Qbar @ GE + E.T @ Rbar @ E
        S = np.hstack([np.eye(2 * nb), -np.eye(2 * nb)])  # signed = flood - expel
        scale = float(np.max(np.abs(Hv)))
        S0 = S[0:2]  # the first block's signed flow
        self._S0 = S0
        self._H = S.T @ Hv @ S + self.smoothing * S0.T @ S0 + 1e-9 * scale * np.eye(4 * nb)
        self._H = 0.5 * (self._H + self._H.T)
        self._G = S.T @ GE.T @ Qbar @ Phi  # linear term = G x0
        # Energy weights per block variable: block length x T.
        lengths = np.repeat(np.asarray(self.blocks, dtype=float), 2) * T
        self._len_f = lengths  # flood variables (2 nb), then expel (2 nb)
        # Tank rows: m_i(end of block b) = m_i0 + T sum_{b' <= b} L_b' (u_f - u_e)_i.
        C = np.zeros((2 * nb, 2 * nb))
        for b in range(nb):
            for bp in range(b + 1):
                C[2 * b : 2 * b + 2, 2 * bp : 2 * bp + 2] = np.eye(2) * self.blocks[bp] * T
        self._A1 = np.vstack([np.eye(4 * nb), C @ S])
        self._nb = nb

    def _build(self, n: int) -> None:
        import scipy.sparse as sp

        osqp = _osqp()
        nv = 4 * self._nb
        P = sp.block_diag([sp.csc_matrix(np.triu(2.0 * self._H))] * n, format="csc")  # OSQP: 1/2 x'Px
        A = sp.block_diag([sp.csc_matrix(self._A1)] * n, format="csc")
        self._nrow = self._A1.shape[0]
        q = np.zeros(n * nv)
        lo = np.full(n * self._nrow, -np.inf)
        hi = np.full(n * self._nrow, np.inf)
        self._solver = osqp.OSQP()
        self._solver.setup(P, q, A, lo, hi, eps_abs=self._eps, eps_rel=self._eps, max_iter=self._max_iter,
                           polishing=False, verbose=False, warm_starting=True)
        self._n = n
        self._xhat = np.zeros((n, 6))
        self._u_prev = np.zeros((n, 2))
        self._fresh = np.ones(n, dtype=bool)
        self.solve_failures = 0

    @property
    def num_envs(self) -> int:
        return self._n

    def reset(self, mask: Any = None) -> None:
        """Forget the estimate of every environment (``None``) or of those where ``mask`` is true."""
        if mask is None:
            self._fresh[:] = True
            return
        m = np.asarray(mask)
        if m.dtype != bool:
            full = np.zeros(self._n, dtype=bool)
            full[np.atleast_1d(m).astype(int)] = True
            m = full
        if m.size != self._n:
            raise ShapeError(f"reset mask must have {self._n} values, got {m.size}")
        self._fresh |= m.reshape(-1)

    def __call__(self, obs: Any) -> np.ndarray:
        """Pump commands (n, 2) in [-1, 1] for observations (n, 9) (or (9,) -> (2,))."""
        a = np.asarray(obs, dtype=float)
        single = a.ndim == 1
        a = a.reshape(1, -1) if single else a
        if a.ndim != 2 or a.shape[1] != _core.AUV_OBS_DIM:
            raise ShapeError(f"observations must have shape (n, {_core.AUV_OBS_DIM}), got {np.shape(obs)}")
        if a.shape[0] != self._n:
            self._build(a.shape[0])
        phys = a * self._scales
        # Measured state, in the design's order [w, q, theta, z - target, m1, m2], minus x_eq.
        y = phys[:, [2, 4, 3, 0, 5, 6]] - self._x_eq
        target = phys[:, 1] - phys[:, 0]
        prior = self._xhat
        x = prior + (y - prior) @ self._m_filter.T
        x[self._fresh] = y[self._fresh]
        self._u_prev[self._fresh] = 0.0
        self._fresh[:] = False
        u = self._solve(x, target)
        self._xhat = x @ self._a.T + u @ self._b.T
        out = np.clip(u / self.max_flow, -1.0, 1.0).astype(np.float32)
        return out[0] if single else out

    act = __call__

    def predict(self, obs: Any, state: Any = None, episode_start: Any = None, deterministic: bool = True):
        """Stable-Baselines3 style: ``(actions, None)``."""
        n = 1 if np.ndim(obs) == 1 else np.shape(obs)[0]
        if n != self._n:
            self._build(n)
        if episode_start is not None:
            self.reset(np.asarray(episode_start, dtype=bool).reshape(-1))
        return self(obs), None

    def _solve(self, x: np.ndarray, target: np.ndarray) -> np.ndarray:
        n, nb = x.shape[0], self._nb
        depth = np.maximum(target + x[:, 3], 0.0)
        c_expel = self._c_flood + self._head_per_m * depth  # J/kg
        lin = 2.0 * (x @ self._G.T)  # (n, 4 nb)
        if self.smoothing:
            lin -= 2.0 * self.smoothing * (self._u_prev @ self._S0)
        lam = self.energy_weight
        lin[:, : 2 * nb] += lam * self._c_flood * self._len_f
        lin[:, 2 * nb :] += lam * c_expel[:, None] * self._len_f[None, :]
        capf = np.clip((self._zero_expel - depth) / (self._zero_expel - self._full_expel), 0.0, 1.0)
        lo = np.zeros((n, self._nrow))
        hi = np.empty((n, self._nrow))
        hi[:, : 2 * nb] = self.max_flow
        hi[:, 2 * nb : 4 * nb] = (self.max_flow * capf)[:, None]
        m0 = x[:, 4:6] + self._x_eq[4:6]
        m0 = np.clip(m0, -self.cap, self.cap)  # a noisy reading beyond the margin must stay feasible
        lo[:, 4 * nb :] = np.tile(-self.cap - m0, nb)
        hi[:, 4 * nb :] = np.tile(self.cap - m0, nb)
        self._solver.update(q=lin.reshape(-1), l=lo.reshape(-1), u=hi.reshape(-1))
        res = self._solver.solve(raise_error=False)
        z = res.x
        if z is None or not np.all(np.isfinite(z)) or res.info.status_val not in (1, 2):  # solved / solved inaccurate
            self.solve_failures += 1
            if z is None or not np.all(np.isfinite(z)):
                return np.zeros((n, 2))
        z = z.reshape(n, 4 * nb)
        self.last_plan = {
            "flood": z[:, : 2 * nb].reshape(n, nb, 2),
            "expel": z[:, 2 * nb :].reshape(n, nb, 2),
            "ballast": m0[:, None, :] + np.cumsum(
                (z[:, : 2 * nb] - z[:, 2 * nb :]).reshape(n, nb, 2) * (np.asarray(self.blocks)[None, :, None] * self.period),
                axis=1),
            "expel_cap": self.max_flow * capf,
        }
        u = z[:, 0:2] - z[:, 2 * nb : 2 * nb + 2]
        self._u_prev = u.copy()
        return u

    def __repr__(self) -> str:
        return f"MPC(num_envs={self._n}, blocks={self.blocks}, r_scale={self.r_scale:g}, energy_weight={self.energy_weight:g})"


def mpc_factory(**options: Any):
    """An evaluation factory (``factory(envs) -> BatchPolicy``) of the MPC."""

    def make(envs: Any):
        from .evaluation.batch_policy import BatchPolicy

        pol = MPC(envs, **options)
        return BatchPolicy("mpc", pol, pol.reset)

    return make
