//! Adam (Kingma & Ba 2015) over a flat parameter slice, and global
//! gradient-norm clipping.
//!
//! The loops are plain Rust, compiled for the CPU's SIMD width by
//! [`vectorised`](super::simd::vectorised).

use super::simd::vectorised;

/// Adam with bias correction. `eps` defaults to 1e-5, the PPO convention
/// (PyTorch's default 1e-8 makes the first steps of tiny-gradient
/// parameters, such as the log-std, needlessly large).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Adam {
    pub lr: f32,
    pub beta1: f32,
    pub beta2: f32,
    pub eps: f32,
    m: Vec<f32>,
    v: Vec<f32>,
    t: i32,
}

impl Adam {
    pub fn new(len: usize, lr: f32) -> Self {
        Self {
            lr,
            beta1: 0.9,
            beta2: 0.999,
            eps: 1e-5,
            m: vec![0.0; len],
            v: vec![0.0; len],
            t: 0,
        }
    }

    /// Steps taken so far.
    pub fn steps(&self) -> i32 {
        self.t
    }

    /// Checks a deserialised optimiser for `len` parameters: both moments of
    /// that length and finite (v ≥ 0), a non-negative step count, finite
    /// hyper-parameters with β in [0, 1) and ε > 0 — what [`step`](Self::step)
    /// assumes. The error names the field.
    pub fn check(&self, len: usize) -> anyhow::Result<()> {
        for (name, moment) in [("m", &self.m), ("v", &self.v)] {
            anyhow::ensure!(
                moment.len() == len,
                "{name} has {} entries, the parameters {len}",
                moment.len()
            );
            if let Some(i) = moment.iter().position(|x| !x.is_finite()) {
                anyhow::bail!("{name}[{i}] = {} is not finite", moment[i]);
            }
        }
        if let Some(i) = self.v.iter().position(|&x| x < 0.0) {
            anyhow::bail!("v[{i}] = {} is negative (a second moment)", self.v[i]);
        }
        anyhow::ensure!(self.t >= 0, "t = {} is negative (a step count)", self.t);
        anyhow::ensure!(
            self.lr.is_finite() && self.lr >= 0.0,
            "lr = {} must be finite and ≥ 0",
            self.lr
        );
        for (name, b) in [("beta1", self.beta1), ("beta2", self.beta2)] {
            anyhow::ensure!((0.0..1.0).contains(&b), "{name} = {b} is outside [0, 1)");
        }
        anyhow::ensure!(
            self.eps.is_finite() && self.eps > 0.0,
            "eps = {} must be positive and finite",
            self.eps
        );
        Ok(())
    }

    /// One descent step: `params -= lr · m̂ / (√v̂ + eps)`, in one pass over
    /// the parameters and both moments (bias corrections precomputed).
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert_eq!(params.len(), self.m.len(), "Adam: parameter count changed");
        assert_eq!(grads.len(), self.m.len(), "Adam: gradient length");
        self.t = self.t.saturating_add(1);
        let (b1, b2, eps) = (self.beta1, self.beta2, self.eps);
        let (one_b1, one_b2) = (1.0 - b1, 1.0 - b2);
        let c1 = 1.0 - b1.powi(self.t);
        let c2 = 1.0 - b2.powi(self.t);
        // √(v / c2) = √v · (1/√c2): one division per parameter, not two.
        let inv_sqrt_c2 = 1.0 / c2.sqrt();
        let step = self.lr / c1;
        let (ms, vs) = (&mut self.m, &mut self.v);
        vectorised(
            #[inline(always)]
            || {
                for (((p, &g), m), v) in params.iter_mut().zip(grads).zip(ms).zip(vs) {
                    *m = b1 * *m + one_b1 * g;
                    *v = b2 * *v + one_b2 * g * g;
                    *p -= step * *m / (v.sqrt() * inv_sqrt_c2 + eps);
                }
            },
        )
    }
}

