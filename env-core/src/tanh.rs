//! tanh without branches or calls: the arithmetic of `libm::tanh` and the `libm::expm1` it
//! calls (musl's `tanh.c` and `expm1.c`, from FreeBSD msun's `s_expm1.c`), with every case
//! evaluated and the right one selected, so that it inlines into the observation row instead of
//! a call that branches on its argument twice (the two calls per env-step were 5.7 % of the
//! stepper's samples). For every argument, NaN and infinities included, it returns exactly what
//! `libm::tanh` returns (tested), so observations keep their bits.

// The coefficients are fdlibm's, digit for digit.
#![allow(clippy::excessive_precision)]

const LN2_HI: f64 = 6.931_471_803_691_238_164_90e-1;
const LN2_LO: f64 = 1.908_214_929_270_587_700_02e-10;
// fdlibm's invln2, 0x3ff71547652b82fe: the same bits as `LOG2_E`.
const INV_LN2: f64 = std::f64::consts::LOG2_E;
const Q1: f64 = -3.333_333_333_333_313_164_28e-2;
const Q2: f64 = 1.587_301_587_254_814_601_65e-3;
const Q3: f64 = -7.936_507_578_674_879_424_73e-5;
const Q4: f64 = 4.008_217_827_329_362_395_52e-6;
const Q5: f64 = -2.010_992_181_836_243_713_26e-7;

/// The high 32 bits of |x|, the word fdlibm's branches compare.
#[inline(always)]
fn high_word(x: f64) -> u32 {
    ((x.to_bits() >> 32) & 0x7fff_ffff) as u32
}

/// `libm::expm1(x)` for x in [-0.52, 42], the arguments `tanh` passes (2|x| for |x| <= 21, or
/// -2|x| for |x| <= 0.2554): no overflow, NaN or large negative cases to handle.
#[inline(always)]
fn expm1_tanh_range(x: f64) -> f64 {
    let hx = high_word(x);
    let negative = x < 0.0;
    // Argument reduction, x = k ln2 + r: k = 0 for |x| <= ln2 / 2, k = +-1 up to 1.5 ln2, else
    // the rounded quotient (fdlibm truncates x / ln2 +- 0.5).
    let reduced = hx > 0x3fd6_2e42;
    let near_one = hx < 0x3ff0_a2b2;
    let quotient = INV_LN2 * x + if negative { -0.5 } else { 0.5 };
    // SAFETY: |quotient| < 60 on this range (and a NaN is never passed), so the truncating
    // conversion is exact and in range; unchecked, it is one vectorisable instruction.
    let k_far = unsafe { quotient.to_int_unchecked::<i32>() };
    let k_near = if negative { -1 } else { 1 };
    let k = if !reduced {
        0
    } else if near_one {
        k_near
    } else {
        k_far
    };
    let kf = k_far as f64;
    let (hi, lo) = if near_one {
        if negative {
            (x + LN2_HI, -LN2_LO)
        } else {
            (x - LN2_HI, LN2_LO)
        }
    } else {
        (x - kf * LN2_HI, kf * LN2_LO)
    };
    let r_reduced = hi - lo;
    let c_reduced = (hi - r_reduced) - lo;
    let r = if reduced { r_reduced } else { x };
    let c = if reduced { c_reduced } else { 0.0 };

    // The rational approximation on the primary range.
    let hfx = 0.5 * r;
    let hxs = r * hfx;
    let r1 = 1.0 + hxs * (Q1 + hxs * (Q2 + hxs * (Q3 + hxs * (Q4 + hxs * Q5))));
    let t = 3.0 - r1 * hfx;
    let e0 = hxs * ((r1 - t) / (6.0 - r * t));
    let at_k0 = r - (r * e0 - hxs);
    let e = (r * (e0 - c) - c) - hxs;
    let at_minus_one = 0.5 * (r - e) - 0.5;
    let at_one = if r < -0.25 {
        -2.0 * (e - (r + 0.5))
    } else {
        1.0 + 2.0 * (r - e)
    };
    // 2^k and 2^-k from the exponent bits (k in [-1, 61] here).
    let two_pk = f64::from_bits(((0x3ff + k) as u64) << 52);
    let two_mk = f64::from_bits(((0x3ff - k) as u64) << 52);
    let beyond = (r - e + 1.0) * two_pk - 1.0;
    let below_20 = (r - e + (1.0 - two_mk)) * two_pk;
    let from_20 = (r - (e + two_mk) + 1.0) * two_pk;
    let tiny = hx < 0x3c90_0000;
    if tiny {
        x
    } else if k == 0 {
        at_k0
    } else if k == -1 {
        at_minus_one
    } else if k == 1 {
        at_one
    } else if !(0..=56).contains(&k) {
        beyond
    } else if k < 20 {
        below_20
    } else {
        from_20
    }
}

