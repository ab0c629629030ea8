//! Hypervolume speed on seeded random fronts.
//!
//! Fronts: directions |N(0, I)| normalised onto the positive unit sphere,
//! scaled by a radius uniform in [5, 10), reference point 0 — the same
//! construction as the moocore anchor in docs/ANCHORS.md §2, so the
//! numbers compare. Not every point is non-dominated (9-d, 2000 points: 1419
//! are); all are passed in, as a user would.
//!
//! Cases: 2-d and 3-d with 1000 points (sweeps), 9-d with 500 and 2000
//! points (exact WFG, one thread), and the 9-d 2000-point front by the
//! seeded Monte-Carlo estimate (10⁵ and 10⁶ samples) for comparison.
//!
//! `cargo bench --bench hypervolume`

use criterion::{BenchmarkId, Criterion, criterion_group, criterion_main};
use d3po_train::eval::hypervolume::{HvOptions, HvStrategy, hypervolume, hypervolume_with};
use rand::rngs::StdRng;
use rand::{Rng, SeedableRng};

/// `n` points in `d` dimensions on the positive sphere shell, from `seed`.
fn sphere_front(n: usize, d: usize, seed: u64) -> Vec<Vec<f64>> {
    let mut rng = StdRng::seed_from_u64(seed);
    (0..n)
        .map(|_| {
            // |N(0,1)| by Box–Muller, so no extra distribution crate is needed.
            let v: Vec<f64> = (0..d)
                .map(|_| {
                    let u1: f64 = 1.0 - rng.random::<f64>();
                    let u2: f64 = rng.random::<f64>();
                    ((-2.0 * u1.ln()).sqrt() * (std::f64::consts::TAU * u2).cos()).abs()
                })
                .collect();
            let norm = v.iter().map(|x| x * x).sum::<f64>().sqrt().max(1e-300);
            let radius = rng.random_range(5.0..10.0);
            v.iter().map(|x| x / norm * radius).collect()
        })
        .collect()
}

fn bench_exact(c: &mut Criterion) {
    let mut group = c.benchmark_group("hypervolume_exact");
    for (d, n) in [(2, 1000), (3, 1000)] {
        let front = sphere_front(n, d, 1);
        let r = vec![0.0; d];
        group.bench_with_input(BenchmarkId::new(format!("{d}d"), n), &front, |b, f| {
            b.iter(|| hypervolume(f, &r))
        });
    }
    group.finish();

    // Seconds per call: criterion's minimum of 10 samples, one call each.
    let mut group = c.benchmark_group("hypervolume_exact_9d");
    group.sample_size(10);
    for n in [500, 2000] {
        let front = sphere_front(n, 9, 1);
        let r = vec![0.0; 9];
        group.bench_with_input(BenchmarkId::new("wfg", n), &front, |b, f| {
            b.iter(|| hypervolume(f, &r))
        });
    }
    group.finish();
}

fn bench_monte_carlo(c: &mut Criterion) {
    let mut group = c.benchmark_group("hypervolume_monte_carlo_9d");
    group.sample_size(10);
    let front = sphere_front(2000, 9, 1);
    let r = vec![0.0; 9];
    for samples in [100_000, 1_000_000] {
        let options = HvOptions {
            strategy: HvStrategy::MonteCarlo,
            samples,
            ..HvOptions::default()
        };
        group.bench_with_input(BenchmarkId::new("2000pts", samples), &front, |b, f| {
            b.iter(|| hypervolume_with(f, &r, &options))
        });
    }
    group.finish();
}

criterion_group!(benches, bench_exact, bench_monte_carlo);
criterion_main!(benches);
