//! The scaled diversity regulariser (Eq. 2): nearby preferences should give
//! action distributions whose KL matches α times their L1 distance.

use super::rows::Rows;
use rand::Rng;
use rand_distr::StandardNormal;

/// Euclidean projection onto the probability simplex {x ≥ 0, Σx = 1}
/// (the sort-based algorithm of Held et al. 1974 / Duchi et al. 2008).
pub fn project_to_simplex(v: &mut [f64]) {
    let mut u = v.to_vec();
    u.sort_by(|a, b| b.total_cmp(a));
    let (mut cumsum, mut theta) = (0.0, 0.0);
    for (k, &uk) in u.iter().enumerate() {
        cumsum += uk;
        let t = (cumsum - 1.0) / (k + 1) as f64;
        if uk - t > 0.0 {
            theta = t;
        }
    }
    v.iter_mut().for_each(|x| *x = (*x - theta).max(0.0));
}

/// ω' = Π_Δ(ω + N(0, σ²I)), written into `out`.
pub fn perturb(omega: &[f32], sigma: f64, rng: &mut impl Rng, out: &mut [f32]) {
    let mut v: Vec<f64> = omega
        .iter()
        .map(|&w| w as f64 + sigma * rng.sample::<f64, _>(StandardNormal))
        .collect();
    project_to_simplex(&mut v);
    out.iter_mut().zip(&v).for_each(|(o, &x)| *o = x as f32);
}

/// Per-sample residual `D_t = KL_t − α‖ω_t − ω'_t‖₁`; the loss is mean D²
/// and ∂loss/∂KL_t = 2 D_t / B, which is returned.
pub fn loss_and_grad(kl: &[f64], omega: &Rows, omega2: &Rows, alpha: f64) -> (f64, Vec<f64>) {
    let b = kl.len() as f64;
    let mut loss = 0.0;
    let grad = kl
        .iter()
        .zip(omega.iter().zip(omega2.iter()))
        .map(|(&k, (w, w2))| {
            let l1: f64 = w.iter().zip(w2).map(|(a, b)| (a - b).abs() as f64).sum();
            let r = k - alpha * l1;
            loss += r * r / b;
            2.0 * r / b
        })
        .collect();
    (loss, grad)
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// Brute force: the closest simplex point on a fine grid (d = 3).
    fn grid_projection(v: &[f64]) -> Vec<f64> {
        let n = 400;
        let mut best = (f64::INFINITY, vec![0.0; 3]);
        for i in 0..=n {
            for j in 0..=n - i {
                let p = [
                    i as f64 / n as f64,
                    j as f64 / n as f64,
                    (n - i - j) as f64 / n as f64,
                ];
                let dist: f64 = p.iter().zip(v).map(|(a, b)| (a - b).powi(2)).sum();
                if dist < best.0 {
                    best = (dist, p.to_vec());
                }
            }
        }
        best.1
    }

    #[test]
    fn projection_matches_brute_force() {
        for v in [
            [0.2, 0.3, 0.5],
            [0.9, 0.4, -0.3],
            [-1.0, -2.0, 0.1],
            [2.0, 2.0, 2.0],
            [0.5, 0.6, 0.0],
        ] {
            let mut p = v.to_vec();
            project_to_simplex(&mut p);
            assert!((p.iter().sum::<f64>() - 1.0).abs() < 1e-12 && p.iter().all(|&x| x >= 0.0));
            for (a, b) in p.iter().zip(grid_projection(&v)) {
                assert!((a - b).abs() <= 2.5e-3, "{v:?}: {p:?}");
            }
        }
    }

    #[test]
    fn perturbation_stays_on_the_simplex_and_is_seeded() {
        let omega = [0.1f32, 0.0, 0.9];
        let (mut a, mut b) = ([0f32; 3], [0f32; 3]);
        perturb(&omega, 0.1, &mut ChaCha8Rng::seed_from_u64(4), &mut a);
        perturb(&omega, 0.1, &mut ChaCha8Rng::seed_from_u64(4), &mut b);
        assert_eq!(a, b);
        assert!((a.iter().sum::<f32>() - 1.0).abs() < 1e-6 && a.iter().all(|&x| x >= 0.0));
        assert_ne!(a, omega);
    }

    #[test]
    fn loss_is_zero_when_kl_equals_alpha_times_distance() {
        let omega = Rows::from_flat(vec![0.5, 0.5, 0.25, 0.75], 2);
        let omega2 = Rows::from_flat(vec![0.25, 0.75, 0.25, 0.75], 2);
        let (loss, grad) = loss_and_grad(&[0.5, 0.0], &omega, &omega2, 1.0);
        assert!(loss.abs() < 1e-12 && grad.iter().all(|g| g.abs() < 1e-12));
        let (loss, grad) = loss_and_grad(&[1.5, 0.0], &omega, &omega2, 1.0);
        assert!((loss - 0.5).abs() < 1e-12, "(1.5 − 0.5)² / 2");
        assert!((grad[0] - 1.0).abs() < 1e-12);
    }
}
