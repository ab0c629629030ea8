//! Categorical distribution over logits: the discrete actor. Per-sample
//! functions; gradients are *added* to the caller's buffers, scaled.

/// log-softmax of `logits` into `out` (stable: shifted by the max).
pub fn log_softmax(logits: &[f32], out: &mut [f64]) {
    let max = logits.iter().fold(f32::NEG_INFINITY, |m, &z| m.max(z)) as f64;
    let lse = max
        + logits
            .iter()
            .map(|&z| (z as f64 - max).exp())
            .sum::<f64>()
            .ln();
    for (o, &z) in out.iter_mut().zip(logits) {
        *o = z as f64 - lse;
    }
}

/// log p(a); `logp` from [`log_softmax`].
pub fn log_prob(logp: &[f64], a: usize) -> f64 {
    logp[a]
}

/// Adds `scale · ∂ log p(a) / ∂z = scale · (onehot(a) − p)` to `d_logits`.
pub fn log_prob_grad(logp: &[f64], a: usize, scale: f64, d_logits: &mut [f32]) {
    for (k, (d, &lp)) in d_logits.iter_mut().zip(logp).enumerate() {
        let onehot = if k == a { 1.0 } else { 0.0 };
        *d += (scale * (onehot - lp.exp())) as f32;
    }
}

/// Entropy −Σ p log p.
pub fn entropy(logp: &[f64]) -> f64 {
    -logp.iter().map(|&lp| lp.exp() * lp).sum::<f64>()
}

/// Adds `scale · ∂H/∂z_k = −scale · p_k (log p_k + H)` to `d_logits`.
pub fn entropy_grad(logp: &[f64], scale: f64, d_logits: &mut [f32]) {
    let h = entropy(logp);
    for (d, &lp) in d_logits.iter_mut().zip(logp) {
        *d += (-scale * lp.exp() * (lp + h)) as f32;
    }
}

/// KL(p ‖ q) = Σ p (log p − log q).
pub fn kl(logp: &[f64], logq: &[f64]) -> f64 {
    logp.iter()
        .zip(logq)
        .map(|(&lp, &lq)| lp.exp() * (lp - lq))
        .sum()
}

/// Adds `scale · ∂KL/∂z_p` to `d_p` and `scale · ∂KL/∂z_q` to `d_q`:
/// ∂/∂z_p,k = p_k (log p_k − log q_k − KL), ∂/∂z_q,k = q_k − p_k.
pub fn kl_grad(logp: &[f64], logq: &[f64], scale: f64, d_p: &mut [f32], d_q: &mut [f32]) {
    let k = kl(logp, logq);
    for i in 0..logp.len() {
        let (p, q) = (logp[i].exp(), logq[i].exp());
        d_p[i] += (scale * p * (logp[i] - logq[i] - k)) as f32;
        d_q[i] += (scale * (q - p)) as f32;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn lsm(z: &[f32]) -> Vec<f64> {
        let mut out = vec![0.0; z.len()];
        log_softmax(z, &mut out);
        out
    }

    #[test]
    fn log_softmax_is_stable_and_normalised() {
        let lp = lsm(&[1000.0, 1000.0]);
        assert!((lp[0] - 0.5f64.ln()).abs() < 1e-12);
        let lp = lsm(&[0.1, -2.0, 3.0]);
        assert!((lp.iter().map(|v| v.exp()).sum::<f64>() - 1.0).abs() < 1e-12);
        assert!((entropy(&lsm(&[0.0; 4])) - 4f64.ln()).abs() < 1e-12);
    }

    #[test]
    fn gradients_match_central_differences() {
        let z = [0.3f32, -0.7, 1.1];
        let zq = [-0.2f32, 0.4, 0.0];
        let h = 1e-3f32;
        let (mut dlp, mut dh, mut dp, mut dq) = ([0f32; 3], [0f32; 3], [0f32; 3], [0f32; 3]);
        log_prob_grad(&lsm(&z), 2, 1.0, &mut dlp);
        entropy_grad(&lsm(&z), 1.0, &mut dh);
        kl_grad(&lsm(&z), &lsm(&zq), 1.0, &mut dp, &mut dq);
        for k in 0..3 {
            let (mut up, mut dn) = (z, z);
            up[k] += h;
            dn[k] -= h;
            let d = |f: &dyn Fn(&[f32]) -> f64| (f(&up) - f(&dn)) / (2.0 * h as f64);
            assert!((dlp[k] as f64 - d(&|z| log_prob(&lsm(z), 2))).abs() < 1e-4);
            assert!((dh[k] as f64 - d(&|z| entropy(&lsm(z)))).abs() < 1e-4);
            assert!((dp[k] as f64 - d(&|z| kl(&lsm(z), &lsm(&zq)))).abs() < 1e-4);
            let (mut up, mut dn) = (zq, zq);
            up[k] += h;
            dn[k] -= h;
            let num = (kl(&lsm(&z), &lsm(&up)) - kl(&lsm(&z), &lsm(&dn))) / (2.0 * h as f64);
            assert!((dq[k] as f64 - num).abs() < 1e-4);
        }
    }
}
