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
    Ok((0..count).map(|_| sample(&mut rng, dim)).collect())
}

/// One Dirichlet(1) vector.
pub(crate) fn sample(rng: &mut ChaCha8Rng, dim: usize) -> Vec<f64> {
    loop {
        let mut w: Vec<f64> = (0..dim).map(|_| Exp1.sample(rng)).collect();
        let sum: f64 = w.iter().sum();
        // The sum is 0 only if every draw is exactly 0 (probability ~0).
        if sum > 0.0 {
            w.iter_mut().for_each(|x| *x /= sum);
            return w;
        }
    }
}
