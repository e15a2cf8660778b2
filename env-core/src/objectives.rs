//! The benchmark's objectives and the reward built from them (docs/model.md section 12).
//!
//! Each objective is a cost that the benchmark scores per episode, and each is the exact
//! episode sum of one entry of the step's cost vector, so that the vector return of an episode
//! is minus its objective metrics over their scales, and a better scalar return is a better
//! place in the objective space at the weights it was trained for:
//!
//! - `arrival_time` (s): the time until the true depth is first within `reward.arrival_band` of
//!   the target. Every step that ends outside the band before the first arrival costs T.
//! - `hover_error` (m^2 s): the integrated squared depth error from the first arrival on,
//!   each step's error counted up to the band (min(e^2, band^2) T). A hover that stays in the
//!   band is scored by its exact integral of e^2; a step outside it costs what a step before
//!   arrival does, so that leaving the band after arriving is not cheaper than never arriving.
//! - `energy` (J): the pumps' electrical energy.
//!
//! The pitch is not an objective: the pitch limit ends an episode like a crash, and within it
//! the pitch costs nothing the benchmark scores.

use crate::error::{Error, Result};
use crate::rng::{self, Stream};

/// Number of objectives.
pub const COUNT: usize = 3;

/// The objectives' names, in the order of the cost vector, the vector reward and the weights.
pub const NAMES: [&str; COUNT] = ["arrival_time", "hover_error", "energy"];

/// Each objective's SI unit, in [`NAMES`] order.
pub const UNITS: [&str; COUNT] = ["s", "m^2 s", "J"];

/// Objective weights: finite, non-negative, not all zero.
pub fn check_weights(field: &str, w: &[f64; COUNT]) -> Result<()> {
    for (name, x) in NAMES.iter().zip(w) {
        if !(x.is_finite() && *x >= 0.0) {
            return Err(Error::param(
                field,
                x,
                format!("the {name} weight must be finite and >= 0"),
            ));
        }
    }
    if w.iter().all(|x| *x == 0.0) {
        return Err(Error::param(
            field,
            format!("{w:?}"),
            "at least one weight must be positive",
        ));
    }
    Ok(())
}

/// Costs over their scales (the vector reward is minus this).
#[inline(always)]
pub fn scaled(costs: &[f64; COUNT], scales: &[f64; COUNT]) -> [f64; COUNT] {
    [costs[0] / scales[0], costs[1] / scales[1], costs[2] / scales[2]]
}

/// The weighted sum, in [`NAMES`] order, left to right.
#[inline(always)]
pub fn weighted(w: &[f64; COUNT], x: &[f64; COUNT]) -> f64 {
    (w[0] * x[0] + w[1] * x[1]) + w[2] * x[2]
}

/// Whether the vehicle has arrived after this step: it had, or its depth error is within the
/// band now.
#[inline(always)]
pub fn arrived(before: bool, depth_error: f64, band: f64) -> bool {
    before || depth_error.abs() <= band
}

/// One surviving step's costs in SI units: arrival time, hover error (each at most its bound),
/// energy (at most its bound). `arrived` is the state after the step.
#[inline(always)]
pub fn step_costs(
    arrived: bool,
    depth_error: f64,
    energy: f64,
    band: f64,
    period: f64,
    bounds: &[f64; COUNT],
) -> [f64; COUNT] {
    if arrived {
        let e = depth_error.abs().min(band);
        [0.0, (e * e * period).min(bounds[1]), energy.min(bounds[2])]
    } else {
        [period, 0.0, energy.min(bounds[2])]
    }
}

/// Weights drawn uniformly on the simplex, times [`COUNT`] (so that the simplex's centre is
/// the default weights, all 1): the spacings of two sorted uniforms, which needs no logarithm
/// (whose bits would depend on the platform's libm).
pub fn draw_simplex(rng: &mut Stream) -> [f64; COUNT] {
    let (a, b) = (rng::uniform(rng), rng::uniform(rng));
    let (lo, hi) = if a <= b { (a, b) } else { (b, a) };
    let n = COUNT as f64;
    [lo * n, (hi - lo) * n, (1.0 - hi) * n]
}

/// Weights on the line where the arrival time and the hover error weigh alike, against the
/// energy: (3a/2, 3a/2, 3 - 3a) with a uniform in [1/3, 1], centred on the default weights
/// (a = 2/3): from (0.5, 0.5, 2), twice the default energy weight at half the depth weights, to
/// (1.5, 1.5, 0), no energy cost. Below a = 1/3 energy weighs so much that not diving at all
/// comes near the optimum (it is below a of about 0.1), and a learner that cannot yet tell
/// the weights apart stops pumping.
pub fn draw_depth_energy(rng: &mut Stream) -> [f64; COUNT] {
    let a = (1.0 + 2.0 * rng::uniform(rng)) / 3.0;
    [1.5 * a, 1.5 * a, 3.0 - 3.0 * a]
}

/// The weights as the observation shows them: each over their sum (on the simplex, in [0, 1]).
#[inline(always)]
pub fn observed_weights(w: &[f64; COUNT]) -> [f64; COUNT] {
    let sum = (w[0] + w[1]) + w[2];
    [w[0] / sum, w[1] / sum, w[2] / sum]
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn simplex_draws_sum_to_the_count_and_cover_it_uniformly() {
        let mut rng = rng::stream(7);
        let n = 20_000;
        let mut mean = [0.0; COUNT];
        let mut below = 0;
        for _ in 0..n {
            let w = draw_simplex(&mut rng);
            assert!(w.iter().all(|x| *x >= 0.0));
            assert!((w.iter().sum::<f64>() - COUNT as f64).abs() < 1e-12);
            for k in 0..COUNT {
                mean[k] += w[k] / n as f64;
            }
            // Dirichlet(1, 1, 1): P(w_0 / 3 < 1/2) = 1 - (1/2)^2 = 3/4.
            below += (w[0] < 1.5) as usize;
        }
        for m in mean {
            assert!((m - 1.0).abs() < 0.02, "{mean:?}");
        }
        assert!((below as f64 / n as f64 - 0.75).abs() < 0.01);
    }

    #[test]
    fn costs_switch_from_time_to_hover_at_the_band() {
        let b = [1.0, 1.0, 1e9];
        assert_eq!(step_costs(false, 5.0, 3.0, 1.0, 1.0, &b), [1.0, 0.0, 3.0]);
        assert_eq!(step_costs(true, 0.5, 3.0, 1.0, 1.0, &b), [0.0, 0.25, 3.0]);
        // Outside the band after arrival: the band's edge, what a step before arrival costs.
        assert_eq!(step_costs(true, -7.0, 0.0, 1.0, 1.0, &b), [0.0, 1.0, 0.0]);
        assert!(arrived(false, -1.0, 1.0) && !arrived(false, 1.01, 1.0) && arrived(true, 50.0, 1.0));
    }

    #[test]
    fn weights_are_checked() {
        assert!(check_weights("w", &[1.0, 0.0, 0.0]).is_ok());
        assert!(check_weights("w", &[0.0, 0.0, 0.0]).is_err());
        assert!(check_weights("w", &[1.0, -1.0, 0.0]).is_err());
        assert!(check_weights("w", &[1.0, f64::NAN, 0.0]).is_err());
    }
}
