//! "Equally spaced" weights by Riesz s-energy minimisation (Blank, Deb,
//! Dhebar, Bandaru, Seada, "Generating Well-Spaced Points on a Unit Simplex
//! for Evolutionary Many-Objective Optimization", IEEE TEC 25(1), 2021), the
//! method behind pymoo's `get_reference_directions("energy", d, n, seed)`.
//! Re-implemented from the description and pymoo's documented defaults:
//!
//! 1. **Initialisation** (pymoo's "reduction" sampling): 10 000 uniform
//!    points on the simplex (Kraemer's sorted-uniform gaps) plus the boundary
//!    points of the largest Das–Dennis lattice with at most `n` points;
//!    greedy farthest-point selection of `n` points starting from those
//!    boundary points; then k-means (≤ 1000 iterations, tolerance 1e-4 on
//!    the mean L1 move) over all samples with the boundary centroids held
//!    fixed.
//! 2. **Optimisation**: minimise `log(mean_{i<j} ‖xᵢ − xⱼ‖^{−s})` with
//!    `s = 2d`, by Adam (α = 0.005, β = 0.9/0.999, ε = 1e-8) on gradients
//!    projected onto the plane `Σ = 0` and divided by the largest row norm;
//!    after each step rows are projected back onto the simplex; ≤ 1000
//!    iterations, stop when the mean coordinate move is < 1e-5; if the energy
//!    has not improved for 30 steps, restart Adam at half the step from the
//!    best points. The best points seen are returned, sorted
//!    lexicographically.
//!
//! Differences from pymoo (so values are close in quality, not equal):
//! random streams (ChaCha8 vs NumPy's PCG64); the farthest-point selection
//! keeps its candidate list intact (pymoo's rebuilds it from positions); an
//! empty k-means cluster keeps its centroid (pymoo would produce NaN); the
//! best iterate stored is the one whose energy was measured (pymoo stores
//! the point set one step later). `d = 1` gives `[[1]]` and `n = 1` the
//! centroid, as pymoo does in effect.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

use super::{check_dim_count, das_dennis, das_dennis_count};
use crate::eval::MetricError;
use std::collections::HashMap;
use std::sync::{Mutex, OnceLock};

const SAMPLES: usize = 10_000;
const KMEANS_MAX_ITER: usize = 1000;
const KMEANS_TOL: f64 = 1e-4;
const ADAM_ALPHA: f64 = 0.005;
const MAX_ITER: usize = 1000;
const PRECISION: f64 = 1e-5;
const RESTART_AFTER: usize = 30;

type Points = Vec<Vec<f64>>;

/// Largest energy set: the optimisation costs O(count² · d) per iteration
/// (up to 1000 iterations), so larger sets would run for hours.
pub const MAX_ENERGY_WEIGHTS: usize = 10_000;

/// `count` well-spaced weights of dimension `dim` from `seed`.
pub fn energy_weights(dim: usize, count: usize, seed: u64) -> Result<Points, MetricError> {
    energy_weights_until(dim, count, seed, &|| false)
}

/// [`energy_weights`], giving up with [`MetricError::Stopped`] once
/// `stop()` is true (asked once per k-means and per optimisation iteration:
/// 3000 weights take minutes, 10 000 about half an hour).
pub fn energy_weights_until(
    dim: usize,
    count: usize,
    seed: u64,
    stop: &dyn Fn() -> bool,
) -> Result<Points, MetricError> {
    // The optimisation costs ~0.4 s for 100 weights in 9-d and the result is
    // a pure function of its arguments, so repeated evaluations (every
    // periodic evaluation of a training run) reuse it.
    type Cache = Mutex<HashMap<(usize, usize, u64), Points>>;
    static CACHE: OnceLock<Cache> = OnceLock::new();
    let cache = CACHE.get_or_init(|| Mutex::new(HashMap::new()));
    if let Some(hit) = cache
        .lock()
        .ok()
        .and_then(|c| c.get(&(dim, count, seed)).cloned())
    {
        return Ok(hit);
    }
    let points = compute_energy_weights(dim, count, seed, stop)?;
    if let Ok(mut c) = cache.lock() {
        if c.len() >= 64 {
            c.clear(); // a bound, not an LRU: sets are few and cheap to redo
        }
        c.insert((dim, count, seed), points.clone());
    }
    Ok(points)
}

fn compute_energy_weights(
    dim: usize,
    count: usize,
    seed: u64,
    stop: &dyn Fn() -> bool,
) -> Result<Points, MetricError> {
    check_dim_count(dim, count)?;
    if count > MAX_ENERGY_WEIGHTS {
        return Err(MetricError::InvalidArgument(format!(
            "{count} Riesz-energy weights requested; at most {MAX_ENERGY_WEIGHTS} \
             (the optimisation is quadratic in the count); use Dirichlet or \
             Das–Dennis weights for larger sets"
        )));
    }
    if dim == 1 {
        return Ok(vec![vec![1.0]]);
    }
    if count == 1 {
        return Ok(vec![vec![1.0 / dim as f64; dim]]);
    }
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let init = initial_points(dim, count, &mut rng, stop)?;
    let mut best = minimise_energy(init, 2.0 * dim as f64, stop)?;
    best.sort_by(|a, b| {
        a.iter()
            .zip(b)
            .map(|(x, y)| x.total_cmp(y))
            .find(|o| o.is_ne())
            .unwrap_or(std::cmp::Ordering::Equal)
    });
    Ok(best)
}

