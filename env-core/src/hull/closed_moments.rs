//! The cumulative diameter moments F_k of [`super::drag`] in closed form, for the paper's hull
//! family: an elliptic nose (n_n = 2) and a tail exponent of 1, 2 or 3 (docs/model.md
//! section 1). No table is read, so the drag of a block of lanes is lane-parallel arithmetic
//! with no gather (the table's row reads were a third of the stepper's time).
//!
//! F_k(x) is the sum of each hull piece's integral from its start to x clamped to the piece:
//! - tail, x in [x_tail, x_joint_aft]: b = 2R (1 - (1 - y/L_t)^n_t) with y = x - x_tail, a
//!   polynomial, so its moments are polynomials in y (Horner, no constant term);
//! - mid-body, x in [x_joint_aft, x_joint_fwd]: b = 2R, polynomials too;
//! - nose, x in [x_joint_fwd, x_tip]: b = 2R sqrt(1 - u^2) with u = (x - x_joint_fwd) / L_n,
//!   and with xi = x_joint_fwd + L_n v each moment is a combination of
//!   J_j(u) = integral from 0 to u of v^j sqrt(1 - v^2) dv:
//!
//! ```text
//! J_0 = (u S + asin u) / 2,                J_1 = (1 - S^3) / 3,
//! J_2 = (asin u - u S (1 - 2 u^2)) / 8,    J_3 = 2/15 - S^3 / 3 + S^5 / 5,    S = sqrt(1 - u^2).
//! ```
//!
//! Every operation is plain IEEE arithmetic (no fused multiply-add, a branch-free asin), so
//! the block path and the scalar path, on every machine, give the same bits.

// Lane loops and the coefficient set-up index several arrays in step.
#![allow(clippy::needless_range_loop)]

use super::Hull;
use crate::model::{Lanes, LANES};
use crate::trig::{asin_unit, asin_unit_block};

/// Coefficients of y^1 .. y^7 of a tail moment: b has degree n_t <= 3, times xi^k (k <= 3),
/// integrated: degree 7 at most.
const TAIL_COEFFS: usize = 7;
/// Coefficients of y^1 .. y^4 of a mid-body moment (degree k + 1 <= 4).
const MID_COEFFS: usize = 4;

#[derive(Debug, Clone, PartialEq)]
pub struct ClosedMoments {
    /// The tail end (the hull's aft tip), the aft and forward joints of the mid-body and the
    /// nose tip, as x from the centre of buoyancy (m, positive forward).
    x_tail: f64,
    x_joint_aft: f64,
    x_joint_fwd: f64,
    x_tip: f64,
    /// Per moment k: coefficients of y, y^2, ... (m^(2 + k - i) for y^i).
    tail: [[f64; TAIL_COEFFS]; 4],
    mid: [[f64; MID_COEFFS]; 4],
    /// Per moment k: how many of its tail and mid-body coefficients count, up to the last
    /// nonzero one (the rest are zeros of the hull's lower degree, which Horner's rule may skip
    /// without changing a bit: c + y 0 = c for y >= 0).
    tail_len: [usize; 4],
    mid_len: [usize; 4],
    inv_nose_length: f64,
    /// Per moment k: the weights of J_0 .. J_3, 2 R L_n binom(k, j) x_joint_fwd^(k-j) L_n^j.
    nose: [[f64; 4]; 4],
    /// F_k at the tail end and at the nose tip, from the same formulas: a split point off the
    /// hull gives these bits whether they are computed or looked up.
    at_tail: [f64; 4],
    total: [f64; 4],
}

