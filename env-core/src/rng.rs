//! Per-environment random streams: ChaCha8 (a named, portable generator; its output for a seed is
//! fixed by its specification, unlike `StdRng`'s), seeded from one integer through SplitMix64.
//! Normals come from Box-Muller with env-core's own branch-free logarithm and sine (plain IEEE
//! arithmetic), so the same seed gives the same numbers on every machine.

use rand_chacha::ChaCha8Rng;
use rand_core::{RngCore, SeedableRng};

pub type Stream = ChaCha8Rng;

/// The stream of an environment seeded with `seed`.
pub fn stream(seed: u64) -> Stream {
    let mut key = [0u8; 32];
    let mut x = seed;
    for chunk in key.chunks_exact_mut(8) {
        x = x.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = x;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^= z >> 31;
        chunk.copy_from_slice(&z.to_le_bytes());
    }
    ChaCha8Rng::from_seed(key)
}

/// Uniform in (0, 1].
#[inline]
pub fn uniform(rng: &mut Stream) -> f64 {
    ((rng.next_u64() >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64)
}

/// Uniform in [lo, hi].
#[inline]
pub fn uniform_in(rng: &mut Stream, range: [f64; 2]) -> f64 {
    range[0] + (range[1] - range[0]) * (uniform(rng) - f64::EPSILON * 0.5).max(0.0)
}

/// Two independent standard normals (Box-Muller).
#[inline]
pub fn normal_pair(rng: &mut Stream) -> (f64, f64) {
    let u1 = uniform(rng);
    let u2 = uniform(rng);
    box_muller(u1, u2)
}

/// The Box-Muller transform of two uniforms in (0, 1]: branch- and call-free (the logarithm and
/// the sine and cosine are env-core's own), so a loop over lanes vectorises, and the same bits
/// come out of the scalar and the vector code on every machine.
#[inline(always)]
pub fn box_muller(u1: f64, u2: f64) -> (f64, f64) {
    let r = (-2.0 * crate::log::ln_positive(u1)).sqrt();
    let (s, c) = crate::trig::sincos_turns(u2);
    (r * c, r * s)
}

#[cfg(test)]
mod tests {
    use super::*;

    /// ChaCha8 keyed by SplitMix64(0): recorded once; a change here changes every trajectory.
    const PINNED: [u64; 3] = [13804888775535289832, 4211859015901796865, 4415496932110364166];

    #[test]
    fn known_first_outputs_pin_the_algorithm() {
        // If these change, every seeded trajectory changes: the generator is part of the API.
        let mut a = stream(0);
        let mut b = stream(0);
        let first: Vec<u64> = (0..3).map(|_| a.next_u64()).collect();
        let again: Vec<u64> = (0..3).map(|_| b.next_u64()).collect();
        assert_eq!(first, again);
        let mut c = stream(1);
        assert_ne!(first[0], c.next_u64());
        assert_eq!(first, PINNED);
    }

    #[test]
    fn normals_have_unit_variance() {
        let mut r = stream(42);
        let n = 200_000;
        let (mut s, mut s2) = (0.0, 0.0);
        for _ in 0..n / 2 {
            let (a, b) = normal_pair(&mut r);
            s += a + b;
            s2 += a * a + b * b;
        }
        let mean = s / n as f64;
        let var = s2 / n as f64 - mean * mean;
        assert!(mean.abs() < 0.01, "{mean}");
        assert!((var - 1.0).abs() < 0.01, "{var}");
    }

    #[test]
    fn uniform_stays_in_range() {
        let mut r = stream(7);
        for _ in 0..10_000 {
            let u = uniform(&mut r);
            assert!(u > 0.0 && u <= 1.0);
            let v = uniform_in(&mut r, [2.0, 3.0]);
            assert!((2.0..=3.0).contains(&v));
        }
    }
}
