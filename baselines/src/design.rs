//! Controller designs: the paper's LQR (continuous, eq. 38, and its digital twin at the control
//! period, docs/model.md section 10) and the steady-state Kalman filter of the LQG.

use crate::error::{Error, Result};
use crate::riccati::{c2d, care_residual, dare_residual, dlqe, dlqr, lqr, spectral_abscissa, spectral_radius};
use env_core::params::{Params, Vehicle};
use env_core::Linearization;
use nalgebra::DMatrix;

/// State dimension [w, q, theta, z, m1, m2].
pub const NX: usize = 6;
/// Inputs: the two ballast rates (kg/s).
pub const NU: usize = 2;

/// The paper's state weights (eq. 38), state order [w, q, theta, z, m1, m2].
pub const PAPER_Q: [f64; NX] = [2.0e3, 3.0e3, 1.0e3, 1.0e3, 0.9e3, 0.9e3];
/// The paper's input weights (eq. 38).
pub const PAPER_R: [f64; NU] = [60.0, 60.0];

/// Default process noise of the LQG's Kalman filter, one sigma per square-root second, state
/// order [w (m/s), q (rad/s), theta (rad), z (m), m1, m2 (kg)]: what the linear model leaves
/// out. Heave: the quadratic drag, currents of a few cm/s and payload changes (a 0.5 kg
/// release changes the heave acceleration by about 3e-3 m/s²); pitch rate: the drag moment and
/// the pumps' unequal flows; ballast: the pump's valve delay, slew and pressure limit, which make
/// the realised flow differ from the command by up to Q_max x 0.5 s ≈ 0.04 kg at a reversal;
/// theta and z are kinematic, so only a small floor.
pub const DEFAULT_PROCESS_NOISE: [f64; NX] = [2.0e-3, 2.0e-4, 1.0e-5, 1.0e-4, 1.0e-2, 1.0e-2];

/// Smallest measurement sigma the filter assumes (when the sensors are off), per state.
const MEASUREMENT_FLOOR: [f64; NX] = [1.0e-5, 1.0e-6, 1.0e-6, 1.0e-5, 1.0e-5, 1.0e-5];

/// The depth a design linearises at: the target depth, or the middle of a target range.
pub fn design_depth(params: &Params) -> f64 {
    match params.episode.target_depth_range {
        Some([lo, hi]) => 0.5 * (lo + hi),
        None => params.episode.target_depth,
    }
}

pub(crate) type Mat6 = [[f64; NX]; NX];
pub(crate) type Gain = [[f64; NX]; NU];

pub(crate) fn dm<const R: usize, const C: usize>(m: &[[f64; C]; R]) -> DMatrix<f64> {
    DMatrix::from_fn(R, C, |i, j| m[i][j])
}

pub(crate) fn arr<const R: usize, const C: usize>(m: &DMatrix<f64>) -> [[f64; C]; R] {
    let mut out = [[0.0; C]; R];
    for (i, row) in out.iter_mut().enumerate() {
        for (j, x) in row.iter_mut().enumerate() {
            *x = m[(i, j)];
        }
    }
    out
}

fn diag<const N: usize>(d: &[f64; N]) -> DMatrix<f64> {
    DMatrix::from_fn(N, N, |i, j| if i == j { d[i] } else { 0.0 })
}

fn check_weights(name: &str, w: &[f64], strictly: bool) -> Result<()> {
    for &x in w {
        if !x.is_finite() || x < 0.0 || (strictly && x == 0.0) {
            return Err(Error::InvalidOption {
                name: name.into(),
                message: format!(
                    "must be finite and {}, got {w:?}",
                    if strictly { "positive" } else { "non-negative" }
                ),
            });
        }
    }
    Ok(())
}

/// The paper's LQR, designed on the linearisation about neutral hover at `target_depth`.
#[derive(Debug, Clone, PartialEq)]
pub struct LqrDesign {
    pub target_depth: f64,
    /// Control period T of the digital design (s).
    pub control_period: f64,
    /// Diagonal of Q and R.
    pub q: [f64; NX],
    pub r: [f64; NU],
    /// The linearisation dx/dt = A (x - x_eq) + B u.
    pub a: Mat6,
    pub b: [[f64; NU]; NX],
    pub equilibrium: [f64; NX],
    /// K = lqr(A, B, Q, R): the paper's continuous-time design, u = -K (x - x_eq).
    pub gain_continuous: Gain,
    /// Its Riccati solution.
    pub riccati_continuous: Mat6,
    /// Zero-order hold of (A, B) at the control period.
    pub a_d: Mat6,
    pub b_d: [[f64; NU]; NX],
    /// K_d = dlqr(A_d, B_d, Q T, R T): the digital LQR applied once per control period.
    pub gain_digital: Gain,
    pub riccati_digital: Mat6,
}

impl LqrDesign {
    /// The paper's weights at the parameters' control period.
    pub fn paper(params: &Params, target_depth: f64) -> Result<Self> {
        Self::new(params, target_depth, PAPER_Q, PAPER_R, params.timing.control_period)
    }

