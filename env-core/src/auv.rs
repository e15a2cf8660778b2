//! The AUV with two VBS in the vertical plane (docs/model.md sections 2-4, paper eqs. 13-19).
// Lane loops index several arrays in step so that they vectorise.
#![allow(clippy::needless_range_loop)]

use crate::hull::{DragIntegrals, HullGeometry};
use crate::model::{BlockConditions, Conditions, Dynamics, Lanes, State, WaterColumn, LANES, M1, M2, Q, THETA, W, Z};
use crate::params::{HydroPreset, Params};

/// Dimensional hydrodynamic derivatives (the U-terms include U).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Derivatives {
    pub z_wdot: f64,
    pub z_qdot: f64,
    pub m_wdot: f64,
    pub m_qdot: f64,
    pub z_w: f64,
    pub z_q: f64,
    pub m_w: f64,
    pub m_q: f64,
}

impl Derivatives {
    /// docs/model.md section 3, with h = rho0 / 2.
    pub fn new(p: &Params, geometry: &HullGeometry) -> Self {
        let d = &p.hydrodynamics;
        let rho = p.water.density;
        let h = 0.5 * rho;
        let l = p.hull.length;
        let u = d.surge_speed;
        let (z_wdot, z_qdot, m_wdot, m_qdot) = match d.preset {
            HydroPreset::Paper => (
                d.z_wdot * h * l.powi(3),
                d.z_qdot * h * l.powi(4),
                d.m_wdot * h * l.powi(4),
                d.m_qdot * h * l.powi(5),
            ),
            // Slender-body strip theory, m_a(x) = rho pi r(x)^2.
            HydroPreset::Strip => (
                -rho * geometry.volume,
                rho * geometry.volume_first_moment,
                rho * geometry.volume_first_moment,
                -rho * geometry.volume_second_moment,
            ),
        };
        Derivatives {
            z_wdot,
            z_qdot,
            m_wdot,
            m_qdot,
            z_w: d.z_w * h * l * l * u,
            z_q: d.z_q * h * l.powi(3) * u,
            m_w: d.m_w * h * l.powi(3) * u,
            m_q: d.m_q * h * l.powi(4) * u,
        }
    }
}

/// The AUV's constants, derived once from the parameters.
#[derive(Debug, Clone, PartialEq)]
pub struct Auv {
    pub geometry: HullGeometry,
    pub water: WaterColumn,
    /// Neutral mass m = rho0 V0 (kg).
    pub mass: f64,
    /// Pitch inertia of the hull as a uniform solid (kg m^2).
    pub pitch_inertia: f64,
    pub derivatives: Derivatives,
    pub surge_speed: f64,
    pub cg_x: f64,
    pub cb_x: f64,
    pub cb_z: f64,
    pub trim_moment: f64,
    pub forward_arm: f64,
    pub aft_arm: f64,
    /// Inverse of the 2x2 rigid-body plus added mass matrix.
    pub mass_matrix_inverse: [[f64; 2]; 2],
    /// Cumulative diameter moments for the cross-flow drag integrals.
    pub drag: DragIntegrals,
}

impl Auv {
    pub fn new(p: &Params) -> Self {
        let geometry = HullGeometry::new(&p.hull);
        let rho0 = p.water.density;
        let mass = rho0 * geometry.volume;
        let pitch_inertia = rho0 * geometry.pitch_inertia_per_density;
        let derivatives = Derivatives::new(p, &geometry);
        let xg = p.mass.cg_x;
        let m11 = mass - derivatives.z_wdot;
        let m12 = -(mass * xg + derivatives.z_qdot);
        let m21 = -(mass * xg + derivatives.m_wdot);
        let m22 = pitch_inertia - derivatives.m_qdot;
        let det = m11 * m22 - m12 * m21;
        let mass_matrix_inverse = [[m22 / det, -m12 / det], [-m21 / det, m11 / det]];
        let drag = DragIntegrals::new(&p.hull, geometry.cb_from_nose, p.hydrodynamics.drag_table_intervals);
        Auv {
            geometry,
            water: WaterColumn::new(p),
            mass,
            pitch_inertia,
            derivatives,
            surge_speed: p.hydrodynamics.surge_speed,
            cg_x: xg,
            cb_x: p.mass.cb_x,
            cb_z: p.mass.cb_z,
            trim_moment: p.mass.trim_moment,
            forward_arm: p.vbs.forward_tank_arm,
            aft_arm: p.vbs.aft_tank_arm,
            mass_matrix_inverse,
            drag,
        }
    }

    /// The density, displaced volume and relative heave velocity of lanes `0..count`, with the
    /// density law given. The water column's option is the same for every lane, so the caller
    /// picks it once and each loop is free of branches: in one loop over both cases the
    /// compiler evaluated the pycnocline's tanh (two divisions) in every lane and selected,
    /// about a tenth of the stepper's time without a pycnocline.
    #[inline(always)]
    fn water_column(
        &self,
        c: &BlockConditions,
        s: &[Lanes; 6],
        t: &Lanes,
        density: impl Fn(f64, f64) -> f64,
        out: &mut ColumnAtLanes,
        count: usize,
    ) {
        let count = count.min(LANES);
        for l in 0..count {
            out.rho[l] = density(c.water_density[l], s[Z][l]);
            out.volume[l] = self.water.volume(self.geometry.volume, c.water_density[l], s[Z][l]);
            out.w_r[l] = s[W][l] - self.water.current(&c.lane(l), t[l]);
        }
    }

    /// Cross-flow drag sums for relative heave velocity w_r and pitch rate q, per unit
    /// (1/2 rho C_D): (integral of b w_l|w_l| dx, integral of b w_l|w_l| x dx).
    #[inline(always)]
    pub fn drag_sums(&self, w_r: f64, q: f64) -> (f64, f64) {
        self.drag.integrals(w_r, q)
    }

