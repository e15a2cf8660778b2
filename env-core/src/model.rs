//! What both plants share: the state layout, the water column, the per-episode draws the
//! dynamics read, and the RK4 step with the surface condition.
// Lane loops index several arrays in step so that they vectorise.
#![allow(clippy::needless_range_loop)]

use crate::params::Params;

/// Index of each state component in [`State`].
pub const W: usize = 0;
pub const Q: usize = 1;
pub const THETA: usize = 2;
pub const Z: usize = 3;
pub const M1: usize = 4;
pub const M2: usize = 5;

/// [heave velocity w (m/s), pitch rate q (rad/s), pitch theta (rad), depth z (m),
/// ballast m1, m2 (kg from neutral)]. The buoy uses w, z and m1; its other entries stay zero.
pub type State = [f64; 6];

/// Per-episode quantities the equations of motion read (domain randomisation, disturbances).
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct Conditions {
    pub drag_coefficient: f64,
    pub cg_z: f64,
    pub trim_mass: f64,
    /// Density of the water at the surface (kg/m^3).
    pub water_density: f64,
    pub current_amplitude: f64,
    /// 2 pi / T_w (rad/s).
    pub current_omega: f64,
    pub current_phase: f64,
    /// Mass released so far (kg); 0 before the payload release.
    pub released_mass: f64,
}

/// The water column: density layer and hull compressibility.
#[derive(Debug, Clone, PartialEq)]
pub struct WaterColumn {
    pub gravity: f64,
    /// (density jump, centre depth, thickness) of the pycnocline, if any.
    pub pycnocline: Option<(f64, f64, f64)>,
    pub compressibility: f64,
    /// Whether a vertical current is on (its draws are per episode).
    pub has_current: bool,
}

impl WaterColumn {
    pub fn new(p: &Params) -> Self {
        let pc = &p.water.pycnocline;
        WaterColumn {
            gravity: p.water.gravity,
            pycnocline: pc.enabled.then_some((pc.density_jump, pc.center_depth, pc.thickness)),
            compressibility: p.water.hull_compressibility,
            has_current: p.water.current.enabled,
        }
    }

    /// rho(z) (kg/m^3). The tanh is libm's in its branch-free form (the same bits), so that a
    /// lane loop over it vectorises.
    #[inline(always)]
    pub fn density(&self, surface_density: f64, z: f64) -> f64 {
        match self.pycnocline {
            Some((jump, centre, thickness)) => surface_density + jump * crate::tanh::tanh((z - centre) / thickness),
            None => surface_density,
        }
    }

    /// d rho / dz (kg/m^4).
    pub fn density_gradient(&self, z: f64) -> f64 {
        match self.pycnocline {
            Some((jump, centre, thickness)) => {
                let c = libm::cosh((z - centre) / thickness);
                jump / (thickness * c * c)
            }
            None => 0.0,
        }
    }

    /// Gauge pressure p(z) = rho0 g z (Pa), zero above the surface.
    #[inline(always)]
    pub fn pressure(&self, surface_density: f64, z: f64) -> f64 {
        surface_density * self.gravity * z.max(0.0)
    }

    /// Displaced volume V(z) = V0 (1 - kappa p(z)).
    #[inline(always)]
    pub fn volume(&self, v0: f64, surface_density: f64, z: f64) -> f64 {
        if self.compressibility == 0.0 {
            v0
        } else {
            v0 * (1.0 - self.compressibility * self.pressure(surface_density, z))
        }
    }

    /// Vertical water velocity w_c(t), positive down.
    #[inline(always)]
    pub fn current(&self, c: &Conditions, t: f64) -> f64 {
        if self.has_current {
            c.current_amplitude * crate::trig::sin(c.current_omega * t + c.current_phase)
        } else {
            0.0
        }
    }
}

/// Lanes of a block: the environments stepped together, one array slot each.
pub const LANES: usize = crate::layout::BLOCK;
pub type Lanes = [f64; LANES];

