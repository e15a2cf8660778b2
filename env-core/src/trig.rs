//! sin and cos without branches or calls, so the per-lane physics can be vectorised: a
//! Cody-Waite reduction by pi/2 and the fdlibm (FreeBSD msun) kernel polynomials, which are
//! what `libm::sincos` evaluates for |x| <= pi/4. Accurate to about an ulp for |x| up to
//! about 1e5 (a pitch or a current phase never comes near); deterministic everywhere.

// The coefficients are fdlibm's, digit for digit.
#![allow(clippy::excessive_precision)]

const S1: f64 = -1.666_666_666_666_663_24e-1;
const S2: f64 = 8.333_333_333_322_489_46e-3;
const S3: f64 = -1.984_126_982_985_794_93e-4;
const S4: f64 = 2.755_731_370_707_006_77e-6;
const S5: f64 = -2.505_076_025_340_686_34e-8;
const S6: f64 = 1.589_690_995_211_550_10e-10;

const C1: f64 = 4.166_666_666_666_660_19e-2;
const C2: f64 = -1.388_888_888_887_410_96e-3;
const C3: f64 = 2.480_158_728_947_672_94e-5;
const C4: f64 = -2.755_731_435_139_066_33e-7;
const C5: f64 = 2.087_572_321_298_174_83e-9;
const C6: f64 = -1.135_964_755_778_819_48e-11;

const TWO_OVER_PI: f64 = std::f64::consts::FRAC_2_PI;
// pi/2 split in three parts (fdlibm's pio2_1, pio2_2, pio2_3): n * PIO2_1 is exact for |n| < 2^20.
const PIO2_1: f64 = 1.570_796_326_734_125_614_17;
const PIO2_2: f64 = 6.077_100_506_303_965_976_6e-11;
const PIO2_3: f64 = 2.022_266_248_711_166_455_8e-21;

#[inline(always)]
fn kernel_sin(x: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = S2 + z * (S3 + z * S4) + z * w * (S5 + z * S6);
    let v = z * x;
    x + v * (S1 + z * r)
}

#[inline(always)]
fn kernel_cos(x: f64) -> f64 {
    let z = x * x;
    let w = z * z;
    let r = z * (C1 + z * (C2 + z * C3)) + w * w * (C4 + z * (C5 + z * C6));
    let hz = 0.5 * z;
    let w = 1.0 - hz;
    w + (((1.0 - w) - hz) + z * r)
}

/// 1.5 * 2^52: adding and subtracting it rounds to the nearest integer (ties to even) without a
/// call, for |v| < 2^51.
const ROUNDER: f64 = 6_755_399_441_055_744.0;

/// (sin x, cos x).
#[inline(always)]
pub fn sincos(x: f64) -> (f64, f64) {
    let v = (x * TWO_OVER_PI).clamp(-1e9, 1e9);
    let n = (v + ROUNDER) - ROUNDER;
    let r = ((x - n * PIO2_1) - n * PIO2_2) - n * PIO2_3;
    quadrant(kernel_sin(r), kernel_cos(r), n)
}

/// (sin, cos) of n pi/2 + r from (sin r, cos r) and the integer-valued n.
#[inline(always)]
fn quadrant(s: f64, c: f64, n: f64) -> (f64, f64) {
    // Quadrant n mod 4 by selects: 0 (s, c), 1 (c, -s), 2 (-s, -c), 3 (-c, s).
    // n is an integer in [-1e9, 1e9] or NaN; NaN takes quadrant 0, as `n as i32` would. The
    // unchecked conversion (plain cvttsd2si, no saturation) is what lets the lane loop vectorise.
    let n_int = if n.is_nan() { 0.0 } else { n };
    // SAFETY: n_int is finite and within i32 (|n| <= 1e9 by the clamp above).
    let q = unsafe { n_int.to_int_unchecked::<i32>() } & 3;
    // The negations are sign-bit flips (what `-x` is) from bits of q, and the swap a select:
    // no switch on q, which would keep the lane loop scalar.
    let swap = q & 1 == 1;
    let (sin, cos) = if swap { (c, s) } else { (s, c) };
    let sin_sign = ((q as u64) & 2) << 62;
    let cos_sign = (((q + 1) as u64) & 2) << 62;
    (
        f64::from_bits(sin.to_bits() ^ sin_sign),
        f64::from_bits(cos.to_bits() ^ cos_sign),
    )
}

