//! The natural logarithm without branches or calls, so that the sensors' Box-Muller transform
//! vectorises over the lanes of a block: the reduction and polynomial of `libm::log` (musl's
//! `log.c`, from FreeBSD msun's `e_log.c`) without its special-case branches. For positive
//! normal finite arguments (all that Box-Muller's uniforms in (0, 1] give) it returns exactly
//! what `libm::log` returns (tested).

// The coefficients are fdlibm's, digit for digit.
#![allow(clippy::excessive_precision)]

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
const LG1: f64 = 6.666_666_666_666_735_13e-1;
const LG2: f64 = 3.999_999_999_940_941_908e-1;
const LG3: f64 = 2.857_142_874_366_239_149e-1;
const LG4: f64 = 2.222_219_843_214_978_396e-1;
const LG5: f64 = 1.818_357_216_161_805_012e-1;
const LG6: f64 = 1.531_383_769_920_937_332e-1;
const LG7: f64 = 1.479_819_860_511_658_591e-1;

/// ln x for positive normal finite x. (Zero, subnormal, negative, infinite or NaN arguments
/// give a meaningless value; the callers never pass them.)
#[inline(always)]
pub fn ln_positive(x: f64) -> f64 {
    let bits = x.to_bits();
    // Reduce x into [sqrt(2)/2, sqrt(2)): x = 2^k (1 + f).
    let hx = ((bits >> 32) as u32).wrapping_add(0x3ff0_0000 - 0x3fe6_a09e);
    let k = ((hx >> 20) as i32) - 0x3ff;
    let hx = (hx & 0x000f_ffff) + 0x3fe6_a09e;
    let x = f64::from_bits(((hx as u64) << 32) | (bits & 0xffff_ffff));
    let f = x - 1.0;
    let hfsq = 0.5 * f * f;
    let s = f / (2.0 + f);
    let z = s * s;
    let w = z * z;
    let t1 = w * (LG2 + w * (LG4 + w * LG6));
    let t2 = z * (LG1 + w * (LG3 + w * (LG5 + w * LG7)));
    let r = t2 + t1;
    let dk = k as f64;
    s * (hfsq + r) + dk * LN2_LO - hfsq + f + dk * LN2_HI
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(x: f64) {
        let (a, b) = (ln_positive(x), libm::log(x));
        assert!(a == b || (a == 0.0 && b == 0.0), "ln({x:e}) = {a:e}, libm {b:e}");
    }

    #[test]
    fn equals_libm_on_the_uniforms_of_box_muller() {
        // The uniforms are k 2^-53 for k in [1, 2^53]: sweep magnitudes and mantissas.
        let mut state = 0x1234_5678_9abc_def0u64;
        for _ in 0..200_000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            same(((state >> 11) + 1) as f64 * (1.0 / (1u64 << 53) as f64));
        }
        for k in 0..=53 {
            let x = 2f64.powi(-k);
            same(x);
            same(x * (1.0 - f64::EPSILON));
            same(x * 1.5);
        }
        same(1.0);
    }

    #[test]
    fn equals_libm_across_the_normal_range_and_near_one() {
        for e in -1020..1020 {
            for m in [1.0, 1.1, 1.25, 1.414, 1.41422, 1.5, 1.75, 1.999_999] {
                same(m * 2f64.powi(e));
            }
        }
        for k in -5000..5000 {
            same(1.0 + k as f64 * 1e-7);
        }
    }
}