/// [`Conditions`] of each lane of a block.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct BlockConditions {
    pub drag_coefficient: Lanes,
    pub cg_z: Lanes,
    pub trim_mass: Lanes,
    pub water_density: Lanes,
    pub current_amplitude: Lanes,
    pub current_omega: Lanes,
    pub current_phase: Lanes,
    pub released_mass: Lanes,
}

impl Default for BlockConditions {
    // By hand: `Default` is derived for arrays of up to 32 values only.
    fn default() -> Self {
        let zero = [0.0; LANES];
        BlockConditions {
            drag_coefficient: zero,
            cg_z: zero,
            trim_mass: zero,
            water_density: zero,
            current_amplitude: zero,
            current_omega: zero,
            current_phase: zero,
            released_mass: zero,
        }
    }
}

impl BlockConditions {
    #[inline(always)]
    pub fn lane(&self, l: usize) -> Conditions {
        Conditions {
            drag_coefficient: self.drag_coefficient[l],
            cg_z: self.cg_z[l],
            trim_mass: self.trim_mass[l],
            water_density: self.water_density[l],
            current_amplitude: self.current_amplitude[l],
            current_omega: self.current_omega[l],
            current_phase: self.current_phase[l],
            released_mass: self.released_mass[l],
        }
    }

    /// Set lane `l` to `c`.
    #[inline(always)]
    pub fn set_lane(&mut self, l: usize, c: &Conditions) {
        self.drag_coefficient[l] = c.drag_coefficient;
        self.cg_z[l] = c.cg_z;
        self.trim_mass[l] = c.trim_mass;
        self.water_density[l] = c.water_density;
        self.current_amplitude[l] = c.current_amplitude;
        self.current_omega[l] = c.current_omega;
        self.current_phase[l] = c.current_phase;
        self.released_mass[l] = c.released_mass;
    }
}

/// Equations of motion of a plant.
pub trait Dynamics: Sync + Send {
    /// Number of pumps and tanks.
    const TANKS: usize;
    /// The water column the plant is in.
    fn water(&self) -> &WaterColumn;
    /// ds/dt at state s, time t, with the pump flows (kg/s) held.
    fn derivatives(&self, c: &Conditions, s: &State, flow: &[f64; 2], t: f64) -> State;

    /// The derivatives of lanes `0..count` of a block, state-major (`s[W][lane]`). The body is the
    /// scalar model, inlined and free of branches and calls, so the loop over lanes vectorises.
    #[inline(always)]
    fn derivatives_block(
        &self,
        c: &BlockConditions,
        s: &[Lanes; 6],
        flow: &[Lanes; 2],
        t: &Lanes,
        out: &mut [Lanes; 6],
        count: usize,
    ) {
        let count = count.min(LANES);
        for l in 0..count {
            let d = self.derivatives(
                &c.lane(l),
                &[s[0][l], s[1][l], s[2][l], s[3][l], s[4][l], s[5][l]],
                &[flow[0][l], flow[1][l]],
                t[l],
            );
            for i in 0..6 {
                out[i][l] = d[i];
            }
        }
    }
}

/// One RK4 step's length and the ballast cap it keeps each tank within.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct StepSpec {
    /// Step length (s).
    pub dt: f64,
    /// The largest ballast magnitude of a tank (kg).
    pub cap: f64,
}

/// What an RK4 step of a block starts from besides its state: the first stage `k1` (the
/// derivatives at the start of the step, with the flows in its ballast rows), the pump flows
/// held over the step (kg/s) and the time (s).
#[derive(Debug, Clone, Copy)]
pub struct BlockStart<'a> {
    pub k1: &'a [Lanes; 6],
    pub flow: &'a [Lanes; 2],
    pub t: &'a Lanes,
}

/// [`BlockStart`] of one environment.
#[derive(Debug, Clone, Copy)]
pub struct Start<'a> {
    pub k1: &'a State,
    pub flow: &'a [f64; 2],
    pub t: f64,
}