/// tanh x, bit for bit `libm::tanh(x)`.
#[inline(always)]
pub fn tanh(x: f64) -> f64 {
    let sign = x.to_bits() & (1 << 63);
    let ax = x.abs();
    let w = high_word(x);
    // fdlibm's three ranges: |x| > ln(3) / 2, |x| > ln(5/3) / 2, and below (subnormal |x|:
    // x itself); above 20 (or NaN, infinite), 1 - 0 / |x|.
    let large = w > 0x3fe1_93ea;
    let saturated = w > 0x4034_0000;
    let middle = w > 0x3fd0_58ae;
    let normal = w >= 0x0010_0000;
    // Capped above 20, where the result is 1 whatever t is (NaN: `min` returns the cap).
    let arg = if middle { 2.0 * ax.min(21.0) } else { -2.0 * ax };
    let t = expm1_tanh_range(arg);
    // One division for the three: 2 / (t + 2), t / (t + 2) or -t / (t + 2).
    let numerator = if large {
        2.0
    } else if middle {
        t
    } else {
        -t
    };
    let q = numerator / (t + 2.0);
    let magnitude = if saturated {
        1.0 - 0.0 / ax
    } else if large {
        1.0 - q
    } else if normal {
        q
    } else {
        ax
    };
    f64::from_bits(magnitude.to_bits() ^ sign)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn same(x: f64) {
        let (a, b) = (tanh(x), libm::tanh(x));
        assert!(
            a.to_bits() == b.to_bits() || (a.is_nan() && b.is_nan()),
            "tanh({x:e}) = {a:e}, libm {b:e}"
        );
    }

    #[test]
    fn equals_libm_on_random_arguments_of_every_magnitude() {
        let mut state = 0x9e37_79b9_7f4a_7c15u64;
        for _ in 0..400_000 {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            // A uniform mantissa and a binary exponent from 2^-60 to 2^6, either sign.
            let mantissa = 1.0 + (state >> 12) as f64 / (1u64 << 52) as f64;
            let exponent = ((state >> 4) % 67) as i32 - 60;
            let sign = if state & 1 == 0 { 1.0 } else { -1.0 };
            same(sign * mantissa * 2f64.powi(exponent));
        }
    }

    #[test]
    fn equals_libm_at_the_branch_points_and_special_values() {
        // fdlibm's thresholds (tanh: ln(5/3)/2, ln(3)/2, 20; expm1 on 2|x|: ln2/2, 1.5 ln2,
        // k = 20 and k = 56) and a few ulps either side.
        let points = [
            0.2554,
            0.5493,
            20.0,
            0.173_286_795_139_986_3,
            0.519_860_385_419_959,
            6.93,
            19.41,
            19.75,
            0.25,
            0.125,
        ];
        for p in points {
            let mut x = p;
            for _ in 0..64 {
                same(x);
                same(-x);
                x = f64::from_bits(x.to_bits() + 1);
            }
            let mut x = p;
            for _ in 0..64 {
                same(x);
                x = f64::from_bits(x.to_bits() - 1);
            }
        }
        for k in -20_000..=20_000 {
            same(k as f64 * 1.1e-3);
        }
        for x in [
            0.0,
            -0.0,
            f64::MIN_POSITIVE,
            f64::MIN_POSITIVE / 3.0,
            -5e-324,
            1e-300,
            2f64.powi(-54),
            2f64.powi(-28),
            1e3,
            -1e300,
            f64::MAX,
            f64::INFINITY,
            f64::NEG_INFINITY,
            f64::NAN,
        ] {
            same(x);
        }
    }
}
