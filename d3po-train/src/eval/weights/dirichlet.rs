//! Dirichlet(1) weights: uniform on the simplex. Drawn as normalised i.i.d.
//! Exp(1) variables (Gamma(1) = Exp(1)), the textbook construction NumPy's
//! `Generator.dirichlet` also uses for α ≥ 0.1; same distribution, different
//! stream than NumPy.

use rand::SeedableRng;
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Exp1};

use super::check_dim_count;
use crate::eval::MetricError;

/// `count` Dirichlet(1) weights of dimension `dim`, from `seed` (ChaCha8).
pub fn dirichlet_weights(
    dim: usize,
    count: usize,
    seed: u64,
) -> Result<Vec<Vec<f64>>, MetricError> {
    check_dim_count(dim, count)?;
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    (0..count)
        .map(|_| {
            sample(&mut rng, dim).ok_or_else(|| {
                MetricError::InvalidArgument("Dirichlet(1): 100 draws of only zeros".into())
            })
        })
        .collect()
}

/// One Dirichlet(1) vector; `None` if 100 draws in a row were all 0 (the
/// sum is 0 only if every Exp(1) draw is exactly 0: probability ~0, but a
/// loop without a bound is one a broken generator never leaves).
fn sample(rng: &mut ChaCha8Rng, dim: usize) -> Option<Vec<f64>> {
    for _ in 0..100 {
        let mut w: Vec<f64> = (0..dim).map(|_| Exp1.sample(rng)).collect();
        let sum: f64 = w.iter().sum();
        if sum > 0.0 {
            w.iter_mut().for_each(|x| *x /= sum);
            return Some(w);
        }
    }
    None
}