/// sin x.
#[inline(always)]
pub fn sin(x: f64) -> f64 {
    sincos(x).0
}

/// (sin 2 pi u, cos 2 pi u) for u in [-1e8, 1e8] (Box-Muller's angle, u a uniform). The
/// reduction is exact in turns (4u and its distance to the nearest integer are exact), so this
/// is as accurate as the kernels: within an ulp or two of `libm::sincos(2 pi u)`, which rounds
/// the product 2 pi u first.
#[inline(always)]
pub fn sincos_turns(u: f64) -> (f64, f64) {
    let v = (4.0 * u).clamp(-4e8, 4e8);
    let n = (v + ROUNDER) - ROUNDER;
    let r = (v - n) * std::f64::consts::FRAC_PI_2;
    quadrant(kernel_sin(r), kernel_cos(r), n)
}

// fdlibm's asin rational approximation, R(z) = pS(z) / qS(z) with asin(x) = x + x R(x^2) on
// |x| <= 0.5, digit for digit.
const PS0: f64 = 1.666_666_666_666_666_574_15e-1;
const PS1: f64 = -3.255_658_186_224_009_154_05e-1;
const PS2: f64 = 2.012_125_321_348_629_258_81e-1;
const PS3: f64 = -4.005_553_450_067_941_140_27e-2;
const PS4: f64 = 7.915_349_942_898_145_321_76e-4;
const PS5: f64 = 3.479_331_075_960_211_675_70e-5;
const QS1: f64 = -2.403_394_911_734_414_218_78;
const QS2: f64 = 2.020_945_760_233_505_694_71;
const QS3: f64 = -6.882_839_716_054_532_930_30e-1;
const QS4: f64 = 7.703_815_055_590_193_527_91e-2;

/// asin(u) for u in [0, 1], without branches or calls: fdlibm's rational kernel on [0, 0.5]
/// and asin(u) = pi/2 - 2 asin(sqrt((1 - u) / 2)) above (both evaluated, one selected).
/// Within a few ulps of libm (fdlibm's extra care near 0.5-0.975 for the last ulp is left out);
/// NaN gives NaN.
#[inline(always)]
pub fn asin_unit(u: f64) -> f64 {
    let upper = u > 0.5;
    let z = if upper { 0.5 * (1.0 - u) } else { u * u };
    let p = z * (PS0 + z * (PS1 + z * (PS2 + z * (PS3 + z * (PS4 + z * PS5)))));
    let q = 1.0 + z * (QS1 + z * (QS2 + z * (QS3 + z * QS4)));
    let v = if upper { z.sqrt() } else { u };
    let a = v + v * (p / q);
    if upper {
        std::f64::consts::FRAC_PI_2 - 2.0 * a
    } else {
        a
    }
}

