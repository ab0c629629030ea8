//! exp, ln and sin/cos of a turn in f32 arithmetic only, for sampling.
//!
//! `libm`'s `expf`, `logf`, `sinf`, `cosf` evaluate in f64 (musl's ports),
//! which on a single-precision FPU (Cortex-M4F/M7) links the soft-double
//! routines and runs them per action. These are the Cephes single-precision
//! polynomials (S. Moshier) with exact range reductions: a few ulp, checked
//! against f64 by the tests below. Every step is an IEEE f32 operation, so
//! every target computes the same bits.

#![allow(clippy::excessive_precision)]

/// ln 2 split so that `n · LN2_HI` is exact for |n| < 2⁹.
const LN2_HI: f32 = 0.693_359_375;
const LN2_LO: f32 = -2.121_944_4e-4;

/// e^x. Overflows to ∞ above ≈ 88.72; results below 2⁻¹²⁶ (x < ≈ -87.3) are
/// flushed to 0 (they only ever weigh a draw, where they are negligible).
pub(crate) fn exp(x: f32) -> f32 {
    if x.is_nan() {
        return x;
    }
    if x > 88.72 {
        return f32::INFINITY;
    }
    if x < -87.33 {
        return 0.0;
    }
    // x = n·ln2 + r, |r| ≤ ln2/2; e^x = 2ⁿ · e^r.
    let n = (x * core::f32::consts::LOG2_E + if x < 0.0 { -0.5 } else { 0.5 }) as i32;
    let r = (x - n as f32 * LN2_HI) - n as f32 * LN2_LO;
    let z = r * r;
    let p = (((((1.987_569_15e-4 * r + 1.398_199_950_7e-3) * r + 8.333_451_907_3e-3) * r
        + 4.166_579_589_4e-2)
        * r
        + 1.666_666_545_9e-1)
        * r
        + 5.000_000_120_1e-1)
        * z
        + r
        + 1.0;
    // p ∈ [0.7, 1.42] and n ∈ [-126, 128]: scale in two exact steps.
    let half = n / 2;
    p * pow2(half) * pow2(n - half)
}

/// 2ⁿ for n ∈ [-126, 127].
fn pow2(n: i32) -> f32 {
    f32::from_bits(((n + 127) as u32) << 23)
}

/// ln x for a positive normal x (callers pass 1 − u with u ∈ [0, 1)).
pub(crate) fn ln(x: f32) -> f32 {
    // x = m · 2ᵉ with m ∈ [√½, √2), so ln x = e·ln2 + ln(1 + f), f = m − 1.
    let bits = x.to_bits();
    let mut e = ((bits >> 23) & 0xff) as i32 - 126;
    let mut m = f32::from_bits((bits & 0x007f_ffff) | 0x3f00_0000); // [0.5, 1)
    if m < core::f32::consts::FRAC_1_SQRT_2 {
        e -= 1;
        m = m + m - 1.0;
    } else {
        m -= 1.0;
    }
    let f = m;
    let z = f * f;
    let mut y =
        ((((((((7.037_683_629_2e-2 * f - 1.151_461_031_0e-1) * f + 1.167_699_874_0e-1) * f
            - 1.242_014_084_6e-1)
            * f
            + 1.424_932_278_7e-1)
            * f
            - 1.666_805_766_5e-1)
            * f
            + 2.000_071_476_5e-1)
            * f
            - 2.499_999_399_3e-1)
            * f
            + 3.333_333_117_4e-1)
            * f
            * z;
    let e = e as f32;
    y += e * LN2_LO;
    y -= 0.5 * z;
    f + y + e * LN2_HI
}

/// (sin 2πu, cos 2πu) for u ∈ [0, 1).
pub(crate) fn sin_cos_turn(u: f32) -> (f32, f32) {
    // Nearest quarter turn q; the rest u − q/4 ∈ [-1/8, 1/8] is exact.
    let q = (u * 4.0 + 0.5) as i32;
    let x = (u - q as f32 * 0.25) * core::f32::consts::TAU;
    let z = x * x;
    let s = x + x * z * ((-1.951_529_589_1e-4 * z + 8.332_160_873_6e-3) * z - 1.666_665_461_1e-1);
    let c = 1.0 - 0.5 * z
        + z * z
            * ((2.443_315_711_809_948e-5 * z - 1.388_731_625_493_765e-3) * z
                + 4.166_664_568_298_827e-2);
    match q & 3 {
        0 => (s, c),
        1 => (c, -s),
        2 => (-s, -c),
        _ => (-c, s),
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Error in units of the f32 spacing at the f64 value.
    fn ulps(got: f32, want: f64) -> f64 {
        let spacing = (want.abs().max(f32::MIN_POSITIVE as f64) as f32).to_bits();
        let ulp = f32::from_bits(spacing + 1) as f64 - f32::from_bits(spacing) as f64;
        (got as f64 - want).abs() / ulp
    }

    #[test]
    fn exp_within_2_ulp_of_f64() {
        let mut worst = 0.0f64;
        for i in 0..=400_000 {
            let x = -87.0 + 175.5 * i as f32 / 400_000.0;
            worst = worst.max(ulps(exp(x), (x as f64).exp()));
        }
        assert!(worst <= 2.0, "exp: {worst} ulp");
        assert_eq!(exp(0.0), 1.0);
        assert_eq!(exp(89.0), f32::INFINITY);
        assert_eq!(exp(-90.0), 0.0);
        assert!(exp(f32::NAN).is_nan());
    }

    #[test]
    fn ln_within_2_ulp_of_f64() {
        let mut worst = 0.0f64;
        // Every value 1 − u the sampler can pass (u = k / 2²⁴) and beyond 1.
        for k in 0..(1 << 24) {
            let x = 1.0 - k as f32 / 16_777_216.0;
            let want = (x as f64).ln();
            // Near x = 1 the result is tiny: measure against its own spacing.
            worst = worst.max(ulps(ln(x), want));
        }
        for x in [2.0f32, 10.0, 1e30, f32::MIN_POSITIVE] {
            worst = worst.max(ulps(ln(x), (x as f64).ln()));
        }
        assert!(worst <= 2.0, "ln: {worst} ulp");
        assert_eq!(ln(1.0), 0.0);
    }

    #[test]
    fn sin_cos_within_2e_7_of_f64() {
        let mut worst = 0.0f64;
        for k in 0..(1 << 20) {
            let u = k as f32 / (1 << 20) as f32;
            let (s, c) = sin_cos_turn(u);
            let a = u as f64 * core::f64::consts::TAU;
            worst = worst
                .max((s as f64 - a.sin()).abs())
                .max((c as f64 - a.cos()).abs());
        }
        assert!(worst <= 2e-7, "sin/cos: {worst}");
        assert_eq!(sin_cos_turn(0.0), (0.0, 1.0));
        assert_eq!(sin_cos_turn(0.25), (1.0, 0.0));
    }
}