impl ClosedMoments {
    /// `None` where the hull is outside the family (the drag then uses the table).
    pub fn new(h: &Hull, cb_from_nose: f64) -> Option<Self> {
        let tail_exponent = h.tail_exponent;
        if h.nose_exponent != 2.0 || !(tail_exponent == 1.0 || tail_exponent == 2.0 || tail_exponent == 3.0) {
            return None;
        }
        let diameter = h.max_diameter;
        let x_tip = cb_from_nose;
        let x_joint_fwd = x_tip - h.nose_length;
        let x_joint_aft = x_joint_fwd - h.mid_length;
        let x_tail = x_joint_aft - h.tail_length;

        // Tail: b(y) = D (1 - (1 - y/L_t)^n), xi = x_tail + y.
        let one_minus = power(&[1.0, -1.0 / h.tail_length], tail_exponent as usize);
        let mut b_tail: Vec<f64> = one_minus.iter().map(|c| -diameter * c).collect();
        b_tail[0] += diameter;
        let tail = moment_polynomials::<TAIL_COEFFS>(&b_tail, x_tail);
        // Mid-body: b = D, xi = x_joint_aft + y.
        let mid = moment_polynomials::<MID_COEFFS>(&[diameter], x_joint_aft);
        // Nose: 2R = D; xi^k = sum_j binom(k, j) x_joint_fwd^(k-j) (L_n v)^j.
        let mut nose = [[0.0; 4]; 4];
        for k in 0..4 {
            for j in 0..=k {
                nose[k][j] = diameter
                    * h.nose_length
                    * binomial(k, j)
                    * power_of(x_joint_fwd, k - j)
                    * power_of(h.nose_length, j);
            }
        }
        let mut closed = ClosedMoments {
            x_tail,
            x_joint_aft,
            x_joint_fwd,
            x_tip,
            tail_len: tail.map(|c| significant(&c)),
            mid_len: mid.map(|c| significant(&c)),
            tail,
            mid,
            inv_nose_length: 1.0 / h.nose_length,
            nose,
            at_tail: [0.0; 4],
            total: [0.0; 4],
        };
        closed.at_tail = closed.cumulative(x_tail);
        closed.total = closed.cumulative(x_tip);
        Some(closed)
    }

    /// F_k at the nose end: the whole-hull moments.
    pub fn total(&self) -> &[f64; 4] {
        &self.total
    }

    /// Whether x lies off the hull, where F_k is [`Self::off_hull`] (false for NaN).
    #[inline(always)]
    pub fn is_off_hull(&self, x: f64) -> bool {
        x <= self.x_tail || x >= self.x_tip
    }

    /// F_k(x) for x off the hull: all zero behind the tail (up to rounding, as the formulas give
    /// it), the totals ahead of the nose.
    #[inline(always)]
    pub fn off_hull(&self, x: f64) -> [f64; 4] {
        if x <= self.x_tail {
            self.at_tail
        } else {
            self.total
        }
    }

    /// F_k(x) for k = 0..3, x clamped to the hull; branch-free so that it vectorises.
    #[inline(always)]
    pub fn cumulative(&self, x: f64) -> [f64; 4] {
        let y_tail = x.clamp(self.x_tail, self.x_joint_aft) - self.x_tail;
        let y_mid = x.clamp(self.x_joint_aft, self.x_joint_fwd) - self.x_joint_aft;
        let u = ((x.clamp(self.x_joint_fwd, self.x_tip) - self.x_joint_fwd) * self.inv_nose_length).min(1.0);
        let j = nose_integrals(u);
        let mut out = [0.0; 4];
        for k in 0..4 {
            let n = &self.nose[k];
            out[k] = horner(&self.tail[k], y_tail)
                + horner(&self.mid[k], y_mid)
                + (n[0] * j[0] + n[1] * j[1] + n[2] * j[2] + n[3] * j[3]);
        }
        out
    }
}