fn sq_dist(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| (x - y) * (x - y)).sum()
}

/// Uniform point on the simplex: gaps of sorted uniforms (Kraemer).
fn kraemer(rng: &mut ChaCha8Rng, dim: usize) -> Vec<f64> {
    let mut cuts: Vec<f64> = (0..dim - 1).map(|_| rng.random::<f64>()).collect();
    cuts.push(0.0);
    cuts.push(1.0);
    cuts.sort_by(f64::total_cmp);
    cuts.windows(2).map(|w| w[1] - w[0]).collect()
}

/// Largest `p` whose Das–Dennis lattice has at most `count` points.
fn partitions_for(dim: usize, count: usize) -> usize {
    let mut p = 1;
    while das_dennis_count(dim, p).is_some_and(|c| c <= count) {
        p += 1;
    }
    p - 1
}

fn initial_points(
    dim: usize,
    count: usize,
    rng: &mut ChaCha8Rng,
    stop: &dyn Fn() -> bool,
) -> Result<Points, MetricError> {
    let edges: Points = das_dennis(dim, partitions_for(dim, count))?
        .into_iter()
        .filter(|w| w.contains(&0.0))
        .collect();
    let n_fixed = edges.len();
    let mut all = edges;
    all.extend((0..SAMPLES).map(|_| kraemer(rng, dim)));

    // Greedy farthest-point selection, seeded with the fixed edge points.
    let mut selected: Vec<usize> = (0..n_fixed).collect();
    if selected.is_empty() {
        selected.push(rng.random_range(0..all.len()));
    }
    let mut nearest = vec![f64::INFINITY; all.len()];
    let mut taken = vec![false; all.len()];
    for &s in &selected {
        taken[s] = true;
        for (d, p) in nearest.iter_mut().zip(&all) {
            *d = d.min(sq_dist(p, &all[s]));
        }
    }
    while selected.len() < count {
        if stop() {
            return Err(MetricError::Stopped);
        }
        let next = (0..all.len())
            .filter(|&i| !taken[i])
            .max_by(|&a, &b| nearest[a].total_cmp(&nearest[b]).then(b.cmp(&a)));
        let Some(next) = next else { break };
        taken[next] = true;
        selected.push(next);
        for (d, p) in nearest.iter_mut().zip(&all) {
            *d = d.min(sq_dist(p, &all[next]));
        }
    }
    let mut centroids: Points = selected.iter().map(|&i| all[i].clone()).collect();
    kmeans(&all, &mut centroids, n_fixed, stop)?;
    Ok(centroids)
}

/// Lloyd's k-means with the first `n_fixed` centroids held in place.
fn kmeans(
    data: &[Vec<f64>],
    centroids: &mut [Vec<f64>],
    n_fixed: usize,
    stop: &dyn Fn() -> bool,
) -> Result<(), MetricError> {
    let (k, dim) = (centroids.len(), data[0].len());
    let mut sums = vec![vec![0.0; dim]; k];
    let mut counts = vec![0usize; k];
    for _ in 0..KMEANS_MAX_ITER {
        if stop() {
            return Err(MetricError::Stopped);
        }
        sums.iter_mut()
            .for_each(|s| s.iter_mut().for_each(|x| *x = 0.0));
        counts.iter_mut().for_each(|c| *c = 0);
        for p in data {
            let mut best = (f64::INFINITY, 0);
            for (j, c) in centroids.iter().enumerate() {
                let d = sq_dist(p, c);
                if d < best.0 {
                    best = (d, j);
                }
            }
            counts[best.1] += 1;
            sums[best.1].iter_mut().zip(p).for_each(|(s, x)| *s += x);
        }
        let mut moved = 0.0;
        for j in n_fixed..k {
            if counts[j] == 0 {
                continue;
            }
            let mean: Vec<f64> = sums[j].iter().map(|s| s / counts[j] as f64).collect();
            let mean = onto_simplex(mean);
            moved += mean
                .iter()
                .zip(&centroids[j])
                .map(|(a, b)| (a - b).abs())
                .sum::<f64>();
            centroids[j] = mean;
        }
        if moved / (k as f64) < KMEANS_TOL {
            break;
        }
    }
    Ok(())
}

