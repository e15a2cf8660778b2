//! The benchmark loop of the batched stepper, shared by the `throughput` example and the
//! bindings (`vbs_gym._core.rust_throughput`, the "pure Rust" row of `vbs-gym bench`), so that
//! the row needs no separate build and times exactly the code the Python package runs.

use crate::{BatchEnv, Params, Result, StepOutput};
use std::time::Instant;

/// Fixed actions, different per environment, with reversals (the bench's actions).
pub fn bench_actions(num_envs: usize, tanks: usize) -> Vec<f64> {
    (0..tanks * num_envs)
        .map(|k| ((k * 37) % 200) as f64 / 100.0 - 1.0)
        .collect()
}

/// Environment-steps per second of `repeats` timed runs of `steps` calls of [`BatchEnv::step`]
/// over `num_envs` environments of `params` (seed 0) on `threads` threads, after one warm-up step.
/// Nothing but the step calls is inside the timed region.
pub fn measure(params: Params, num_envs: usize, steps: usize, threads: usize, repeats: usize) -> Result<Vec<f64>> {
    let mut env = BatchEnv::new(params, num_envs, 0)?;
    env.set_threads(threads)?;
    let mut out = StepOutput::new(&env);
    let actions = bench_actions(num_envs, env.tanks());
    env.step(&actions, out.buffers())?;
    let mut rates = Vec::with_capacity(repeats);
    for _ in 0..repeats {
        let start = Instant::now();
        for _ in 0..steps {
            env.step(&actions, out.buffers())?;
        }
        rates.push((num_envs * steps) as f64 / start.elapsed().as_secs_f64());
    }
    Ok(rates)
}

/// The median of `xs` (the mean of the middle two for an even count); NaN when empty.
pub fn median(xs: &[f64]) -> f64 {
    let mut sorted = xs.to_vec();
    sorted.sort_by(f64::total_cmp);
    match sorted.len() {
        0 => f64::NAN,
        n if n % 2 == 1 => sorted[n / 2],
        n => 0.5 * (sorted[n / 2 - 1] + sorted[n / 2]),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn median_of_odd_and_even_counts() {
        assert_eq!(median(&[3.0, 1.0, 2.0]), 2.0);
        assert_eq!(median(&[4.0, 1.0, 3.0, 2.0]), 2.5);
        assert!(median(&[]).is_nan());
    }

    #[test]
    fn measure_returns_one_positive_rate_per_repeat() {
        let rates = measure(Params::auv(), 5, 3, 1, 2).unwrap();
        assert_eq!(rates.len(), 2);
        assert!(rates.iter().all(|r| r.is_finite() && *r > 0.0));
        assert!(measure(Params::auv(), 5, 3, 0, 1).is_err(), "zero threads is refused");
    }
}