    /// Any diagonal weights and control period.
    pub fn new(params: &Params, target_depth: f64, q: [f64; NX], r: [f64; NU], control_period: f64) -> Result<Self> {
        if params.vehicle != Vehicle::Auv {
            return Err(Error::InvalidOption {
                name: "vehicle".into(),
                message: "the LQR baselines are designed for the AUV".into(),
            });
        }
        check_weights("q", &q, false)?;
        check_weights("r", &r, true)?;
        if !(control_period.is_finite() && control_period > 0.0) {
            return Err(Error::InvalidOption {
                name: "control_period".into(),
                message: format!("must be positive, got {control_period}"),
            });
        }
        let Linearization { a, b, equilibrium } = env_core::linearize(params, target_depth)?;
        Self::from_linearization(target_depth, &a, &b, equilibrium, q, r, control_period)
    }

    /// From a given linearisation (for tests and studies).
    pub fn from_linearization(
        target_depth: f64,
        a: &Mat6,
        b: &[[f64; NU]; NX],
        equilibrium: [f64; NX],
        q: [f64; NX],
        r: [f64; NU],
        control_period: f64,
    ) -> Result<Self> {
        let (am, bm) = (dm(a), dm(b));
        let (qm, rm) = (diag(&q), diag(&r));
        let (k, x) = lqr(&am, &bm, &qm, &rm)?;
        let (ad, bd) = c2d(&am, &bm, control_period)?;
        let (kd, xd) = dlqr(&ad, &bd, &(&qm * control_period), &(&rm * control_period))?;
        Ok(LqrDesign {
            target_depth,
            control_period,
            q,
            r,
            a: *a,
            b: *b,
            equilibrium,
            gain_continuous: arr(&k),
            riccati_continuous: arr(&x),
            a_d: arr(&ad),
            b_d: arr(&bd),
            gain_digital: arr(&kd),
            riccati_digital: arr(&xd),
        })
    }

    /// Relative residual of the continuous Riccati equation at the stored solution.
    pub fn care_residual(&self) -> f64 {
        care_residual(
            &dm(&self.a),
            &dm(&self.b),
            &diag(&self.q),
            &diag(&self.r),
            &dm(&self.riccati_continuous),
        )
    }

    /// Relative residual of the discrete Riccati equation at the stored solution.
    pub fn dare_residual(&self) -> f64 {
        let t = self.control_period;
        dare_residual(
            &dm(&self.a_d),
            &dm(&self.b_d),
            &(diag(&self.q) * t),
            &(diag(&self.r) * t),
            &dm(&self.riccati_digital),
        )
    }

    /// Eigenvalues of A - BK (continuous design).
    pub fn closed_loop_poles(&self) -> Vec<(f64, f64)> {
        let acl = dm(&self.a) - dm(&self.b) * dm(&self.gain_continuous);
        acl.complex_eigenvalues().iter().map(|l| (l.re, l.im)).collect()
    }

    /// Largest real part of the eigenvalues of A - BK.
    pub fn continuous_abscissa(&self) -> f64 {
        spectral_abscissa(&(dm(&self.a) - dm(&self.b) * dm(&self.gain_continuous)))
    }

    /// Spectral radius of A_d - B_d K_d.
    pub fn digital_radius(&self) -> f64 {
        spectral_radius(&(dm(&self.a_d) - dm(&self.b_d) * dm(&self.gain_digital)))
    }

    /// Spectral radius of A_d - B_d K, the continuous gain applied once per period (for the
    /// record: docs/model.md section 10 says it chatters).
    pub fn continuous_gain_sampled_radius(&self) -> f64 {
        spectral_radius(&(dm(&self.a_d) - dm(&self.b_d) * dm(&self.gain_continuous)))
    }
}

/// Measurement sigmas of the sensor model, in state order [w, q, theta, z, m1, m2]: the white
/// noise, with the depth quantisation added as a uniform error (q²/12); biases are constant in an
/// episode, so they are not white noise and are left out. With the sensors off, small floors.
pub fn measurement_noise(params: &Params) -> [f64; NX] {
    let s = &params.sensors;
    let raw = if s.enabled {
        let quant = |e: &env_core::params::SensorError| (e.noise * e.noise + e.quantum * e.quantum / 12.0).sqrt();
        [
            quant(&s.heave_velocity),
            quant(&s.pitch_rate),
            quant(&s.pitch),
            quant(&s.depth),
            quant(&s.ballast),
            quant(&s.ballast),
        ]
    } else {
        [0.0; NX]
    };
    let mut out = [0.0; NX];
    for i in 0..NX {
        out[i] = raw[i].max(MEASUREMENT_FLOOR[i]);
    }
    out
}