impl ClosedMoments {
    /// [`Self::cumulative`] of every lane of a block, bit for bit, written one operation at a
    /// time over all the lanes: each statement is then several independent vectors (four
    /// AVX-512 registers), where one loop over the whole formula compiled to one vector per
    /// iteration, a dependency chain of two square roots and a division that the core could
    /// not overlap. Lanes past the caller's count are evaluated too (on whatever they hold).
    #[inline(always)]
    pub fn cumulative_block(&self, x: &Lanes, out: &mut [Lanes; 4]) {
        let mut y_tail = [0.0; LANES];
        let mut y_mid = [0.0; LANES];
        let mut u = [0.0; LANES];
        for l in 0..LANES {
            y_tail[l] = x[l].clamp(self.x_tail, self.x_joint_aft) - self.x_tail;
        }
        for l in 0..LANES {
            y_mid[l] = x[l].clamp(self.x_joint_aft, self.x_joint_fwd) - self.x_joint_aft;
        }
        for l in 0..LANES {
            u[l] = ((x[l].clamp(self.x_joint_fwd, self.x_tip) - self.x_joint_fwd) * self.inv_nose_length).min(1.0);
        }
        let j = nose_integrals_block(&u);
        for k in 0..4 {
            let n = &self.nose[k];
            let tail = horner_block(&self.tail[k][..self.tail_len[k]], &y_tail);
            let mid = horner_block(&self.mid[k][..self.mid_len[k]], &y_mid);
            for l in 0..LANES {
                out[k][l] = tail[l] + mid[l] + (n[0] * j[0][l] + n[1] * j[1][l] + n[2] * j[2][l] + n[3] * j[3][l]);
            }
        }
    }
}

/// [`nose_integrals`] of every lane, an operation at a time.
#[inline(always)]
fn nose_integrals_block(u: &Lanes) -> [Lanes; 4] {
    let mut c = [0.0; LANES];
    let mut s = [0.0; LANES];
    let mut s3 = [0.0; LANES];
    for l in 0..LANES {
        c[l] = ((1.0 - u[l]) * (1.0 + u[l])).max(0.0);
    }
    for l in 0..LANES {
        s[l] = c[l].sqrt();
    }
    for l in 0..LANES {
        s3[l] = c[l] * s[l];
    }
    let a = asin_unit_block(u);
    let mut j = [[0.0; LANES]; 4];
    for l in 0..LANES {
        j[0][l] = 0.5 * (u[l] * s[l] + a[l]);
    }
    for l in 0..LANES {
        j[1][l] = (1.0 - s3[l]) * (1.0 / 3.0);
    }
    for l in 0..LANES {
        j[2][l] = (a[l] - u[l] * s[l] * (1.0 - 2.0 * u[l] * u[l])) * 0.125;
    }
    for l in 0..LANES {
        j[3][l] = (2.0 / 15.0 - s3[l] * (1.0 / 3.0)) + c[l] * s3[l] * 0.2;
    }
    j
}

/// [`horner`] of every lane, with the coefficients up to the last nonzero one (what
/// [`significant`] counts): the bits of the full rule, since every skipped step is c + y 0 = c.
#[inline(always)]
fn horner_block(c: &[f64], y: &Lanes) -> Lanes {
    let n = c.len();
    let mut acc = [c[n - 1]; LANES];
    for i in (0..n - 1).rev() {
        for l in 0..LANES {
            acc[l] = c[i] + y[l] * acc[l];
        }
    }
    for l in 0..LANES {
        acc[l] *= y[l];
    }
    acc
}

/// How many of the coefficients count: up to the last nonzero one (at least one).
fn significant(c: &[f64]) -> usize {
    c.iter().rposition(|&x| x != 0.0).map_or(1, |i| i + 1)
}

/// [J_0, J_1, J_2, J_3](u) of the module's doc, u in [0, 1].
#[inline(always)]
fn nose_integrals(u: f64) -> [f64; 4] {
    // 1 - u^2 as (1 - u)(1 + u): accurate near the tip, where it is small.
    let c = ((1.0 - u) * (1.0 + u)).max(0.0);
    let s = c.sqrt();
    let s3 = c * s;
    let a = asin_unit(u);
    [
        0.5 * (u * s + a),
        (1.0 - s3) * (1.0 / 3.0),
        (a - u * s * (1.0 - 2.0 * u * u)) * 0.125,
        (2.0 / 15.0 - s3 * (1.0 / 3.0)) + c * s3 * 0.2,
    ]
}

