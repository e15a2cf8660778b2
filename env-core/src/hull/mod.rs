//! Myring hull geometry (docs/model.md section 1) and the integrals the model needs from it:
//! the one-off geometric ones here, the cross-flow drag integrals of every RK4 stage in
//! [`drag`] (closed-form moments in [`closed_moments`] for the paper's hull family, a table in
//! [`moment_table`] for any other).

mod closed_moments;
pub mod drag;
mod moment_table;

pub use drag::DragIntegrals;

use crate::params::Hull;
use crate::quadrature::gauss_legendre;

/// Nodes per segment for the one-off geometric integrals (volume, centroid, inertia); the drag
/// integrals use the cumulative diameter moments of [`DragIntegrals`].
const GEOMETRY_NODES: usize = 48;

/// Radius r(s) at distance s from the nose tip (eqs. 9-11 as printed).
pub fn radius(h: &Hull, s: f64) -> f64 {
    let rmax = 0.5 * h.max_diameter;
    if s < 0.0 || s > h.length {
        0.0
    } else if s < h.nose_length {
        let u = (h.nose_length - s) / h.nose_length;
        let inner = 1.0 - libm::pow(u, h.nose_exponent);
        rmax * libm::pow(inner.max(0.0), 1.0 / h.nose_exponent)
    } else if s <= h.nose_length + h.mid_length {
        rmax
    } else {
        let u = (s - h.nose_length - h.mid_length) / h.tail_length;
        rmax * (1.0 - libm::pow(u.min(1.0), h.tail_exponent))
    }
}

/// A quadrature rule over the hull: stations s_k (from the nose) and weights w_k with
/// integral of f(s) ds over [0, L] ~ sum w_k f(s_k). The nose segment is mapped by
/// s = Ln t^p (p = max(n_n, 1)) so that the root-like radius near the tip becomes smooth in t.
pub fn hull_rule(h: &Hull, nodes_per_segment: usize) -> (Vec<f64>, Vec<f64>) {
    let (x, w) = gauss_legendre(nodes_per_segment);
    let mut s_out = Vec::with_capacity(3 * nodes_per_segment);
    let mut w_out = Vec::with_capacity(3 * nodes_per_segment);
    let p = h.nose_exponent.max(1.0);
    // Nose: t in [0, 1], s = Ln t^p, ds = p Ln t^(p-1) dt.
    for (xi, wi) in x.iter().zip(&w) {
        let t = 0.5 * (xi + 1.0);
        s_out.push(h.nose_length * libm::pow(t, p));
        w_out.push(0.5 * wi * p * h.nose_length * libm::pow(t, p - 1.0));
    }
    let mut segment = |a: f64, b: f64| {
        if b > a {
            for (xi, wi) in x.iter().zip(&w) {
                s_out.push(0.5 * (a + b) + 0.5 * (b - a) * xi);
                w_out.push(0.5 * (b - a) * wi);
            }
        }
    };
    segment(h.nose_length, h.nose_length + h.mid_length);
    segment(h.nose_length + h.mid_length, h.length);
    (s_out, w_out)
}

/// Geometric properties of the hull, all about the centre of buoyancy (the body origin).
#[derive(Debug, Clone, PartialEq)]
pub struct HullGeometry {
    /// Displaced volume V0 (m^3).
    pub volume: f64,
    /// Distance of the centre of buoyancy from the nose tip (m).
    pub cb_from_nose: f64,
    /// Integral of pi r^2 (x^2 + r^2/4) ds: Iy per unit density (m^5).
    pub pitch_inertia_per_density: f64,
    /// Integral of pi r^2 x ds about the origin (m^4): zero by construction of the origin.
    pub volume_first_moment: f64,
    /// Integral of pi r^2 x^2 ds (m^5).
    pub volume_second_moment: f64,
    /// Integral of b(x) ds: the projected side area (m^2).
    pub projected_area: f64,
}

impl HullGeometry {
    pub fn new(h: &Hull) -> Self {
        let (s, w) = hull_rule(h, GEOMETRY_NODES);
        let area = |sk: f64| {
            let r = radius(h, sk);
            std::f64::consts::PI * r * r
        };
        let volume: f64 = s.iter().zip(&w).map(|(&sk, &wk)| wk * area(sk)).sum();
        let first_from_nose: f64 = s.iter().zip(&w).map(|(&sk, &wk)| wk * area(sk) * sk).sum();
        let cb = first_from_nose / volume;
        let x = |sk: f64| cb - sk;
        let volume_first_moment = s.iter().zip(&w).map(|(&sk, &wk)| wk * area(sk) * x(sk)).sum();
        let volume_second_moment = s.iter().zip(&w).map(|(&sk, &wk)| wk * area(sk) * x(sk) * x(sk)).sum();
        let pitch_inertia_per_density = s
            .iter()
            .zip(&w)
            .map(|(&sk, &wk)| {
                let r = radius(h, sk);
                wk * area(sk) * (x(sk) * x(sk) + 0.25 * r * r)
            })
            .sum();
        let projected_area = s.iter().zip(&w).map(|(&sk, &wk)| wk * 2.0 * radius(h, sk)).sum();
        HullGeometry {
            volume,
            cb_from_nose: cb,
            pitch_inertia_per_density,
            volume_first_moment,
            volume_second_moment,
            projected_area,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::params::Params;
    use std::f64::consts::PI;

    #[test]
    fn cylinder_with_cones_matches_closed_form() {
        // n = 1 gives cones at both ends: V = pi R^2 (Lm + Ln/3 + Lt/3).
        let mut h = Params::auv().hull;
        h.nose_exponent = 1.0;
        h.tail_exponent = 1.0;
        let g = HullGeometry::new(&h);
        let r = h.max_diameter / 2.0;
        let v = PI * r * r * (h.mid_length + h.nose_length / 3.0 + h.tail_length / 3.0);
        assert!((g.volume - v).abs() < 1e-12 * v, "{} vs {}", g.volume, v);
        let a = h.max_diameter * (h.mid_length + h.nose_length / 2.0 + h.tail_length / 2.0);
        assert!((g.projected_area - a).abs() < 1e-12 * a);
    }

    #[test]
    fn default_hull_volume_matches_closed_form() {
        // n_n = 2: elliptic nose, V = pi R^2 * 2 Ln / 3; n_t = 2 tail: pi R^2 Lt * 8/15.
        let h = Params::auv().hull;
        let g = HullGeometry::new(&h);
        let r = h.max_diameter / 2.0;
        let v = PI * r * r * (h.nose_length * 2.0 / 3.0 + h.mid_length + h.tail_length * 8.0 / 15.0);
        assert!((g.volume - v).abs() < 1e-9 * v, "{} vs {}", g.volume, v);
        assert!(g.volume_first_moment.abs() < 1e-12);
        // The tail is fuller at its root than the nose is, but longer: the centroid lies
        // within the mid-body.
        assert!(g.cb_from_nose > h.nose_length && g.cb_from_nose < h.nose_length + h.mid_length);
    }

    #[test]
    fn radius_is_continuous_at_segment_joints() {
        let h = Params::auv().hull;
        let eps = 1e-9;
        for s in [h.nose_length, h.nose_length + h.mid_length] {
            assert!((radius(&h, s - eps) - radius(&h, s + eps)).abs() < 1e-4);
        }
        assert_eq!(radius(&h, 0.0), 0.0);
        assert!(radius(&h, h.length).abs() < 1e-15);
    }
}