/// [`rk4_step_from`] for lanes `0..count` of a block at once, with the same arithmetic lane by
/// lane: one RK4 step given its first stage (the stepper evaluates it before the pumps, whose
/// pressure limit needs the depth rate).
#[inline(always)]
pub fn rk4_block_from<D: Dynamics>(
    d: &D,
    c: &BlockConditions,
    s: &mut [Lanes; 6],
    start: BlockStart<'_>,
    step: StepSpec,
    count: usize,
) {
    let BlockStart { k1, flow, t } = start;
    let StepSpec { dt, cap } = step;
    // Bounding the lane count lets the compiler drop the bounds checks, so the loops vectorise.
    let count = count.min(LANES);
    let mut k2 = [[0.0; LANES]; 6];
    let mut k3 = k2;
    let mut k4 = k2;
    let mut tmp = k2;
    let mut tt = [0.0; LANES];
    for l in 0..count {
        tt[l] = t[l] + 0.5 * dt;
    }
    for i in 0..6 {
        for l in 0..count {
            tmp[i][l] = s[i][l] + 0.5 * dt * k1[i][l];
        }
    }
    d.derivatives_block(c, &tmp, flow, &tt, &mut k2, count);
    for i in 0..6 {
        for l in 0..count {
            tmp[i][l] = s[i][l] + 0.5 * dt * k2[i][l];
        }
    }
    d.derivatives_block(c, &tmp, flow, &tt, &mut k3, count);
    for i in 0..6 {
        for l in 0..count {
            tmp[i][l] = s[i][l] + dt * k3[i][l];
        }
    }
    for l in 0..count {
        tt[l] = t[l] + dt;
    }
    d.derivatives_block(c, &tmp, flow, &tt, &mut k4, count);
    for i in 0..6 {
        for l in 0..count {
            s[i][l] += dt / 6.0 * (k1[i][l] + 2.0 * k2[i][l] + 2.0 * k3[i][l] + k4[i][l]);
        }
    }
    for l in 0..count {
        s[M1][l] = s[M1][l].clamp(-cap, cap);
        s[M2][l] = s[M2][l].clamp(-cap, cap);
        let surfaced = s[Z][l] <= 0.0;
        s[Z][l] = if surfaced { 0.0 } else { s[Z][l] };
        s[W][l] = if surfaced { s[W][l].max(0.0) } else { s[W][l] };
    }
}

/// One classic RK4 step of length dt, then the surface condition: at z <= 0 while rising the
/// vehicle floats (z = 0, w = max(w, 0)). The ballast is kept within [-cap, cap].
#[inline]
pub fn rk4_step<D: Dynamics>(d: &D, c: &Conditions, s: &mut State, flow: &[f64; 2], t: f64, dt: f64, cap: f64) {
    let k1 = d.derivatives(c, s, flow, t);
    rk4_step_from(d, c, s, Start { k1: &k1, flow, t }, StepSpec { dt, cap });
}

/// [`rk4_step`] given its first stage (as [`rk4_block_from`]).
#[inline]
pub fn rk4_step_from<D: Dynamics>(d: &D, c: &Conditions, s: &mut State, start: Start<'_>, step: StepSpec) {
    let Start { k1, flow, t } = start;
    let StepSpec { dt, cap } = step;
    let s2 = axpy(s, 0.5 * dt, k1);
    let k2 = d.derivatives(c, &s2, flow, t + 0.5 * dt);
    let s3 = axpy(s, 0.5 * dt, &k2);
    let k3 = d.derivatives(c, &s3, flow, t + 0.5 * dt);
    let s4 = axpy(s, dt, &k3);
    let k4 = d.derivatives(c, &s4, flow, t + dt);
    for i in 0..6 {
        s[i] += dt / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
    }
    // The flow is constant over the step, so the ballast is exact; rounding must not leave the tank.
    s[M1] = s[M1].clamp(-cap, cap);
    s[M2] = s[M2].clamp(-cap, cap);
    if s[Z] <= 0.0 {
        s[Z] = 0.0;
        s[W] = s[W].max(0.0);
    }
}

#[inline]
fn axpy(s: &State, a: f64, k: &State) -> State {
    let mut out = *s;
    for i in 0..6 {
        out[i] += a * k[i];
    }
    out
}
