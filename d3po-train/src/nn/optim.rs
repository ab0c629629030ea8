//! Adam (Kingma & Ba 2015) over a flat parameter slice, and global
//! gradient-norm clipping.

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

    /// One descent step: `params -= lr · m̂ / (√v̂ + eps)`.
    pub fn step(&mut self, params: &mut [f32], grads: &[f32]) {
        assert_eq!(params.len(), self.m.len(), "Adam: parameter count changed");
        assert_eq!(grads.len(), self.m.len(), "Adam: gradient length");
        self.t = self.t.saturating_add(1);
        let c1 = 1.0 - self.beta1.powi(self.t);
        let c2 = 1.0 - self.beta2.powi(self.t);
        let step = self.lr / c1;
        for (((p, &g), m), v) in params
            .iter_mut()
            .zip(grads)
            .zip(&mut self.m)
            .zip(&mut self.v)
        {
            *m = self.beta1 * *m + (1.0 - self.beta1) * g;
            *v = self.beta2 * *v + (1.0 - self.beta2) * g * g;
            *p -= step * *m / ((*v / c2).sqrt() + self.eps);
        }
    }
}

/// Euclidean norm of all the gradients together (f64 accumulation).
pub fn grad_norm(grads: &[&[f32]]) -> f64 {
    grads
        .iter()
        .flat_map(|g| g.iter())
        .map(|&g| g as f64 * g as f64)
        .sum::<f64>()
        .sqrt()
}

/// Scales the gradients so that their global norm is at most `max_norm`;
/// returns the norm before clipping (PyTorch's `clip_grad_norm_`).
pub fn clip_grad_norm(grads: &mut [&mut [f32]], max_norm: f64) -> f64 {
    let norm = grads
        .iter()
        .flat_map(|g| g.iter())
        .map(|&g| g as f64 * g as f64)
        .sum::<f64>()
        .sqrt();
    if norm > max_norm && norm.is_finite() {
        let scale = (max_norm / (norm + 1e-6)) as f32;
        grads
            .iter_mut()
            .for_each(|g| g.iter_mut().for_each(|v| *v *= scale));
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
