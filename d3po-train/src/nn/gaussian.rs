//! Diagonal Gaussian with a state-independent log-std: the continuous actor.
//! All functions act on one sample (one row); gradients are *added* to the
//! caller's buffers, scaled by `scale`.

const HALF_LOG_2PI: f64 = 0.918_938_533_204_672_8;

/// log N(a; μ, diag σ²).
pub fn log_prob(a: &[f32], mu: &[f32], log_std: &[f32]) -> f64 {
    a.iter()
        .zip(mu)
        .zip(log_std)
        .map(|((&a, &m), &ls)| {
            let z = (a as f64 - m as f64) / (ls as f64).exp();
            -0.5 * z * z - ls as f64 - HALF_LOG_2PI
        })
        .sum()
}

/// Adds `scale · ∂ log N / ∂μ` to `d_mu` and `scale · ∂ log N / ∂ log σ` to `d_log_std`.
pub fn log_prob_grad(
    a: &[f32],
    mu: &[f32],
    log_std: &[f32],
    scale: f64,
    d_mu: &mut [f32],
    d_log_std: &mut [f32],
) {
    for j in 0..a.len() {
        let inv_var = (-2.0 * log_std[j] as f64).exp();
        let diff = a[j] as f64 - mu[j] as f64;
        d_mu[j] += (scale * diff * inv_var) as f32;
        d_log_std[j] += (scale * (diff * diff * inv_var - 1.0)) as f32;
    }
}

/// Entropy Σ (log σ + ½ log 2πe); its gradient with respect to each log σ is 1.
pub fn entropy(log_std: &[f32]) -> f64 {
    log_std
        .iter()
        .map(|&ls| ls as f64 + HALF_LOG_2PI + 0.5)
        .sum()
}

/// KL(N(μ_a, σ²) ‖ N(μ_b, σ²)) = Σ (μ_a − μ_b)² / (2σ̃²) for two means that
/// share the std, with σ̃ = max(σ, `std_floor`) treated as a constant.
///
/// Why the floor and the stop-gradient on σ: this KL grows like 1/σ², so a
/// shrinking std would make the diversity term (and its square) explode —
/// the failure seen in a reimplementation of the paper. The diversity term is
/// meant to shape how the *means* move with ω, not the exploration noise.
pub fn kl_shared_std(mu_a: &[f32], mu_b: &[f32], log_std: &[f32], std_floor: f64) -> f64 {
    mu_a.iter()
        .zip(mu_b)
        .zip(log_std)
        .map(|((&a, &b), &ls)| {
            let s = (ls as f64).exp().max(std_floor);
            let d = a as f64 - b as f64;
            d * d / (2.0 * s * s)
        })
        .sum()
}

/// Adds `scale · ∂KL/∂μ_a` to `d_mu_a` and `scale · ∂KL/∂μ_b` to `d_mu_b`
/// (see [`kl_shared_std`]).
pub fn kl_shared_std_grad(
    mu_a: &[f32],
    mu_b: &[f32],
    log_std: &[f32],
    std_floor: f64,
    scale: f64,
    d_mu_a: &mut [f32],
    d_mu_b: &mut [f32],
) {
    for j in 0..mu_a.len() {
        let s = (log_std[j] as f64).exp().max(std_floor);
        let g = scale * (mu_a[j] as f64 - mu_b[j] as f64) / (s * s);
        d_mu_a[j] += g as f32;
        d_mu_b[j] -= g as f32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn log_prob_matches_the_closed_form_density() {
        // N(0.5; 0.2, 0.7²) · N(-1; 0, e^{-1}²)
        let (a, mu, ls) = ([0.5f32, -1.0], [0.2f32, 0.0], [0.7f32.ln(), -1.0]);
        let pdf = |x: f64, m: f64, s: f64| {
            (-(x - m) * (x - m) / (2.0 * s * s)).exp() / (s * (2.0 * std::f64::consts::PI).sqrt())
        };
        let want = (pdf(0.5, 0.2, 0.7 as f32 as f64) * pdf(-1.0, 0.0, (-1.0f64).exp())).ln();
        assert!((log_prob(&a, &mu, &ls) - want).abs() < 1e-6);
    }

    #[test]
    fn gradients_match_central_differences() {
        let (a, mu, ls) = ([0.3f32, -0.4], [0.1f32, 0.2], [-0.5f32, 0.3]);
        let (mut dm, mut dl) = ([0f32; 2], [0f32; 2]);
        log_prob_grad(&a, &mu, &ls, 2.0, &mut dm, &mut dl);
        let h = 1e-3f32;
        for j in 0..2 {
            let (mut up, mut dn) = (mu, mu);
            up[j] += h;
            dn[j] -= h;
            let num = 2.0 * (log_prob(&a, &up, &ls) - log_prob(&a, &dn, &ls)) / (2.0 * h as f64);
            assert!((dm[j] as f64 - num).abs() < 1e-3, "mu {j}");
            let (mut up, mut dn) = (ls, ls);
            up[j] += h;
            dn[j] -= h;
            let num = 2.0 * (log_prob(&a, &mu, &up) - log_prob(&a, &mu, &dn)) / (2.0 * h as f64);
            assert!((dl[j] as f64 - num).abs() < 1e-3, "log_std {j}");
        }
        let (mut ga, mut gb) = ([0f32; 2], [0f32; 2]);
        let mu_b = [0.4f32, -0.3];
        kl_shared_std_grad(&mu, &mu_b, &ls, 0.0, 1.0, &mut ga, &mut gb);
        for j in 0..2 {
            let (mut up, mut dn) = (mu, mu);
            up[j] += h;
            dn[j] -= h;
            let num = (kl_shared_std(&up, &mu_b, &ls, 0.0) - kl_shared_std(&dn, &mu_b, &ls, 0.0))
                / (2.0 * h as f64);
            assert!((ga[j] as f64 - num).abs() < 1e-3);
            assert_eq!(ga[j], -gb[j]);
        }
    }

    #[test]
    fn kl_is_the_textbook_formula_and_the_floor_bounds_it() {
        // KL of N(1, 0.5²) from N(0, 0.5²) = 1/(2·0.25) = 2.
        let ls = [0.5f32.ln()];
        assert!((kl_shared_std(&[1.0], &[0.0], &ls, 0.0) - 2.0).abs() < 1e-6);
        // A tiny std with a floor of 0.1: 1/(2·0.01) = 50, not 5e9.
        let tiny = [(1e-5f32).ln()];
        assert!((kl_shared_std(&[1.0], &[0.0], &tiny, 0.1) - 50.0).abs() < 1e-6);
        assert!((entropy(&[0.0]) - 1.418_938_533_204_672_7).abs() < 1e-12);
    }
}
