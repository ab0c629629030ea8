//! Pareto (non-dominated) filtering, maximisation.
//!
//! `a` *weakly dominates* `b` when `a ≥ b` in every objective; `a`
//! *dominates* `b` when it weakly dominates it and is strictly better in at
//! least one. The filter keeps every point that no other point dominates and,
//! of several identical points, only the first in input order — as
//! morl-baselines' `filter_pareto_dominated(remove_duplicates=True)` does
//! (`np.unique` keeps the first occurrence). Results come back in input order.
//!
//! Method: sort indices lexicographically in descending order; a point can
//! only be weakly dominated by a point that sorts before it, so one pass that
//! compares each point with the points already kept suffices (dominance is
//! transitive, so discarded points never need to be compared against).
//! O(n log n + n·k·d) for k kept points; in 2-d the kept points form a
//! staircase and one comparison with the best second coordinate so far is
//! enough, O(n log n).

use std::cmp::Ordering;

use super::error::{MetricError, common_dim};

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
pub(crate) fn cmp_finite(a: f64, b: f64) -> Ordering {
    a.partial_cmp(&b).unwrap_or(Ordering::Equal)
}

/// Indices (ascending) of the points that survive the Pareto filter.
///
/// Errors on rows of unequal length or non-finite values. An empty input
/// gives an empty output.
pub fn non_dominated_indices<P: AsRef<[f64]>>(points: &[P]) -> Result<Vec<usize>, MetricError> {
    let Some(dim) = common_dim("point", points)? else {
        return Ok(Vec::new());
    };
    let row = |i: usize| points[i].as_ref();
    let mut order: Vec<usize> = (0..points.len()).collect();
    // Descending lexicographic; ties (duplicates) keep input order, so the
    // first copy is the one kept.
    order.sort_by(|&i, &j| {
        let (a, b) = (row(i), row(j));
        a.iter()
            .zip(b)
            .map(|(x, y)| cmp_finite(*y, *x))
            .find(|o| o.is_ne())
            .unwrap_or(Ordering::Equal)
            .then(i.cmp(&j))
    });

    let mut kept: Vec<usize> = Vec::new();
    if dim == 1 {
        kept.extend(order.first());
    } else if dim == 2 {
        // Sorted by x descending (then y descending): a point survives iff its
        // y beats every y seen so far.
        let mut best_y = f64::NEG_INFINITY;
        for &i in &order {
            let y = row(i)[1];
            if y > best_y {
                best_y = y;
                kept.push(i);
            }
        }
    } else {
        for &i in &order {
            let p = row(i);
            if !kept.iter().any(|&k| weakly_dominates(row(k), p)) {
                kept.push(i);
            }
        }
    }
    kept.sort_unstable();
    Ok(kept)
}

/// The Pareto front of `points` (copies of the surviving rows, input order).
pub fn pareto_front<P: AsRef<[f64]>>(points: &[P]) -> Result<Vec<Vec<f64>>, MetricError> {
    Ok(non_dominated_indices(points)?
        .into_iter()
        .map(|i| points[i].as_ref().to_vec())
        .collect())
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Quadratic reference: keep i unless some j dominates it or an earlier
    /// j equals it.
    fn brute(points: &[Vec<f64>]) -> Vec<usize> {
        (0..points.len())
            .filter(|&i| {
                !(0..points.len())
                    .any(|j| dominates(&points[j], &points[i]) || (j < i && points[j] == points[i]))
            })
            .collect()
    }

    #[test]
    fn matches_quadratic_reference_with_ties_and_duplicates() {
        // Small integer grid so ties and duplicates are frequent.
        let mut state = 12345u64;
        let mut next = || {
            state = state
                .wrapping_mul(6364136223846793005)
                .wrapping_add(1442695040888963407);
            ((state >> 33) % 4) as f64
        };
        for dim in 1..=5 {
            for n in 0..30 {
                let pts: Vec<Vec<f64>> =
                    (0..n).map(|_| (0..dim).map(|_| next()).collect()).collect();
                assert_eq!(
                    non_dominated_indices(&pts).unwrap(),
                    brute(&pts),
                    "dim {dim} n {n}"
                );
            }
        }
    }

    #[test]
    fn negative_zero_counts_as_duplicate() {
        let pts = vec![vec![0.0, 1.0], vec![-0.0, 1.0]];
        assert_eq!(non_dominated_indices(&pts).unwrap(), vec![0]);
    }

    #[test]
    fn rejects_ragged_and_nan() {
        let ragged = vec![vec![1.0, 2.0], vec![1.0]];
        assert!(matches!(
            non_dominated_indices(&ragged),
            Err(MetricError::DimensionMismatch { index: 1, .. })
        ));
        let nan = vec![vec![1.0, f64::NAN]];
        assert!(matches!(
            non_dominated_indices(&nan),
            Err(MetricError::NonFinite {
                index: 0,
                coordinate: 1,
                ..
            })
        ));
    }
}