/// Σ x_i y_i in f64, on eight independent partial sums: the additions are not
/// one long dependency chain (f64 rounding differs from a left-to-right sum
/// only in the last bits).
pub fn dot(x: &[f32], y: &[f32]) -> f64 {
    assert_eq!(x.len(), y.len(), "dot: lengths");
    const LANES: usize = 8;
    let mut acc = [0.0f64; LANES];
    let (xc, yc) = (x.chunks_exact(LANES), y.chunks_exact(LANES));
    let tail: f64 = xc
        .remainder()
        .iter()
        .zip(yc.remainder())
        .map(|(&a, &b)| a as f64 * b as f64)
        .sum();
    vectorised(
        #[inline(always)]
        || {
            for (a, b) in xc.zip(yc) {
                for ((s, &a), &b) in acc.iter_mut().zip(a).zip(b) {
                    *s += a as f64 * b as f64;
                }
            }
        },
    );
    acc.iter().sum::<f64>() + tail
}

/// Euclidean norm of all the gradients together (f64 accumulation).
pub fn grad_norm(grads: &[&[f32]]) -> f64 {
    grads.iter().map(|g| dot(g, g)).sum::<f64>().sqrt()
}

/// Scales the gradients so that their global norm is at most `max_norm`;
/// returns the norm before clipping (PyTorch's `clip_grad_norm_`).
pub fn clip_grad_norm(grads: &mut [&mut [f32]], max_norm: f64) -> f64 {
    let norm = grads.iter().map(|g| dot(g, g)).sum::<f64>().sqrt();
    if norm > max_norm && norm.is_finite() {
        let scale = (max_norm / (norm + 1e-6)) as f32;
        vectorised(
            #[inline(always)]
            || {
                grads
                    .iter_mut()
                    .for_each(|g| g.iter_mut().for_each(|v| *v *= scale))
            },
        );
    }
    norm
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn first_adam_step_moves_each_parameter_by_lr() {
        // With bias correction, step 1 is lr · g/(|g| + eps) ≈ lr · sign(g).
        let mut p = vec![1.0f32, -2.0, 0.5];
        let mut adam = Adam::new(3, 0.1);
        adam.step(&mut p, &[3.0, -0.01, 0.0]);
        assert!((p[0] - 0.9).abs() < 1e-5);
        assert!((p[1] - (-2.0 + 0.1 * 0.01 / (0.01 + 1e-5))).abs() < 1e-5);
        assert_eq!(p[2], 0.5);
    }

    #[test]
    fn adam_minimises_a_quadratic() {
        let mut p = vec![5.0f32, -3.0];
        let mut adam = Adam::new(2, 0.05);
        for _ in 0..2000 {
            let g = [2.0 * (p[0] - 1.0), 2.0 * (p[1] + 2.0)];
            adam.step(&mut p, &g);
        }
        assert!(
            (p[0] - 1.0).abs() < 1e-2 && (p[1] + 2.0).abs() < 1e-2,
            "{p:?}"
        );
    }

    #[test]
    fn dot_matches_a_plain_sum() {
        let x: Vec<f32> = (0..37).map(|i| (i as f32 * 0.37).sin()).collect();
        let y: Vec<f32> = (0..37).map(|i| (i as f32 * 0.91).cos()).collect();
        let plain: f64 = x.iter().zip(&y).map(|(&a, &b)| a as f64 * b as f64).sum();
        assert!((dot(&x, &y) - plain).abs() < 1e-12);
        assert_eq!(dot(&[], &[]), 0.0);
    }

    #[test]
    fn clipping_scales_to_the_max_norm_across_buffers() {
        let mut a = vec![3.0f32];
        let mut b = vec![4.0f32];
        let before = clip_grad_norm(&mut [&mut a, &mut b], 1.0);
        assert!((before - 5.0).abs() < 1e-12);
        assert!((grad_norm(&[&a, &b]) - 1.0).abs() < 1e-5);
        assert!((a[0] / b[0] - 0.75).abs() < 1e-6, "direction kept");
        let mut c = vec![0.3f32];
        clip_grad_norm(&mut [&mut c], 1.0);
        assert_eq!(c[0], 0.3, "below the limit nothing changes");
    }
}
