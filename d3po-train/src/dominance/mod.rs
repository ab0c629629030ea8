//! Pareto dominance under maximisation, and the non-dominated filter.
//!
//! `a` *weakly dominates* `b` when `a ≥ b` in every objective; `a`
//! *dominates* `b` when it weakly dominates it and is strictly better in at
//! least one. The filter keeps every point that no other point dominates and,
//! of several identical points, only the first in input order — as
//! morl-baselines' `filter_pareto_dominated(remove_duplicates=True)` does
//! (`np.unique` keeps the first occurrence). Results come back in input order.
//!
//! This is the one implementation, below both of its users: the
//! environments' known fronts ([`crate::env`]) and the metrics
//! ([`crate::eval::pareto`], which checks rows for length and finiteness
//! first). Here rows are taken as checked.
//!
//! Method: sort indices lexicographically in descending order (ties, i.e.
//! duplicates, in input order). A point can only be weakly dominated by a
//! point that sorts before it, and dominance is transitive, so a point
//! survives iff no point *before it in that order* weakly dominates it.
//! Answering that question fast is the whole job:
//! * d = 1: the first point; d = 2: sweep with the best second coordinate
//!   so far (the kept points form a staircase), O(n log n);
//! * d = 3: sweep with the 2-d staircase of the kept points' (y, z) in an
//!   ordered map ([`staircase`]), O(n log n);
//! * d ≥ 4: a k-d tree over all points with each point's position in the
//!   order as its rank ([`index::DominanceIndex`]): one query per point,
//!   "some point of lower rank weakly dominates it?". O(n log n) to build;
//!   a query touches a neighbourhood of the front instead of every kept
//!   point (a 10⁶-point 4-d front that is entirely non-dominated, the worst
//!   case of the old scan, takes seconds instead of hours).

pub mod index;
mod staircase;

use std::cmp::Ordering;

use crate::progress::{Progress, Silent, Ticker};
use index::DominanceIndex;
use staircase::Staircase;

/// `a ≥ b` in every coordinate (equal vectors weakly dominate each other).
pub fn weakly_dominates(a: &[f64], b: &[f64]) -> bool {
    a.len() == b.len() && a.iter().zip(b).all(|(x, y)| x >= y)
}

/// `a ≥ b` everywhere and `a > b` somewhere (Pareto dominance, maximisation).
pub fn dominates(a: &[f64], b: &[f64]) -> bool {
    weakly_dominates(a, b) && a.iter().zip(b).any(|(x, y)| x > y)
}

/// Total order on finite floats; `-0.0 == 0.0` (unlike `total_cmp`), so the
/// two zeros count as duplicates, as they do for NumPy.
pub fn cmp_finite(a: f64, b: f64) -> Ordering {
    a.partial_cmp(&b).unwrap_or(Ordering::Equal)
}

/// Name of the filter's stage in [`Progress`] reports (units: points).
pub const FILTER_STAGE: &str = "Pareto filter";

/// Indices (ascending) of the points that survive the filter. Rows must be
/// finite and all of length `dim` (a NaN orders as a tie; a missing
/// coordinate counts as −∞): check untrusted input first, as
/// [`crate::eval::pareto::non_dominated_indices`] does.
pub fn non_dominated<P: AsRef<[f64]>>(points: &[P], dim: usize) -> Vec<usize> {
    non_dominated_reporting(points, dim, &Silent)
}