/// pymoo's recursive simplex projection: zero the negative coordinates,
/// shift the positive ones onto `Σ = 1`, repeat; then renormalise.
fn onto_simplex(mut x: Vec<f64>) -> Vec<f64> {
    while x.iter().any(|&v| v < 0.0) {
        x.iter_mut().filter(|v| **v < 0.0).for_each(|v| *v = 0.0);
        let positive = x.iter().filter(|&&v| v > 0.0).count();
        if positive == 0 {
            break;
        }
        let shift = (x.iter().sum::<f64>() - 1.0) / positive as f64;
        x.iter_mut().filter(|v| **v > 0.0).for_each(|v| *v -= shift);
    }
    let sum: f64 = x.iter().sum();
    if sum > 0.0 {
        x.iter_mut().for_each(|v| *v /= sum);
    } else {
        let d = x.len() as f64;
        x.iter_mut().for_each(|v| *v = 1.0 / d);
    }
    x
}

/// `log(mean_{i<j} dᵢⱼ^{−s})` and its gradient (row per point).
fn energy_and_gradient(x: &[Vec<f64>], s: f64) -> (f64, Points) {
    let (n, dim) = (x.len(), x[0].len());
    // Smallest distance allowed, so d^{−(s+2)} stays finite (pymoo's choice).
    let eps = 10f64.powf(-320.0 / (s + 2.0));
    let mut energy = 0.0;
    let mut grad = vec![vec![0.0; dim]; n];
    for i in 0..n {
        for j in i + 1..n {
            let d = sq_dist(&x[i], &x[j]).sqrt().max(eps);
            energy += d.powf(-s);
            let factor = -s * d.powf(-(s + 2.0));
            for k in 0..dim {
                let g = factor * (x[i][k] - x[j][k]);
                grad[i][k] += g;
                grad[j][k] -= g;
            }
        }
    }
    let pairs = (n * (n - 1) / 2) as f64;
    grad.iter_mut().flatten().for_each(|g| *g /= energy);
    (energy.ln() - pairs.ln(), grad)
}

/// Adam moments for all coordinates.
struct Adam {
    alpha: f64,
    t: i32,
    m: Points,
    v: Points,
}

impl Adam {
    fn new(alpha: f64, n: usize, dim: usize) -> Self {
        Adam {
            alpha,
            t: 0,
            m: vec![vec![0.0; dim]; n],
            v: vec![vec![0.0; dim]; n],
        }
    }

    fn step(&mut self, x: &[Vec<f64>], g: &[Vec<f64>]) -> Points {
        const B1: f64 = 0.9;
        const B2: f64 = 0.999;
        const EPS: f64 = 1e-8;
        self.t += 1;
        let (c1, c2) = (1.0 - B1.powi(self.t), 1.0 - B2.powi(self.t));
        let mut out = x.to_vec();
        for i in 0..x.len() {
            for k in 0..x[i].len() {
                self.m[i][k] = B1 * self.m[i][k] + (1.0 - B1) * g[i][k];
                self.v[i][k] = B2 * self.v[i][k] + (1.0 - B2) * g[i][k] * g[i][k];
                out[i][k] -= self.alpha * (self.m[i][k] / c1) / ((self.v[i][k] / c2).sqrt() + EPS);
            }
        }
        out
    }
}

fn minimise_energy(mut x: Points, s: f64, stop: &dyn Fn() -> bool) -> Result<Points, MetricError> {
    let (n, dim) = (x.len(), x[0].len());
    let mut adam = Adam::new(ADAM_ALPHA, n, dim);
    let (mut best, mut best_energy) = (x.clone(), f64::INFINITY);
    let mut stale = 0;
    for _ in 0..MAX_ITER {
        if stop() {
            return Err(MetricError::Stopped);
        }
        let (energy, mut grad) = energy_and_gradient(&x, s);
        if !energy.is_finite() {
            break;
        }
        if energy < best_energy {
            (best, best_energy, stale) = (x.clone(), energy, 0);
        } else {
            stale += 1;
        }
        // Stay on Σ = 0 so steps keep Σ = 1; scale so the largest move is α.
        for g in grad.iter_mut() {
            let mean = g.iter().sum::<f64>() / dim as f64;
            g.iter_mut().for_each(|v| *v -= mean);
        }
        let max_norm = grad
            .iter()
            .map(|g| g.iter().map(|v| v * v).sum::<f64>().sqrt())
            .fold(0.0, f64::max)
            .max(1e-24);
        grad.iter_mut().flatten().for_each(|v| *v /= max_norm);
        let next: Points = adam.step(&x, &grad).into_iter().map(onto_simplex).collect();
        let moved = next
            .iter()
            .zip(&x)
            .map(|(a, b)| a.iter().zip(b).map(|(p, q)| (p - q).abs()).sum::<f64>() / dim as f64)
            .sum::<f64>()
            / n as f64;
        if moved < PRECISION {
            break;
        }
        if stale > RESTART_AFTER {
            adam = Adam::new(adam.alpha / 2.0, n, dim);
            x = best.clone();
            stale = 0;
        } else {
            x = next;
        }
    }
    Ok(best)
}
