//! Seeded Monte-Carlo hypervolume estimate for fronts too large for exact
//! computation: draw points uniformly in the bounding box `[ref, max]` and
//! count the fraction dominated by the front. Unbiased; the 95% interval is
//! the Wilson score interval of the hit fraction (well behaved even when the
//! fraction is near 0 or 1), scaled by the box volume. Whether a sample is
//! dominated is asked of a [`DominanceIndex`] built once over the front, not
//! by scanning it: the value is the same, the cost per sample grows far
//! slower than the front (see the test below, which counts comparisons).

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::rows::{box_volume, row};
use crate::dominance::index::DominanceIndex;
use crate::progress::{Progress, Ticker};

/// z for a two-sided 95% interval.
const Z95: f64 = 1.959_963_984_540_054;

/// Name of the estimate's stage in [`Progress`] reports (units: samples).
pub const MONTE_CARLO_STAGE: &str = "Monte-Carlo hypervolume";

/// Estimate and 95% interval `(value, [low, high])` for `n` rows of `set`
/// (`d` columns, reference at the origin, coordinates positive).
pub(super) fn estimate(
    set: &[f64],
    n: usize,
    d: usize,
    samples: u64,
    seed: u64,
    progress: &dyn Progress,
) -> (f64, [f64; 2]) {
    estimate_counting(set, n, d, samples, seed, progress).0
}

/// [`estimate`], also returning the number of vector comparisons its
/// dominance checks made (the cost that must not grow like `n`).
pub(super) fn estimate_counting(
    set: &[f64],
    n: usize,
    d: usize,
    samples: u64,
    seed: u64,
    progress: &dyn Progress,
) -> ((f64, [f64; 2]), u64) {
    if n == 0 || samples == 0 {
        return ((0.0, [0.0, 0.0]), 0);
    }
    let mut upper = vec![0.0f64; d];
    for i in 0..n {
        for (u, &x) in upper.iter_mut().zip(row(set, d, i)) {
            *u = u.max(x);
        }
    }
    let box_vol = box_volume(&upper);
    // "Is the sample dominated?" through the index: a few boxes near the
    // sample instead of a scan of the front (ranks unused: any point counts).
    let index = DominanceIndex::new(&set[..n * d], d, &vec![0; n]);

    let ticker = Ticker::start(progress, MONTE_CARLO_STAGE, samples);
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut sample = vec![0.0f64; d];
    let mut hits = 0u64;
    let mut comparisons = 0u64;
    for _ in 0..samples {
        for (s, &u) in sample.iter_mut().zip(&upper) {
            *s = rng.random::<f64>() * u;
        }
        hits += u64::from(index.weakly_dominated(&sample, &mut comparisons));
        ticker.add(1);
    }
    ticker.finish();
    let n_s = samples as f64;
    let frac = hits as f64 / n_s;
    let z2 = Z95 * Z95;
    let denom = 1.0 + z2 / n_s;
    let centre = (frac + z2 / (2.0 * n_s)) / denom;
    let half = Z95 / denom * (frac * (1.0 - frac) / n_s + z2 / (4.0 * n_s * n_s)).sqrt();
    let low = (centre - half).max(0.0);
    let high = (centre + half).min(1.0);
    (
        (box_vol * frac, [box_vol * low, box_vol * high]),
        comparisons,
    )
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::progress::Silent;

    /// Comparisons per sample on an `n`-point front on the simplex (all
    /// non-dominated); a scan costs up to `n` for every sample that misses.
    fn cost_per_sample(n: usize, d: usize) -> f64 {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let set: Vec<f64> = (0..n)
            .flat_map(|_| {
                let e: Vec<f64> = (0..d).map(|_| -(1.0 - rng.random::<f64>()).ln()).collect();
                let s: f64 = e.iter().sum();
                e.into_iter().map(move |x| x / s)
            })
            .collect();
        let samples = 20_000;
        let (_, comparisons) = estimate_counting(&set, n, d, samples, 1, &Silent);
        comparisons as f64 / samples as f64
    }

    #[test]
    fn dominance_checks_do_not_grow_like_the_front() {
        for d in [3, 4, 9] {
            let small = cost_per_sample(2_000, d);
            let large = cost_per_sample(64_000, d);
            eprintln!("d {d}: {small:.1} → {large:.1} comparisons per sample");
            // 32× the points: a scan would cost up to 32× per sample.
            assert!(large < 4.0 * small, "d {d}: {small} → {large}");
            // Most samples miss the front, and a scan pays 64 000 for each.
            assert!(large < 640.0, "d {d}: {large} per sample");
        }
    }
}
