//! Linearisation of the AUV about neutral hover at a target depth, for the LQR baselines.
//! State order [w, q, theta, z, m1, m2]; inputs the two ballast rates (kg/s).

use crate::auv::Auv;
use crate::error::{Error, Result};
use crate::model::{Conditions, Dynamics, State, M1, M2, Z};
use crate::params::{Params, Vehicle};

/// dx/dt = a (x - x0) + b u about `equilibrium`.
#[derive(Debug, Clone, PartialEq)]
pub struct Linearization {
    pub a: [[f64; 6]; 6],
    pub b: [[f64; 2]; 6],
    /// The hover point: at rest, level, at the target depth, with the ballast that makes the
    /// vehicle neutral in force and moment there (zero in uniform, incompressible water).
    pub equilibrium: State,
}

/// The nominal conditions: no randomisation, no current, no payload released.
pub fn nominal_conditions(p: &Params) -> Conditions {
    Conditions {
        drag_coefficient: p.hydrodynamics.drag_coefficient,
        cg_z: p.mass.cg_z,
        trim_mass: p.mass.trim_mass,
        water_density: p.water.density,
        current_amplitude: 0.0,
        current_omega: 0.0,
        current_phase: 0.0,
        released_mass: 0.0,
    }
}

fn check_auv(p: &Params, target_depth: f64) -> Result<()> {
    if p.vehicle != Vehicle::Auv {
        return Err(Error::InvalidOption {
            name: "vehicle".into(),
            message: "the linearisation is defined for the AUV".into(),
        });
    }
    if !(target_depth.is_finite() && target_depth > 0.0 && target_depth <= p.episode.crush_depth) {
        return Err(Error::InvalidOption {
            name: "target_depth".into(),
            message: format!("must be in (0, {}] m, got {target_depth}", p.episode.crush_depth),
        });
    }
    Ok(())
}

/// Neutral-hover ballast at depth z0.
pub fn equilibrium(p: &Params, auv: &Auv, target_depth: f64) -> Result<State> {
    let c = nominal_conditions(p);
    let g = auv.water.gravity;
    let rho = auv.water.density(c.water_density, target_depth);
    let volume = auv.water.volume(auv.geometry.volume, c.water_density, target_depth);
    let total = rho * volume - auv.mass - c.trim_mass;
    let (weight, buoyancy) = (auv.mass * g, rho * g * volume);
    let k = -(auv.cg_x * weight - auv.cb_x * buoyancy + auv.trim_moment) / g;
    let (l1, l2) = (auv.forward_arm, auv.aft_arm);
    let m2 = (k + l1 * total) / (l1 + l2);
    let m1 = total - m2;
    let cap = p.vbs.tank_capacity;
    if m1.abs() > cap || m2.abs() > cap {
        return Err(Error::InvalidOption {
            name: "target_depth".into(),
            message: format!("no neutral hover within the tanks at {target_depth} m (needs ballast {m1:.3}, {m2:.3} kg, capacity {cap} kg)"),
        });
    }
    Ok([0.0, 0.0, 0.0, target_depth, m1, m2])
}

/// Analytic Jacobians of the full model at neutral hover.
pub fn linearize(p: &Params, target_depth: f64) -> Result<Linearization> {
    check_auv(p, target_depth)?;
    let auv = Auv::new(p);
    let x0 = equilibrium(p, &auv, target_depth)?;
    let c = nominal_conditions(p);
    let g = auv.water.gravity;
    let d = &auv.derivatives;
    let u = auv.surge_speed;
    let rho = auv.water.density(c.water_density, target_depth);
    let volume = auv.water.volume(auv.geometry.volume, c.water_density, target_depth);
    let dvolume = -auv.geometry.volume * auv.water.compressibility * c.water_density * g;
    // d(rho V)/dz; the drag terms have zero slope at rest (w|w| is flat at 0).
    let d_rho_v = auv.water.density_gradient(target_depth) * volume + rho * dvolume;
    let weight = auv.mass * g;
    let buoyancy = rho * g * volume;
    let dz = [d.z_w, auv.mass * u + d.z_q, 0.0, -g * d_rho_v, g, g];
    let dm = [
        d.m_w,
        d.m_q - auv.mass * auv.cg_x * u,
        -(c.cg_z * weight - auv.cb_z * buoyancy),
        -auv.cb_x * g * d_rho_v,
        -g * auv.forward_arm,
        g * auv.aft_arm,
    ];
    let mi = auv.mass_matrix_inverse;
    let mut a = [[0.0; 6]; 6];
    for j in 0..6 {
        a[0][j] = mi[0][0] * dz[j] + mi[0][1] * dm[j];
        a[1][j] = mi[1][0] * dz[j] + mi[1][1] * dm[j];
    }
    a[2][1] = 1.0;
    a[3][0] = 1.0;
    a[3][2] = -u;
    let mut b = [[0.0; 2]; 6];
    b[M1][0] = 1.0;
    b[M2][1] = 1.0;
    Ok(Linearization { a, b, equilibrium: x0 })
}

/// Central differences of the full nonlinear model at the same point (the check of
/// [`linearize`]).
pub fn linearize_numeric(p: &Params, target_depth: f64) -> Result<Linearization> {
    check_auv(p, target_depth)?;
    let auv = Auv::new(p);
    let x0 = equilibrium(p, &auv, target_depth)?;
    let c = nominal_conditions(p);
    let f = |x: &State, u: &[f64; 2]| auv.derivatives(&c, x, u, 0.0);
    let mut a = [[0.0; 6]; 6];
    for j in 0..6 {
        let h = 1e-6 * x0[j].abs().max(1.0);
        let (mut xp, mut xm) = (x0, x0);
        xp[j] += h;
        xm[j] -= h;
        let (fp, fm) = (f(&xp, &[0.0; 2]), f(&xm, &[0.0; 2]));
        for i in 0..6 {
            a[i][j] = (fp[i] - fm[i]) / (2.0 * h);
        }
    }
    let mut b = [[0.0; 2]; 6];
    for j in 0..2 {
        let (mut up, mut um) = ([0.0; 2], [0.0; 2]);
        up[j] = 1e-6;
        um[j] = -1e-6;
        let (fp, fm) = (f(&x0, &up), f(&x0, &um));
        for i in 0..6 {
            b[i][j] = (fp[i] - fm[i]) / 2e-6;
        }
    }
    let _ = Z;
    Ok(Linearization { a, b, equilibrium: x0 })
}
