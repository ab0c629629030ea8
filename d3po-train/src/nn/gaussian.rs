//! Diagonal Gaussian with a state-independent log-std: the continuous actor.
//! All functions act on one sample (one row); gradients are *added* to the
//! caller's buffers, scaled by `scale`.

const HALF_LOG_2PI: f64 = 0.918_938_533_204_672_8;

/// The std-dependent terms, computed once per batch (the log-std is shared
/// by every sample) so the per-sample functions need no `exp`.
#[derive(Clone, Debug)]
pub struct DiagStd {
    /// 1/σ_j².
    pub inv_var: Vec<f64>,
    /// Σ_j (−log σ_j − ½ log 2π), the log-density's constant.
    pub log_norm: f64,
}

impl DiagStd {
    pub fn new(log_std: &[f32]) -> Self {
        Self {
            inv_var: log_std.iter().map(|&ls| (-2.0 * ls as f64).exp()).collect(),
            log_norm: log_std.iter().map(|&ls| -(ls as f64) - HALF_LOG_2PI).sum(),
        }
    }

    /// 1/σ̃_j² with σ̃ = max(σ, `floor`), for [`kl_shared_std`].
    pub fn kl_inv_var(&self, floor: f64) -> Vec<f64> {
        let cap = 1.0 / (floor * floor);
        self.inv_var.iter().map(|&iv| iv.min(cap)).collect()
    }
}

/// log N(a; μ, diag σ²).
pub fn log_prob(a: &[f32], mu: &[f32], std: &DiagStd) -> f64 {
    let q: f64 = a
        .iter()
        .zip(mu)
        .zip(&std.inv_var)
        .map(|((&a, &m), &iv)| {
            let d = a as f64 - m as f64;
            d * d * iv
        })
        .sum();
    std.log_norm - 0.5 * q
}

/// Adds `scale · ∂ log N / ∂μ` to `d_mu` and `scale · ∂ log N / ∂ log σ` to `d_log_std`.
pub fn log_prob_grad(
    a: &[f32],
    mu: &[f32],
    std: &DiagStd,
    scale: f64,
    d_mu: &mut [f32],
    d_log_std: &mut [f32],
) {
    for j in 0..a.len() {
        let iv = std.inv_var[j];
        let diff = a[j] as f64 - mu[j] as f64;
        d_mu[j] += (scale * diff * iv) as f32;
        d_log_std[j] += (scale * (diff * diff * iv - 1.0)) as f32;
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
/// share the std, with σ̃ = max(σ, floor) treated as a constant;
/// `kl_inv_var` is [`DiagStd::kl_inv_var`].
///
/// Why the floor and the stop-gradient on σ: this KL grows like 1/σ², so a
/// shrinking std would make the diversity term (and its square) explode —
/// the failure seen in a reimplementation of the paper. The diversity term is
/// meant to shape how the *means* move with ω, not the exploration noise.
pub fn kl_shared_std(mu_a: &[f32], mu_b: &[f32], kl_inv_var: &[f64]) -> f64 {
    mu_a.iter()
        .zip(mu_b)
        .zip(kl_inv_var)
        .map(|((&a, &b), &iv)| {
            let d = a as f64 - b as f64;
            0.5 * d * d * iv
        })
        .sum()
}

/// Adds `scale · ∂KL/∂μ_a` to `d_mu_a` and `scale · ∂KL/∂μ_b` to `d_mu_b`
/// (see [`kl_shared_std`]).
pub fn kl_shared_std_grad(
    mu_a: &[f32],
    mu_b: &[f32],
    kl_inv_var: &[f64],
    scale: f64,
    d_mu_a: &mut [f32],
    d_mu_b: &mut [f32],
) {
    for j in 0..mu_a.len() {
        let g = scale * (mu_a[j] as f64 - mu_b[j] as f64) * kl_inv_var[j];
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
        let want = (pdf(0.5, 0.2, f64::from(0.7f32)) * pdf(-1.0, 0.0, (-1.0f64).exp())).ln();
        assert!((log_prob(&a, &mu, &DiagStd::new(&ls)) - want).abs() < 1e-6);
    }

    #[test]
    fn gradients_match_central_differences() {
        let (a, mu, ls) = ([0.3f32, -0.4], [0.1f32, 0.2], [-0.5f32, 0.3]);
        let (mut dm, mut dl) = ([0f32; 2], [0f32; 2]);
        log_prob_grad(&a, &mu, &DiagStd::new(&ls), 2.0, &mut dm, &mut dl);
        let h = 1e-3f32;
        for j in 0..2 {
            let (mut up, mut dn) = (mu, mu);
            up[j] += h;
            dn[j] -= h;
            let num = 2.0
                * (log_prob(&a, &up, &DiagStd::new(&ls)) - log_prob(&a, &dn, &DiagStd::new(&ls)))
                / (2.0 * h as f64);
            assert!((dm[j] as f64 - num).abs() < 1e-3, "mu {j}");
            let (mut up, mut dn) = (ls, ls);
            up[j] += h;
            dn[j] -= h;
            let num = 2.0
                * (log_prob(&a, &mu, &DiagStd::new(&up)) - log_prob(&a, &mu, &DiagStd::new(&dn)))
                / (2.0 * h as f64);
            assert!((dl[j] as f64 - num).abs() < 1e-3, "log_std {j}");
        }
        let (mut ga, mut gb) = ([0f32; 2], [0f32; 2]);
        let mu_b = [0.4f32, -0.3];
        let kiv = DiagStd::new(&ls).kl_inv_var(1e-30);
        kl_shared_std_grad(&mu, &mu_b, &kiv, 1.0, &mut ga, &mut gb);
        for j in 0..2 {
            let (mut up, mut dn) = (mu, mu);
            up[j] += h;
            dn[j] -= h;
            let num = (kl_shared_std(&up, &mu_b, &kiv) - kl_shared_std(&dn, &mu_b, &kiv))
                / (2.0 * h as f64);
            assert!((ga[j] as f64 - num).abs() < 1e-3);
            assert_eq!(ga[j], -gb[j]);
        }
    }

    #[test]
    fn kl_is_the_textbook_formula_and_the_floor_bounds_it() {
        // KL of N(1, 0.5²) from N(0, 0.5²) = 1/(2·0.25) = 2.
        let ls = [0.5f32.ln()];
        assert!(
            (kl_shared_std(&[1.0], &[0.0], &DiagStd::new(&ls).kl_inv_var(1e-30)) - 2.0).abs()
                < 1e-6
        );
        // A tiny std with a floor of 0.1: 1/(2·0.01) = 50, not 5e9.
        let tiny = [(1e-5f32).ln()];
        assert!(
            (kl_shared_std(&[1.0], &[0.0], &DiagStd::new(&tiny).kl_inv_var(0.1)) - 50.0).abs()
                < 1e-6
        );
        assert!((entropy(&[0.0]) - 1.418_938_533_204_672_7).abs() < 1e-12);
    }
}