/// The LQG's steady-state Kalman filter at the control period, on the discretised linearisation
/// with every state measured (C = I: depth, heave velocity, pitch, pitch rate, both ballasts).
#[derive(Debug, Clone, PartialEq)]
pub struct KalmanDesign {
    /// Process noise sigma per square-root second, state order.
    pub process_noise: [f64; NX],
    /// Measurement noise sigma, state order.
    pub measurement_noise: [f64; NX],
    /// QN = diag(process_noise²) T (per-step process covariance, G = I).
    pub qn: [f64; NX],
    /// RN = diag(measurement_noise²).
    pub rn: [f64; NX],
    /// Predictor gain L = dlqe(A_d, I, I, QN, RN): x̂⁻[k+1] = A_d x̂⁻[k] + B_d u[k] + L (y[k] - x̂⁻[k]).
    pub predictor_gain: Mat6,
    /// Filter (current-estimate) gain M = P (P + RN)⁻¹, with L = A_d M.
    pub filter_gain: Mat6,
    /// A-priori steady-state covariance P.
    pub covariance: Mat6,
}

impl KalmanDesign {
    pub fn new(lqr: &LqrDesign, process_noise: [f64; NX], measurement_noise: [f64; NX]) -> Result<Self> {
        check_weights("process_noise", &process_noise, true)?;
        check_weights("measurement_noise", &measurement_noise, true)?;
        let t = lqr.control_period;
        let mut qn = [0.0; NX];
        let mut rn = [0.0; NX];
        for i in 0..NX {
            qn[i] = process_noise[i] * process_noise[i] * t;
            rn[i] = measurement_noise[i] * measurement_noise[i];
        }
        let ad = dm(&lqr.a_d);
        let eye = DMatrix::<f64>::identity(NX, NX);
        let (l, p) = dlqe(&ad, &eye, &eye, &diag(&qn), &diag(&rn))?;
        let m = &p
            * (&p + diag(&rn))
                .lu()
                .try_inverse()
                .ok_or_else(|| Error::Solver("P + RN is singular".into()))?;
        Ok(KalmanDesign {
            process_noise,
            measurement_noise,
            qn,
            rn,
            predictor_gain: arr(&l),
            filter_gain: arr(&m),
            covariance: arr(&p),
        })
    }

    /// With the default process noise and the parameters' sensor model.
    pub fn default_for(lqr: &LqrDesign, params: &Params) -> Result<Self> {
        Self::new(lqr, DEFAULT_PROCESS_NOISE, measurement_noise(params))
    }

    /// Spectral radius of the estimator error dynamics A_d - L.
    pub fn estimator_radius(&self, lqr: &LqrDesign) -> f64 {
        spectral_radius(&(dm(&lqr.a_d) - dm(&self.predictor_gain)))
    }
}

/// An LQG's design as env-core's [`env_core::estimator::Estimator`] (the parameters'
/// `estimator`), which the core runs beside the step for the residual action mode and the
/// estimate observation: the LQR's equilibrium, zero-order-hold matrices and digital gain, and
/// the Kalman filter gain.
pub fn estimator(lqr: &LqrDesign, kalman: &KalmanDesign) -> env_core::estimator::Estimator {
    env_core::estimator::Estimator {
        equilibrium: lqr.equilibrium,
        a_d: lqr.a_d,
        b_d: lqr.b_d,
        filter_gain: kalman.filter_gain,
        gain: lqr.gain_digital,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_design_is_stable_and_solves_its_riccati_equations() {
        let d = LqrDesign::paper(&Params::auv(), 60.0).unwrap();
        assert!(d.care_residual() < 1e-12, "{}", d.care_residual());
        assert!(d.dare_residual() < 1e-12, "{}", d.dare_residual());
        assert!(d.continuous_abscissa() < 0.0, "{:?}", d.closed_loop_poles());
        assert!(d.digital_radius() < 1.0);
        // The paper's poles: a fast ballast pair near -3.9 rad/s (docs/model.md section 10).
        let fastest = d.closed_loop_poles().iter().map(|p| p.0).fold(0.0, f64::min);
        assert!(fastest < -1.0 && fastest > -10.0, "{:?}", d.closed_loop_poles());
    }

    #[test]
    fn kalman_design_is_consistent() {
        let p = Params::auv();
        let d = LqrDesign::paper(&p, 60.0).unwrap();
        let kf = KalmanDesign::default_for(&d, &p).unwrap();
        assert!(kf.estimator_radius(&d) < 1.0);
        // L = A_d M.
        let l = dm(&d.a_d) * dm(&kf.filter_gain);
        assert!((l - dm(&kf.predictor_gain)).abs().max() < 1e-12);
    }

    #[test]
    fn bad_options_are_refused() {
        let p = Params::auv();
        assert!(LqrDesign::new(&p, 60.0, PAPER_Q, [0.0, 60.0], 1.0).is_err());
        assert!(LqrDesign::new(&p, 60.0, PAPER_Q, PAPER_R, 0.0).is_err());
        assert!(LqrDesign::paper(&Params::buoy(), 1.0).is_err());
        assert!(LqrDesign::paper(&p, -1.0).is_err());
    }
}