/// sum_i c[i] y^(i+1), by Horner.
#[inline(always)]
fn horner<const N: usize>(c: &[f64; N], y: f64) -> f64 {
    let mut acc = c[N - 1];
    for i in (0..N - 1).rev() {
        acc = c[i] + y * acc;
    }
    y * acc
}

/// For b(y) given by its coefficients and xi = origin + y: per k, the coefficients of y^1 ..
/// y^N of integral from 0 to y of b(eta) (origin + eta)^k d eta.
fn moment_polynomials<const N: usize>(b: &[f64], origin: f64) -> [[f64; N]; 4] {
    let mut out = [[0.0; N]; 4];
    for (k, row) in out.iter_mut().enumerate() {
        let integrand = multiply(b, &power(&[origin, 1.0], k));
        // The integral's y^(i+1) coefficient is integrand[i] / (i + 1).
        assert!(
            integrand.len() <= N,
            "moment polynomial of degree {} > {N}",
            integrand.len()
        );
        for (i, c) in integrand.iter().enumerate() {
            row[i] = c / (i + 1) as f64;
        }
    }
    out
}

fn multiply(a: &[f64], b: &[f64]) -> Vec<f64> {
    let mut out = vec![0.0; a.len() + b.len() - 1];
    for (i, x) in a.iter().enumerate() {
        for (j, y) in b.iter().enumerate() {
            out[i + j] += x * y;
        }
    }
    out
}

/// Coefficients of (p)^n.
fn power(p: &[f64], n: usize) -> Vec<f64> {
    (0..n).fold(vec![1.0], |acc, _| multiply(&acc, p))
}

/// x^n by repeated multiplication (`powi`'s rounding is not specified across platforms).
fn power_of(x: f64, n: usize) -> f64 {
    (0..n).fold(1.0, |acc, _| acc * x)
}

fn binomial(n: usize, k: usize) -> f64 {
    (0..k).fold(1.0, |acc, i| acc * (n - i) as f64 / (i + 1) as f64)
}

#[cfg(test)]
mod tests {
    use super::super::moment_table::MomentTable;
    use super::*;
    use crate::hull::HullGeometry;
    use crate::params::Params;
    use crate::quadrature::integrate;

    fn reference(h: &Hull, cb: f64, x: f64, k: i32) -> f64 {
        // Brute force on the mapped nose rule of the geometry, split at the piece joints and
        // at x, so the integrand is smooth on each part.
        let b = |xi: f64| 2.0 * super::super::radius(h, cb - xi);
        let x_tail = cb - h.length;
        let joints = [x_tail, cb - h.nose_length - h.mid_length, cb - h.nose_length, cb];
        let mut total = 0.0;
        for pair in joints.windows(2) {
            let (a, e) = (pair[0], pair[1].min(x));
            if e > a {
                if pair[1] == cb {
                    // The nose's root-like tip: substitute xi = cb - L_n t^2.
                    let (t0, t1) = (((cb - e) / h.nose_length).sqrt(), ((cb - a) / h.nose_length).sqrt());
                    total += integrate(12, t0, t1, |t| {
                        let xi = cb - h.nose_length * t * t;
                        b(xi) * xi.powi(k) * 2.0 * h.nose_length * t
                    });
                } else {
                    total += integrate(12, a, e, |xi| b(xi) * xi.powi(k));
                }
            }
        }
        total
    }

    #[test]
    fn matches_brute_force_quadrature_for_each_tail_exponent() {
        for tail_exponent in [1.0, 2.0, 3.0] {
            let mut h = Params::auv().hull;
            h.tail_exponent = tail_exponent;
            let cb = HullGeometry::new(&h).cb_from_nose;
            let c = ClosedMoments::new(&h, cb).expect("in the family");
            for i in 0..=60 {
                let x = cb - h.length - 0.1 + (h.length + 0.2) * i as f64 / 60.0;
                let got = c.cumulative(x);
                for k in 0..4 {
                    let want = reference(&h, cb, x, k as i32);
                    assert!(
                        (got[k] - want).abs() < 1e-13,
                        "n_t {tail_exponent}, k {k}, x {x}: {} vs {want}",
                        got[k]
                    );
                }
            }
        }
    }

