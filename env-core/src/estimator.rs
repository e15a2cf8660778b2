//! The classical controller beside the step: the tuned LQG's steady-state Kalman filter and its
//! state feedback, run per environment inside the kernel (docs/model.md section 12).
//!
//! The design (the linearisation, the Riccati solutions) is the baselines crate's: env-core
//! does not depend on it, so the design arrives as parameters ([`Estimator`], the parameter
//! tree's `estimator`), which the bindings fill from the tuned LQG of the same parameters. What
//! runs here is the LQG's per-step arithmetic, in its order, so that the residual action mode
//! with a zero action is the LQG baseline bit for bit:
//!
//! - the measurement y: the observation's heave velocity, pitch rate, pitch, depth error and
//!   ballasts as the observation row holds them (scaled, clipped, rounded to f32 and scaled
//!   back), minus the hover point;
//! - the prior: y at an episode's first step (or after a non-finite prediction), else
//!   A_d x + B_d u with the command u that the pumps were given over the last step (kg/s);
//! - the estimate x = prior + M (y - prior), M the filter gain;
//! - the LQG's command -K x / Q_max, clipped to [-1, 1].

use serde::{Deserialize, Serialize};

use crate::error::{Error, Result};
use crate::observation::{Entry, Measured, Scales};

/// States of the estimate: [w, q, theta, z - target, m1, m2] as deviations from hover.
pub const STATES: usize = 6;
/// Pump inputs.
pub const INPUTS: usize = 2;

/// The tuned LQG's design as the kernel runs it (SI units, deviations from the hover point).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Estimator {
    /// The hover point [w, q, theta, z - target, m1, m2].
    pub equilibrium: [f64; STATES],
    /// Zero-order-hold state matrix at the control period.
    pub a_d: [[f64; STATES]; STATES],
    /// Zero-order-hold input matrix (per kg/s of each pump).
    pub b_d: [[f64; INPUTS]; STATES],
    /// The steady-state Kalman filter gain M (estimate = prior + M (y - prior)).
    pub filter_gain: [[f64; STATES]; STATES],
    /// The digital LQR gain K (u = -K x, kg/s).
    pub gain: [[f64; STATES]; INPUTS],
}

/// The parameters' estimator when the residual action mode or the estimate observation runs
/// it (validation makes sure it is there then).
pub fn in_use(p: &crate::params::Params) -> Option<&Estimator> {
    let used = p.action.mode == crate::params::ActionMode::Residual || p.observation.estimate;
    p.estimator.as_ref().filter(|_| used)
}

/// The observation entries the filter measures, in state order but the depth error (from
/// [`Measured::depth_error`]).
const MEASURED: [Entry; STATES] = [
    Entry::HeaveVelocity,
    Entry::PitchRate,
    Entry::Pitch,
    Entry::DepthError,
    Entry::Ballast(0),
    Entry::Ballast(1),
];

#[inline(always)]
fn mat_vec(m: &[[f64; STATES]; STATES], x: &[f64; STATES]) -> [f64; STATES] {
    let mut y = [0.0; STATES];
    for (yi, row) in y.iter_mut().zip(m.iter()) {
        *yi = row.iter().zip(x.iter()).map(|(a, b)| a * b).sum();
    }
    y
}

impl Estimator {
    /// Every entry finite.
    pub fn validate(&self) -> Result<()> {
        let all = self
            .equilibrium
            .iter()
            .chain(self.a_d.iter().flatten())
            .chain(self.b_d.iter().flatten())
            .chain(self.filter_gain.iter().flatten())
            .chain(self.gain.iter().flatten());
        for x in all {
            if !x.is_finite() {
                return Err(Error::param("estimator", x, "every matrix entry must be finite"));
            }
        }
        Ok(())
    }

    /// The measurement of the filter from what the observation row shows (each entry as the
    /// row holds it, an f32 of its scaled value, scaled back), minus the hover point.
    #[inline(always)]
    pub fn measurement(&self, scales: &Scales, m: &Measured) -> [f64; STATES] {
        let mut y = [0.0; STATES];
        for (k, e) in MEASURED.into_iter().enumerate() {
            let s = scales.of(e);
            let seen = ((m.value(e) / s).clamp(-1.0, 1.0) as f32) as f64 * s;
            y[k] = if e == Entry::DepthError {
                seen
            } else {
                seen - self.equilibrium[k]
            };
        }
        y
    }

    /// The estimate after a measurement `y`, from the prior (`None`: an episode's first step,
    /// the prior is y).
    #[inline(always)]
    pub fn correct(&self, prior: Option<[f64; STATES]>, y: &[f64; STATES]) -> [f64; STATES] {
        let prior = prior.unwrap_or(*y);
        let mut innovation = [0.0; STATES];
        for k in 0..STATES {
            innovation[k] = y[k] - prior[k];
        }
        let correction = mat_vec(&self.filter_gain, &innovation);
        let mut post = [0.0; STATES];
        for k in 0..STATES {
            post[k] = prior[k] + correction[k];
        }
        post
    }

    /// The prior of the next step from the estimate and the pump commands of the step between
    /// (in [-1, 1] of `max_flow`); `None` when it is not finite (the next step restarts).
    #[inline(always)]
    pub fn predict(&self, post: &[f64; STATES], command: &[f64; INPUTS], max_flow: f64) -> Option<[f64; STATES]> {
        let applied = [command[0] * max_flow, command[1] * max_flow];
        let mut next = mat_vec(&self.a_d, post);
        for (k, nk) in next.iter_mut().enumerate() {
            *nk += self.b_d[k][0] * applied[0] + self.b_d[k][1] * applied[1];
        }
        next.iter().all(|x| x.is_finite()).then_some(next)
    }

    /// The LQG's pump commands at the estimate: -K x / Q_max, clipped to [-1, 1] (NaN: 0).
    #[inline(always)]
    pub fn command(&self, post: &[f64; STATES], max_flow: f64) -> [f64; INPUTS] {
        let mut out = [0.0; INPUTS];
        for (o, row) in out.iter_mut().zip(self.gain.iter()) {
            let u = -row.iter().zip(post.iter()).map(|(a, b)| a * b).sum::<f64>();
            let c = u / max_flow;
            *o = if c.is_nan() { 0.0 } else { c.clamp(-1.0, 1.0) };
        }
        out
    }
}
