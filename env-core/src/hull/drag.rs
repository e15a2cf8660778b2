//! The cross-flow drag integrals of eqs. 18-19 (docs/model.md section 3), evaluated exactly
//! from cumulative moments of the local diameter b(x):
//!
//! ```text
//! F_k(x) = integral from the tail end to x of b(xi) xi^k dxi,     k = 0, 1, 2, 3.
//! ```
//!
//! The local cross-flow velocity w_l = w_r - x q is linear in x, so it changes sign only at
//! x* = w_r / q, and on either side of x* the integrand b w_l |w_l| x^m is +-b (w_r - x q)^2 x^m,
//! a combination of the moments: the kink that makes a fixed quadrature converge only as n^-2
//! costs nothing here. How F_k(x*) is found is the only thing that differs between hulls:
//! closed forms for the paper's hull family ([`ClosedMoments`]), a table for any other
//! ([`MomentTable`]).

// Lane loops index several arrays in step so that they vectorise.
#![allow(clippy::needless_range_loop)]

use super::closed_moments::ClosedMoments;
use super::moment_table::MomentTable;
use crate::model::{Lanes, LANES};
use crate::params::Hull;

/// How the cumulative diameter moments are evaluated, chosen once per hull.
// Built once per parameter set and read in every RK4 stage: the closed form's coefficients
// stay inline (no pointer to chase), and the table's nodes are on the heap anyway.
#[allow(clippy::large_enum_variant)]
#[derive(Debug, Clone, PartialEq)]
pub enum DragIntegrals {
    /// Elliptic nose (n_n = 2) and a tail exponent of 1, 2 or 3: exact to rounding, no table.
    Closed(ClosedMoments),
    /// Any other hull: cubic Hermite interpolation of tabulated moments.
    Table(MomentTable),
}

impl DragIntegrals {
    /// The closed form where the hull admits one, else a table of `table_intervals` intervals.
    pub fn new(h: &Hull, cb_from_nose: f64, table_intervals: usize) -> Self {
        match ClosedMoments::new(h, cb_from_nose) {
            Some(closed) => DragIntegrals::Closed(closed),
            None => DragIntegrals::Table(MomentTable::new(h, cb_from_nose, table_intervals)),
        }
    }

    /// Always the table, whatever the hull (to check one evaluation against the other).
    pub fn tabulated(h: &Hull, cb_from_nose: f64, table_intervals: usize) -> Self {
        DragIntegrals::Table(MomentTable::new(h, cb_from_nose, table_intervals))
    }

    /// Whether the moments come in closed form.
    pub fn is_closed_form(&self) -> bool {
        matches!(self, DragIntegrals::Closed(_))
    }

    /// Integral of b over the whole hull (m^2): the projected side area.
    pub fn projected_area(&self) -> f64 {
        self.total()[0]
    }

    fn total(&self) -> &[f64; 4] {
        match self {
            DragIntegrals::Closed(c) => c.total(),
            DragIntegrals::Table(t) => t.total(),
        }
    }

    /// (integral of b w_l |w_l| dx, integral of b w_l |w_l| x dx) with w_l = w_r - x q.
    #[inline(always)]
    pub fn integrals(&self, w_r: f64, q: f64) -> (f64, f64) {
        let q = nonzero_pitch_rate(q);
        let split = w_r / q;
        let lower = match self {
            DragIntegrals::Closed(c) if c.is_off_hull(split) => c.off_hull(split),
            DragIntegrals::Closed(c) => c.cumulative(split),
            DragIntegrals::Table(t) => t.cumulative(split),
        };
        from_moments(&lower, self.total(), w_r, q)
    }

    /// [`DragIntegrals::integrals`] for every lane of a block, bit for bit, in loops the
    /// compiler vectorises (the closed form is branch-free arithmetic; the table's reads are
    /// a gather).
    #[inline(always)]
    pub fn integrals_block(&self, w_r: &Lanes, q: &Lanes, force: &mut Lanes, moment: &mut Lanes, count: usize) {
        let count = count.min(LANES);
        match self {
            DragIntegrals::Closed(c) => {
                let mut qe = [0.0; LANES];
                let mut split = [0.0; LANES];
                let mut any_on_hull = false;
                for l in 0..count {
                    qe[l] = nonzero_pitch_rate(q[l]);
                    split[l] = w_r[l] / qe[l];
                    any_on_hull |= !c.is_off_hull(split[l]);
                }
                // Most of the time the flow reverses off the hull in every lane (|w_r / q| is
                // metres or more): then the moments are the end values, the very bits the
                // formulas give there, without evaluating them.
                // Two loops on purpose: one shared helper taking the moments as a closure ran
                // the whole stepper at 0.55x (measured), the lane loop no longer vectorised.
                if any_on_hull {
                    let mut lower = [[0.0; LANES]; 4];
                    c.cumulative_block(&split, &mut lower);
                    for l in 0..count {
                        let f = [lower[0][l], lower[1][l], lower[2][l], lower[3][l]];
                        (force[l], moment[l]) = from_moments(&f, c.total(), w_r[l], qe[l]);
                    }
                } else {
                    for l in 0..count {
                        let lower = c.off_hull(split[l]);
                        (force[l], moment[l]) = from_moments(&lower, c.total(), w_r[l], qe[l]);
                    }
                }
            }
            DragIntegrals::Table(t) => t.integrals_block(w_r, q, force, moment, count),
        }
    }
}

/// q = 0 is the limit q -> 0+: the split point runs off the hull on the side that gives
/// w_r |w_r| times the whole-hull moments.
#[inline(always)]
pub(super) fn nonzero_pitch_rate(q: f64) -> f64 {
    if q == 0.0 {
        f64::MIN_POSITIVE
    } else {
        q
    }
}

/// The two integrals from the moments below the split point x* (clamped to the hull).
/// w_l = q (x* - x): its sign is sign(q) below x* and -sign(q) above, and the moments above
/// are the totals less those below, so with G_k = sign(q) (2 F_k(x*) - F_k(nose end)):
/// integral of b w_l |w_l| x^m dx = w_r^2 G_m - 2 w_r q G_(m+1) + q^2 G_(m+2).
#[inline(always)]
pub(super) fn from_moments(lower: &[f64; 4], total: &[f64; 4], w_r: f64, q: f64) -> (f64, f64) {
    let sq = q.signum();
    let mut g = [0.0; 4];
    for k in 0..4 {
        g[k] = sq * (2.0 * lower[k] - total[k]);
    }
    let (a, b, c) = (w_r * w_r, -2.0 * w_r * q, q * q);
    (a * g[0] + b * g[1] + c * g[2], a * g[1] + b * g[2] + c * g[3])
}
