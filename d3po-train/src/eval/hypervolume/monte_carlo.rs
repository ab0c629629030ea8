//! Seeded Monte-Carlo hypervolume estimate for fronts too large for exact
//! computation: draw points uniformly in the bounding box `[ref, max]` and
//! count the fraction dominated by the front. Unbiased; the 95% interval is
//! the Wilson score interval of the hit fraction (well behaved even when the
//! fraction is near 0 or 1), scaled by the box volume.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::rows::{box_volume, row};

/// z for a two-sided 95% interval.
const Z95: f64 = 1.959_963_984_540_054;

/// Estimate and 95% interval `(value, [low, high])` for `n` rows of `set`
/// (`d` columns, reference at the origin, coordinates positive).
pub(super) fn estimate(
    set: &[f64],
    n: usize,
    d: usize,
    samples: u64,
    seed: u64,
) -> (f64, [f64; 2]) {
    if n == 0 || samples == 0 {
        return (0.0, [0.0, 0.0]);
    }
    let mut upper = vec![0.0f64; d];
    for i in 0..n {
        for (u, &x) in upper.iter_mut().zip(row(set, d, i)) {
            *u = u.max(x);
        }
    }
    let box_vol = box_volume(&upper);
    // Large boxes first: a random sample is most likely inside one of them,
    // which ends the scan early.
    let mut order: Vec<usize> = (0..n).collect();
    order.sort_by(|&a, &b| box_volume(row(set, d, b)).total_cmp(&box_volume(row(set, d, a))));
    let sorted: Vec<f64> = order
        .iter()
        .flat_map(|&i| row(set, d, i).iter().copied())
        .collect();

    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sample = vec![0.0f64; d];
    let mut hits = 0u64;
    for _ in 0..samples {
        for (s, &u) in sample.iter_mut().zip(&upper) {
            *s = rng.random::<f64>() * u;
        }
        let hit = sorted
            .chunks_exact(d)
            .any(|p| p.iter().zip(&sample).all(|(a, b)| a >= b));
        hits += u64::from(hit);
    }
    let n_s = samples as f64;
    let frac = hits as f64 / n_s;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n_s;
    let centre = (frac + z2 / (2.0 * n_s)) / denom;
    let half = Z95 / denom * (frac * (1.0 - frac) / n_s + z2 / (4.0 * n_s * n_s)).sqrt();
    let low = (centre - half).max(0.0);
    let high = (centre + half).min(1.0);
    (box_vol * frac, [box_vol * low, box_vol * high])
}