/// [`non_dominated`], reporting its progress (stage [`FILTER_STAGE`]).
pub fn non_dominated_reporting<P: AsRef<[f64]>>(
    points: &[P],
    dim: usize,
    progress: &dyn Progress,
) -> Vec<usize> {
    let coord = |i: usize, k: usize| {
        points[i]
            .as_ref()
            .get(k)
            .copied()
            .unwrap_or(f64::NEG_INFINITY)
    };
    let mut order: Vec<usize> = (0..points.len()).collect();
    // Descending lexicographic; ties (duplicates) keep input order, so the
    // first copy is the one kept.
    order.sort_by(|&i, &j| {
        (0..dim)
            .map(|k| cmp_finite(coord(j, k), coord(i, k)))
            .find(|o| o.is_ne())
            .unwrap_or(Ordering::Equal)
            .then(i.cmp(&j))
    });

    let ticker = Ticker::start(progress, FILTER_STAGE, points.len() as u64);
    let mut kept: Vec<usize> = Vec::new();
    if dim <= 1 {
        kept.extend(order.first());
    } else if dim == 2 {
        // Sorted by x descending (then y descending): a point survives iff its
        // y beats every y seen so far.
        let mut best_y = f64::NEG_INFINITY;
        for &i in &order {
            let y = coord(i, 1);
            if y > best_y {
                best_y = y;
                kept.push(i);
            }
        }
    } else if dim == 3 {
        // Sorted by x descending: every earlier point has x' ≥ x, so only
        // (y, z) remains to compare, against the staircase of the kept ones.
        let mut stair = Staircase::default();
        for &i in &order {
            let (y, z) = (coord(i, 1), coord(i, 2));
            if !stair.covers(y, z) {
                stair.insert(y, z);
                kept.push(i);
            }
            ticker.add(1);
        }
    } else {
        let mut rank = vec![0; points.len()];
        for (r, &i) in order.iter().enumerate() {
            rank[i] = r;
        }
        let flat: Vec<f64> = (0..points.len())
            .flat_map(|i| (0..dim).map(move |k| coord(i, k)))
            .collect();
        kept = indexed_filter(&flat, dim, &rank, &ticker).0;
    }
    ticker.finish();
    kept.sort_unstable();
    kept
}

/// The d ≥ 4 filter: indices (ascending) of the rows of `flat` that no row
/// of lower rank weakly dominates, and the vector comparisons it took.
fn indexed_filter(flat: &[f64], dim: usize, rank: &[usize], ticker: &Ticker) -> (Vec<usize>, u64) {
    let index = DominanceIndex::new(flat, dim, rank);
    let mut comparisons = 0;
    let mut kept = Vec::new();
    for (i, p) in flat.chunks_exact(dim).enumerate() {
        if !index.weakly_dominated_before(p, rank[i], &mut comparisons) {
            kept.push(i);
        }
        ticker.add(1);
    }
    (kept, comparisons)
}

