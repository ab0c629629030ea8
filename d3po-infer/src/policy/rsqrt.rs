//! 1/√v without `sqrtf` or a division, so the observation normaliser
//! vectorises (`libm::sqrtf` is a call per element and cost ~1 µs on a
//! 348-wide observation).

/// 1/√v for v ≥ 0: the classic bit-level first guess (≈3.4 % off), then
/// three Newton steps (error ≈ 1.7e-3 → 4.5e-6 → f32 rounding). Relative
/// error ≤ 1e-6 for normal v (unit test); v = 0 gives a huge finite value
/// (the normalised input is then 0 or clipped), v = +∞ gives 0.
#[inline(always)]
pub(crate) fn inv_sqrt(v: f32) -> f32 {
    let mut y = f32::from_bits(0x5f37_5a86_u32.wrapping_sub(v.to_bits() >> 1));
    let half = 0.5 * v;
    for _ in 0..3 {
        y *= 1.5 - half * y * y;
    }
    if v == f32::INFINITY { 0.0 } else { y }
}

#[cfg(test)]
mod tests {
    use super::inv_sqrt;

    #[test]
    fn relative_error_below_1e6_over_the_normal_range() {
        let mut worst = 0.0f64;
        let mut v = f32::MIN_POSITIVE;
        while v < f32::MAX / 2.0 {
            for k in [1.0f32, 1.37, 2.9, 3.999] {
                let x = v * k;
                let exact = 1.0 / (x as f64).sqrt();
                worst = worst.max(((inv_sqrt(x) as f64 - exact) / exact).abs());
            }
            v *= 4.0;
        }
        assert!(worst <= 1e-6, "worst relative error {worst}");
        assert_eq!(inv_sqrt(f32::INFINITY), 0.0);
        assert!(inv_sqrt(0.0).is_finite() && inv_sqrt(0.0) > 1e18);
        assert!((inv_sqrt(1.0) - 1.0).abs() <= 1e-7 && (inv_sqrt(4.0) - 0.5).abs() <= 1e-7);
    }
}
