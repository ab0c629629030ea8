//! A branch-free rational tanh that LLVM vectorises.
//!
//! tanh(x) ≈ x·P(x²)/Q(x²) with P of degree 3 and Q of degree 4 in x², fitted
//! by iteratively reweighted least squares (Lawson) on [0, 8.2]
//! (`scripts/fit_tanh.py`), and x clamped to ±8.2 where tanh is within
//! 1.5e-7 of ±1. Max absolute error evaluated in f32 over a 4·10⁶-point grid
//! of [-12, 12]: 4.5e-7 (the unit test re-checks ≤ 1e-6). `libm::tanhf`
//! costs ~10 ns per call and does not vectorise.

// Coefficients as an earlier run of the fit printed them (f32 rounds them);
// `scripts/fit_tanh.py` as committed reproduces them to ~6 digits (its own
// set measures 4.8e-7, these 4.5e-7).
#![allow(clippy::excessive_precision)]

const CLAMP: f32 = 8.2;
const P1: f32 = 9.999_992_177e-1;
const P3: f32 = 1.289_539_078e-1;
const P5: f32 = 2.919_378_594e-3;
const P7: f32 = 1.110_303_165e-5;
const Q2: f32 = 4.622_844_063e-1;
const Q4: f32 = 2.368_386_613e-2;
const Q6: f32 = 2.342_974_146e-4;
const Q8: f32 = 2.358_187_105e-7;

/// tanh with absolute error ≤ 1e-6 (4.5e-7 measured), NaN in → NaN out.
#[inline(always)]
pub fn fast_tanh(x: f32) -> f32 {
    let x = x.clamp(-CLAMP, CLAMP);
    let x2 = x * x;
    let p = x * (P1 + x2 * (P3 + x2 * (P5 + x2 * P7)));
    let q = 1.0 + x2 * (Q2 + x2 * (Q4 + x2 * (Q6 + x2 * Q8)));
    (p / q).clamp(-1.0, 1.0)
}

/// Applies [`fast_tanh`] in place; written as a plain loop so it vectorises.
#[inline]
pub(crate) fn tanh_in_place(v: &mut [f32]) {
    for x in v {
        *x = fast_tanh(*x);
    }
}

#[cfg(test)]
mod tests {
    use super::fast_tanh;

    #[test]
    fn max_error_below_1e6() {
        let mut worst = 0.0f64;
        let n = 2_000_000;
        for i in 0..=n {
            let x = -12.0 + 24.0 * i as f64 / n as f64;
            let err = (fast_tanh(x as f32) as f64 - (x as f32 as f64).tanh()).abs();
            worst = worst.max(err);
        }
        assert!(worst <= 1e-6, "max error {worst}");
        assert_eq!(fast_tanh(0.0), 0.0);
        assert!((fast_tanh(f32::INFINITY) - 1.0).abs() <= 1e-6);
        assert!((fast_tanh(f32::NEG_INFINITY) + 1.0).abs() <= 1e-6);
        assert!(fast_tanh(f32::NAN).is_nan());
        // Odd symmetry is exact.
        for x in [0.1f32, 0.7, 2.5, 5.0] {
            assert_eq!(fast_tanh(-x), -fast_tanh(x));
        }
    }
}