    #[test]
    fn agrees_with_the_table_and_the_geometry() {
        let h = Params::auv().hull;
        let g = HullGeometry::new(&h);
        let c = ClosedMoments::new(&h, g.cb_from_nose).unwrap();
        let t = MomentTable::new(&h, g.cb_from_nose, 512);
        assert!((c.total()[0] - g.projected_area).abs() < 1e-12);
        for i in 0..=300 {
            let x = g.cb_from_nose - h.length + h.length * i as f64 / 300.0;
            let (a, b) = (c.cumulative(x), t.cumulative(x));
            for k in 0..4 {
                // The table's own error: about 1e-8 inside, up to 2e-7 in the last interval at the nose tip,
                // whose root-like radius its 8-point rule does not integrate exactly.
                assert!((a[k] - b[k]).abs() < 1e-6, "k {k} at x {x}: {} vs {}", a[k], b[k]);
            }
        }
    }

    #[test]
    fn off_the_hull_the_end_values_are_the_formulas_bits() {
        let h = Params::auv().hull;
        let cb = HullGeometry::new(&h).cb_from_nose;
        let c = ClosedMoments::new(&h, cb).unwrap();
        for x in [
            -1e300,
            -50.0,
            cb - h.length - 1e-9,
            cb - h.length,
            cb,
            cb + 1e-12,
            3.0,
            f64::INFINITY,
        ] {
            assert!(c.is_off_hull(x));
            assert_eq!(
                c.off_hull(x).map(f64::to_bits),
                c.cumulative(x).map(f64::to_bits),
                "x = {x}"
            );
        }
        assert!(!c.is_off_hull(f64::NAN) && !c.is_off_hull(0.0) && !c.is_off_hull(cb - 1e-9));
    }

    #[test]
    fn the_block_form_gives_each_lane_the_bits_of_the_scalar_one() {
        for tail_exponent in [1.0, 2.0, 3.0] {
            let mut h = Params::auv().hull;
            h.tail_exponent = tail_exponent;
            let cb = HullGeometry::new(&h).cb_from_nose;
            let c = ClosedMoments::new(&h, cb).unwrap();
            // Points on every piece, at the joints, off the hull either side, and a NaN.
            let xs: Vec<f64> = (0..=10 * LANES)
                .map(|i| cb - h.length - 0.2 + (h.length + 0.4) * i as f64 / (10 * LANES) as f64)
                .chain([
                    cb,
                    cb - h.nose_length,
                    cb - h.nose_length - h.mid_length,
                    cb - h.length,
                    f64::NAN,
                ])
                .collect();
            for chunk in xs.chunks(LANES) {
                let mut x = [0.0; LANES];
                x[..chunk.len()].copy_from_slice(chunk);
                let mut out = [[0.0; LANES]; 4];
                c.cumulative_block(&x, &mut out);
                for l in 0..LANES {
                    let want = c.cumulative(x[l]);
                    for k in 0..4 {
                        assert!(
                            out[k][l].to_bits() == want[k].to_bits() || (out[k][l].is_nan() && want[k].is_nan()),
                            "n_t {tail_exponent}, k {k}, x {}: {} vs {}",
                            x[l],
                            out[k][l],
                            want[k]
                        );
                    }
                }
            }
        }
    }

    #[test]
    fn outside_the_family_is_none() {
        let mut h = Params::auv().hull;
        h.tail_exponent = 2.5;
        assert!(ClosedMoments::new(&h, 1.4).is_none());
        let mut h = Params::auv().hull;
        h.nose_exponent = 1.5;
        assert!(ClosedMoments::new(&h, 1.4).is_none());
    }
}