    /// External force Z and moment M (without the inertial terms); `sin_cos` is that of theta.
    #[inline(always)]
    pub fn force_moment(&self, c: &Conditions, s: &State, t: f64, sin_cos: (f64, f64)) -> (f64, f64) {
        let g = self.water.gravity;
        let d = &self.derivatives;
        let (w, q, z) = (s[W], s[Q], s[Z]);
        let (sin_t, cos_t) = sin_cos;
        let rho = self.water.density(c.water_density, z);
        let volume = self.water.volume(self.geometry.volume, c.water_density, z);
        let weight = self.mass * g;
        let buoyancy = rho * g * volume;
        // (W - B) as g (m - rho V), so that a neutral vehicle in its own water is exactly neutral.
        let net_weight = g * (self.mass - rho * volume);
        let ballast_weight = g * (s[M1] + s[M2] + c.trim_mass - c.released_mass);
        let w_r = w - self.water.current(c, t);
        let (drag_f, drag_m) = if c.drag_coefficient == 0.0 {
            (0.0, 0.0)
        } else {
            self.drag_sums(w_r, q)
        };
        let half_rho_cd = 0.5 * rho * c.drag_coefficient;
        let u = self.surge_speed;
        let force =
            d.z_w * w + (self.mass * u + d.z_q) * q + (net_weight + ballast_weight) * cos_t - half_rho_cd * drag_f;
        let moment =
            d.m_w * w + (d.m_q - self.mass * self.cg_x * u) * q + (self.cg_x * weight - self.cb_x * buoyancy) * cos_t
                - (c.cg_z * weight - self.cb_z * buoyancy) * sin_t
                + g * (-self.forward_arm * s[M1] + self.aft_arm * s[M2]) * cos_t
                + half_rho_cd * drag_m
                + self.trim_moment;
        (force, moment)
    }
}

impl Dynamics for Auv {
    const TANKS: usize = 2;

    fn water(&self) -> &WaterColumn {
        &self.water
    }

    #[inline(always)]
    fn derivatives(&self, c: &Conditions, s: &State, flow: &[f64; 2], t: f64) -> State {
        let (sin_t, cos_t) = crate::trig::sincos(s[THETA]);
        let (force, moment) = self.force_moment(c, s, t, (sin_t, cos_t));
        let mi = &self.mass_matrix_inverse;
        [
            mi[0][0] * force + mi[0][1] * moment,
            mi[1][0] * force + mi[1][1] * moment,
            s[Q],
            -self.surge_speed * sin_t + s[W] * cos_t,
            flow[0],
            flow[1],
        ]
    }

    /// The same arithmetic as [`Auv::derivatives`], lane-parallel: each step is a loop over the
    /// lanes of a block, so the compiler vectorises it.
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
        let g = self.water.gravity;
        let d = &self.derivatives;
        let u = self.surge_speed;
        let mi = &self.mass_matrix_inverse;
        let weight = self.mass * g;
        let mut sin_t = [0.0; LANES];
        let mut cos_t = [0.0; LANES];
        for l in 0..count {
            (sin_t[l], cos_t[l]) = crate::trig::sincos(s[THETA][l]);
        }
        let mut column = ColumnAtLanes {
            rho: [0.0; LANES],
            volume: [0.0; LANES],
            w_r: [0.0; LANES],
        };
        match self.water.pycnocline {
            None => self.water_column(c, s, t, |surface_density, _| surface_density, &mut column, count),
            Some(_) => self.water_column(
                c,
                s,
                t,
                |surface_density, z| self.water.density(surface_density, z),
                &mut column,
                count,
            ),
        }
        let ColumnAtLanes { rho, volume, w_r } = column;
        let mut drag_f = [0.0; LANES];
        let mut drag_m = [0.0; LANES];
        self.drag.integrals_block(&w_r, &s[Q], &mut drag_f, &mut drag_m, count);
        for l in 0..count {
            let (w, q) = (s[W][l], s[Q][l]);
            let buoyancy = rho[l] * g * volume[l];
            let net_weight = g * (self.mass - rho[l] * volume[l]);
            let ballast_weight = g * (s[M1][l] + s[M2][l] + c.trim_mass[l] - c.released_mass[l]);
            let half_rho_cd = 0.5 * rho[l] * c.drag_coefficient[l];
            let force = d.z_w * w + (self.mass * u + d.z_q) * q + (net_weight + ballast_weight) * cos_t[l]
                - half_rho_cd * drag_f[l];
            let moment = d.m_w * w
                + (d.m_q - self.mass * self.cg_x * u) * q
                + (self.cg_x * weight - self.cb_x * buoyancy) * cos_t[l]
                - (c.cg_z[l] * weight - self.cb_z * buoyancy) * sin_t[l]
                + g * (-self.forward_arm * s[M1][l] + self.aft_arm * s[M2][l]) * cos_t[l]
                + half_rho_cd * drag_m[l]
                + self.trim_moment;
            out[W][l] = mi[0][0] * force + mi[0][1] * moment;
            out[Q][l] = mi[1][0] * force + mi[1][1] * moment;
            out[THETA][l] = q;
            out[Z][l] = -u * sin_t[l] + w * cos_t[l];
            out[M1][l] = flow[0][l];
            out[M2][l] = flow[1][l];
        }
    }
}

/// The water column at each lane of a block: the density (kg/m^3), the displaced volume (m^3)
/// and the heave velocity relative to the current (m/s), down positive.
struct ColumnAtLanes {
    rho: Lanes,
    volume: Lanes,
    w_r: Lanes,
}
