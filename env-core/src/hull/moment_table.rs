//! Tabulated cumulative diameter moments: the drag integrals of [`super::drag`] for a hull
//! with no closed form.

// Lane loops index several arrays in step so that they vectorise.
#![allow(clippy::needless_range_loop)]

use super::drag::{from_moments, nonzero_pitch_rate};
use super::radius;
use crate::model::{Lanes, LANES};
use crate::params::Hull;
use crate::quadrature::gauss_legendre;

/// The cumulative diameter moments F_k of [`super::drag`] for any hull, tabulated on a
/// uniform grid (8-point Gauss-Legendre on each interval) and read back by cubic Hermite
/// interpolation (the integrand b x^k is the exact derivative at each node). The drag
/// integrals are then exact up to the interpolation error, which falls as the fourth power of
/// the interval: doubling the default 512 intervals changes the drag by far less than 1e-4.
#[derive(Debug, Clone, PartialEq)]
pub struct MomentTable {
    x_min: f64,
    x_max: f64,
    step: f64,
    inv_step: f64,
    /// Per node: [F_0, F_1, F_2, F_3, f_0, f_1, f_2, f_3] with f_k = b(x) x^k.
    nodes: Vec<[f64; 8]>,
    total: [f64; 4],
}

impl MomentTable {
    pub fn new(h: &Hull, cb_from_nose: f64, intervals: usize) -> Self {
        let x_min = cb_from_nose - h.length;
        let x_max = cb_from_nose;
        let step = (x_max - x_min) / intervals as f64;
        let b_at = |x: f64| 2.0 * radius(h, cb_from_nose - x);
        let (gx, gw) = gauss_legendre(8);
        let mut nodes = Vec::with_capacity(intervals + 1);
        let mut acc = [0.0f64; 4];
        for j in 0..=intervals {
            let x = if j == intervals { x_max } else { x_min + j as f64 * step };
            if j > 0 {
                let a = x_min + (j - 1) as f64 * step;
                let bnd = x;
                for (xi, wi) in gx.iter().zip(&gw) {
                    let xx = 0.5 * (a + bnd) + 0.5 * (bnd - a) * xi;
                    let f = 0.5 * (bnd - a) * wi * b_at(xx);
                    acc[0] += f;
                    acc[1] += f * xx;
                    acc[2] += f * xx * xx;
                    acc[3] += f * xx * xx * xx;
                }
            }
            let b = b_at(x);
            nodes.push([acc[0], acc[1], acc[2], acc[3], b, b * x, b * x * x, b * x * x * x]);
        }
        MomentTable {
            x_min,
            x_max,
            step,
            inv_step: 1.0 / step,
            nodes,
            total: acc,
        }
    }

    /// F_k at the nose end: the whole-hull moments.
    pub fn total(&self) -> &[f64; 4] {
        &self.total
    }

    /// F_k(x) for k = 0..3, x clamped to the hull; branch-free so that it vectorises.
    #[inline(always)]
    pub fn cumulative(&self, x: f64) -> [f64; 4] {
        let u = ((x - self.x_min) * self.inv_step).clamp(0.0, (self.nodes.len() - 1) as f64);
        let j = (u as i32).min(self.nodes.len() as i32 - 2) as usize;
        let t = u - j as f64;
        // SAFETY: j <= len - 2 by the `min` above, and the table has at least 17 nodes (16 or
        // more intervals, checked by the parameter validation), so j and j + 1 are in bounds.
        // Unchecked indexing keeps panics out of the lane loop, which is what lets it vectorise.
        let (n0, n1) = unsafe { (self.nodes.get_unchecked(j), self.nodes.get_unchecked(j + 1)) };
        self.hermite(n0, n1, t)
    }

    /// The cubic Hermite interpolant between nodes `n0` and `n1` at the fraction t of the
    /// interval.
    #[inline(always)]
    fn hermite(&self, n0: &[f64; 8], n1: &[f64; 8], t: f64) -> [f64; 4] {
        let t2 = t * t;
        let t3 = t2 * t;
        let h00 = 2.0 * t3 - 3.0 * t2 + 1.0;
        let h10 = (t3 - 2.0 * t2 + t) * self.step;
        let h01 = -2.0 * t3 + 3.0 * t2;
        let h11 = (t3 - t2) * self.step;
        let mut out = [0.0; 4];
        for k in 0..4 {
            out[k] = h00 * n0[k] + h10 * n0[4 + k] + h01 * n1[k] + h11 * n1[4 + k];
        }
        out
    }

    /// [`super::DragIntegrals::integrals`] from the table for every lane of a block, bit for
    /// bit, in loops the compiler vectorises (the table reads are a gather; the rest is
    /// lane-parallel arithmetic).
    #[inline(always)]
    pub fn integrals_block(&self, w_r: &Lanes, q: &Lanes, force: &mut Lanes, moment: &mut Lanes, count: usize) {
        let count = count.min(LANES);
        let last = (self.nodes.len() - 1) as f64;
        let mut qe = [0.0; LANES];
        let mut u = [0.0; LANES];
        let mut j = [0i32; LANES];
        for l in 0..count {
            qe[l] = nonzero_pitch_rate(q[l]);
            u[l] = ((w_r[l] / qe[l] - self.x_min) * self.inv_step).clamp(0.0, last);
            // u is in [0, last] or NaN (then j = 0, as `u as i32` gives); the unchecked
            // conversion avoids the saturating one, which does not vectorise.
            let uc = if u[l].is_nan() { 0.0 } else { u[l] };
            // SAFETY: uc is finite, in [0, last], and last < 2^31 (a table of that size would
            // not fit in memory).
            j[l] = unsafe { uc.to_int_unchecked::<i32>() }.min(self.nodes.len() as i32 - 2);
        }
        // One pass per lane: the two table rows are read where they are used (no transposed
        // copies, which cost more than the arithmetic).
        for l in 0..count {
            // SAFETY: 0 <= j <= len - 2 (u is clamped to [0, len - 1] and j capped), so j and
            // j + 1 index the table.
            let (n0, n1) = unsafe {
                (
                    self.nodes.get_unchecked(j[l] as usize),
                    self.nodes.get_unchecked(j[l] as usize + 1),
                )
            };
            let lower = self.hermite(n0, n1, u[l] - j[l] as f64);
            (force[l], moment[l]) = from_moments(&lower, &self.total, w_r[l], qe[l]);
        }
    }
}