/// The surviving points themselves, in input order (for fixed-size rows).
pub fn non_dominated_points<const D: usize>(points: &[[f64; D]]) -> Vec<[f64; D]> {
    non_dominated(points, D)
        .into_iter()
        .map(|i| points[i])
        .collect()
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn drops_dominated_and_duplicate_points_keeping_input_order() {
        let pts = [[1.0, 0.0], [0.0, 1.0], [0.5, 0.5], [0.4, 0.4], [1.0, 0.0]];
        assert_eq!(
            non_dominated_points(&pts),
            vec![[1.0, 0.0], [0.0, 1.0], [0.5, 0.5]]
        );
        let pts3 = [
            [0.0, 0.0, 1.0],
            [1.0, 1.0, 1.0],
            [1.0, 1.0, 0.0],
            [1.0, 1.0, 1.0],
        ];
        assert_eq!(non_dominated_points(&pts3), vec![[1.0, 1.0, 1.0]]);
    }

    /// The definition, O(n²): keep i unless some j dominates it or an
    /// earlier j equals it.
    fn brute(points: &[Vec<f64>]) -> Vec<usize> {
        (0..points.len())
            .filter(|&i| {
                !(0..points.len())
                    .any(|j| dominates(&points[j], &points[i]) || (j < i && points[j] == points[i]))
            })
            .collect()
    }

    #[test]
    fn matches_the_definition_on_random_fronts_with_ties_and_duplicates() {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        for dim in 1..=9 {
            for n in [0, 1, 2, 40, 300, 1500] {
                // Two kinds of input: an integer grid (ties and duplicates
                // everywhere, a few signed zeros) and points near a simplex
                // (mostly non-dominated: the kept set is large, the case the
                // filter must not scan quadratically), rounded so that ties
                // and exact duplicates still occur.
                let grid: Vec<Vec<f64>> = (0..n)
                    .map(|_| {
                        (0..dim)
                            .map(|_| match rng.random_range(0..5) {
                                0 => -0.0,
                                v => f64::from(v),
                            })
                            .collect()
                    })
                    .collect();
                let simplex: Vec<Vec<f64>> = (0..n)
                    .map(|_| {
                        let e: Vec<f64> = (0..dim).map(|_| -rng.random::<f64>().ln()).collect();
                        let s: f64 = e.iter().sum();
                        e.iter().map(|x| (x / s * 64.0).round() / 64.0).collect()
                    })
                    .collect();
                for (kind, pts) in [("grid", &grid), ("simplex", &simplex)] {
                    assert_eq!(
                        non_dominated(pts, dim),
                        brute(pts),
                        "{kind} dim {dim} n {n}"
                    );
                }
            }
        }
    }

    /// Comparisons per point of the d ≥ 4 filter on an all-non-dominated
    /// front of `n` points (a scan of the kept points would need n/2).
    fn filter_cost_per_point(n: usize, dim: usize) -> f64 {
        let mut rng = ChaCha8Rng::seed_from_u64(n as u64);
        let flat: Vec<f64> = (0..n)
            .flat_map(|_| {
                let e: Vec<f64> = (0..dim)
                    .map(|_| -(1.0 - rng.random::<f64>()).ln())
                    .collect();
                let s: f64 = e.iter().sum();
                e.into_iter().map(move |x| x / s)
            })
            .collect();
        // Any distinct ranks will do: on a non-dominated set every query
        // must prove that nothing dominates the point.
        let rank: Vec<usize> = (0..n).collect();
        let ticker = Ticker::start(&Silent, FILTER_STAGE, n as u64);
        let (kept, comparisons) = indexed_filter(&flat, dim, &rank, &ticker);
        assert_eq!(kept.len(), n, "a simplex front is non-dominated");
        comparisons as f64 / n as f64
    }

    #[test]
    fn the_filter_does_not_scan_the_front() {
        for dim in [4, 9] {
            let small = filter_cost_per_point(2_000, dim);
            let large = filter_cost_per_point(32_000, dim);
            eprintln!("dim {dim}: {small:.0} → {large:.0} comparisons per point");
            // 16× the points: a scan costs 16× per point; the index far less.
            assert!(large < 6.0 * small, "dim {dim}: {small} → {large}");
            assert!(large < 32_000.0 / 8.0, "dim {dim}: {large} per point");
        }
    }

    #[test]
    fn reports_progress_to_the_end() {
        struct Record(std::sync::Mutex<Vec<(u64, u64)>>);
        impl Progress for Record {
            fn report(&self, stage: &str, done: u64, total: u64) {
                assert_eq!(stage, FILTER_STAGE);
                self.0.lock().unwrap().push((done, total));
            }
        }
        for dim in [3, 5] {
            let pts: Vec<Vec<f64>> = (0..1000)
                .map(|i| (0..dim).map(|k| ((i * (k + 7)) % 101) as f64).collect())
                .collect();
            let record = Record(Default::default());
            let kept = non_dominated_reporting(&pts, dim, &record);
            assert_eq!(kept, brute(&pts));
            let seen = record.0.into_inner().unwrap();
            assert_eq!(seen.first(), Some(&(0, 1000)));
            assert_eq!(seen.last(), Some(&(1000, 1000)));
            assert!(seen.windows(2).all(|w| w[0].0 < w[1].0), "{seen:?}");
            assert!(
                seen.len() > 50,
                "about one report per percent: {}",
                seen.len()
            );
        }
    }
}
