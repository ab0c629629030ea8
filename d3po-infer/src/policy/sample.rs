//! Turning caller-supplied uniform noise into Gaussian and categorical draws,
//! so embedded users keep control of their random number generator.

use super::elementary;
use crate::error::Error;

/// Checks that every entry is a uniform draw in [0, 1).
pub(crate) fn check_uniform(noise: &[f32]) -> Result<(), Error> {
    for (index, &u) in noise.iter().enumerate() {
        if !(u.is_finite() && (0.0..1.0).contains(&u)) {
            return Err(Error::NoiseOutOfRange { index });
        }
    }
    Ok(())
}

/// Box–Muller: two uniforms in [0, 1) → two independent N(0, 1) draws.
pub(crate) fn gaussian_pair(u1: f32, u2: f32) -> (f32, f32) {
    // 1 − u1 ∈ (0, 1], so the logarithm is finite.
    let r = libm::sqrtf(-2.0 * elementary::ln(1.0 - u1));
    let (sin, cos) = elementary::sin_cos_turn(u2);
    (r * cos, r * sin)
}

/// Index drawn from softmax(logits) by inverting its CDF at `u` ∈ [0, 1).
pub(crate) fn categorical(logits: &[f32], u: f32) -> usize {
    let max = logits.iter().fold(f32::NEG_INFINITY, |m, &z| m.max(z));
    let total: f32 = logits.iter().map(|&z| elementary::exp(z - max)).sum();
    let target = u * total;
    let mut cumulative = 0.0;
    for (k, &z) in logits.iter().enumerate() {
        cumulative += elementary::exp(z - max);
        if target < cumulative {
            return k;
        }
    }
    // Rounding can leave target ≥ the final sum: the last non-zero bucket.
    logits.len().saturating_sub(1)
}

/// First index of the largest logit (ties go to the lower index).
pub(crate) fn argmax(logits: &[f32]) -> usize {
    let mut best = 0;
    for (k, &z) in logits.iter().enumerate() {
        if z > logits[best] {
            best = k;
        }
    }
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn gaussian_moments() {
        // Deterministic low-discrepancy grid of uniforms: moments of N(0,1).
        let n = 400;
        let (mut s1, mut s2, mut count) = (0.0f64, 0.0f64, 0usize);
        for i in 0..n {
            for j in 0..n {
                let (a, b) =
                    gaussian_pair((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
                for z in [a, b] {
                    s1 += z as f64;
                    s2 += (z as f64).powi(2);
                    count += 1;
                }
            }
        }
        let mean = s1 / count as f64;
        let var = s2 / count as f64 - mean * mean;
        assert!(mean.abs() < 1e-3, "mean {mean}");
        assert!((var - 1.0).abs() < 0.02, "var {var}");
        let (a, _) = gaussian_pair(0.0, 0.0);
        assert_eq!(a, 0.0);
    }

    #[test]
    fn categorical_frequencies() {
        let logits = [0.0f32, (2.0f32).ln(), (5.0f32).ln()]; // probs 1/8, 2/8, 5/8
        let n = 8000;
        let mut counts = [0usize; 3];
        for i in 0..n {
            counts[categorical(&logits, (i as f32 + 0.5) / n as f32)] += 1;
        }
        assert_eq!(counts, [1000, 2000, 5000]);
        assert_eq!(categorical(&logits, 0.999_999_9), 2);
        assert_eq!(argmax(&[1.0, 3.0, 3.0, -1.0]), 1);
    }

    #[test]
    fn uniform_checks() {
        assert!(check_uniform(&[0.0, 0.5, 0.999_999_94]).is_ok());
        assert_eq!(
            check_uniform(&[0.5, 1.0]),
            Err(Error::NoiseOutOfRange { index: 1 })
        );
        assert_eq!(
            check_uniform(&[-0.1]),
            Err(Error::NoiseOutOfRange { index: 0 })
        );
        assert_eq!(
            check_uniform(&[f32::NAN]),
            Err(Error::NoiseOutOfRange { index: 0 })
        );
    }
}