/// [`asin_unit`] of every lane of a block, bit for bit, an operation at a time (so that each
/// statement is several independent vectors, see `ClosedMoments::cumulative_block`).
#[inline(always)]
pub fn asin_unit_block(u: &crate::model::Lanes) -> crate::model::Lanes {
    use crate::model::LANES;
    let mut z = [0.0; LANES];
    let mut p = [0.0; LANES];
    let mut q = [0.0; LANES];
    let mut a = [0.0; LANES];
    for l in 0..LANES {
        z[l] = if u[l] > 0.5 { 0.5 * (1.0 - u[l]) } else { u[l] * u[l] };
    }
    for l in 0..LANES {
        let z = z[l];
        p[l] = z * (PS0 + z * (PS1 + z * (PS2 + z * (PS3 + z * (PS4 + z * PS5)))));
    }
    for l in 0..LANES {
        let z = z[l];
        q[l] = 1.0 + z * (QS1 + z * (QS2 + z * (QS3 + z * QS4)));
    }
    for l in 0..LANES {
        let v = if u[l] > 0.5 { z[l].sqrt() } else { u[l] };
        a[l] = v + v * (p[l] / q[l]);
    }
    for l in 0..LANES {
        a[l] = if u[l] > 0.5 {
            std::f64::consts::FRAC_PI_2 - 2.0 * a[l]
        } else {
            a[l]
        };
    }
    a
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn asin_block_gives_each_lane_the_bits_of_asin_unit() {
        use crate::model::LANES;
        let us: Vec<f64> = (0..=64 * LANES)
            .map(|i| i as f64 / (64 * LANES) as f64)
            .chain([0.5, 0.5 + f64::EPSILON, 0.5 - f64::EPSILON / 2.0, 1.0, f64::NAN])
            .collect();
        for chunk in us.chunks(LANES) {
            let mut u = [0.0; LANES];
            u[..chunk.len()].copy_from_slice(chunk);
            let a = asin_unit_block(&u);
            for l in 0..LANES {
                let want = asin_unit(u[l]);
                assert!(
                    a[l].to_bits() == want.to_bits() || (a[l].is_nan() && want.is_nan()),
                    "asin({})",
                    u[l]
                );
            }
        }
    }

    #[test]
    fn agrees_with_libm_to_an_ulp_or_two() {
        let mut worst: f64 = 0.0;
        for k in -200_000..=200_000 {
            let x = k as f64 * 1.37e-4 + 0.1234 * (k % 7) as f64;
            let (s, c) = sincos(x);
            let (ls, lc) = libm::sincos(x);
            worst = worst.max((s - ls).abs()).max((c - lc).abs());
        }
        assert!(worst <= 4.0 * f64::EPSILON, "worst difference {worst:e}");
        for x in [1e3, -7.5e4, 3.0e4 + 0.5] {
            let (s, c) = sincos(x);
            let (ls, lc) = libm::sincos(x);
            assert!((s - ls).abs() < 1e-12 && (c - lc).abs() < 1e-12, "{x}");
        }
    }

    #[test]
    fn turns_agree_with_libm_of_two_pi_u() {
        let mut worst: f64 = 0.0;
        for k in 0..=400_000 {
            let u = k as f64 / 400_000.0 + 1.1e-7 * (k % 13) as f64;
            let (s, c) = sincos_turns(u);
            let (ls, lc) = libm::sincos(2.0 * std::f64::consts::PI * u);
            worst = worst.max((s - ls).abs()).max((c - lc).abs());
        }
        // libm's argument 2 pi u carries a rounding of up to 4.4e-16 near u = 1.
        assert!(worst <= 6.0 * f64::EPSILON, "worst difference {worst:e}");
        // Exact quarter turns give exact values.
        assert_eq!(sincos_turns(0.25), (1.0, 0.0));
        assert_eq!(sincos_turns(0.5), (0.0, -1.0));
        assert_eq!(sincos_turns(1.0), (0.0, 1.0));
    }

    #[test]
    fn small_angles_match_libm_exactly() {
        // For |x| <= pi/4 both evaluate the same kernels.
        for k in 0..10_000 {
            let x = (k as f64 / 10_000.0 - 0.5) * 1.5;
            assert_eq!(sincos(x), libm::sincos(x), "{x}");
        }
    }

    #[test]
    fn asin_unit_agrees_with_libm_to_a_few_ulps() {
        let mut worst = 0.0f64;
        for i in 0..=100_000 {
            let u = i as f64 / 100_000.0;
            let (got, want) = (asin_unit(u), libm::asin(u));
            worst = worst.max((got - want).abs() / (want.abs() * f64::EPSILON).max(f64::MIN_POSITIVE));
        }
        assert!(worst <= 4.0, "worst {worst} ulp");
        assert_eq!(asin_unit(0.0), 0.0);
        assert_eq!(asin_unit(1.0), std::f64::consts::FRAC_PI_2);
        assert!(asin_unit(f64::NAN).is_nan());
    }
}
