//! Pareto (non-dominated) filtering of fronts, maximisation: the filter of
//! [`crate::dominance`] (definitions, tie rule, method) behind the metrics'
//! row checks — every row the same length, every value finite.

use super::error::{MetricError, common_dim};
use crate::dominance;
use crate::progress::{Progress, Silent};

pub(crate) use crate::dominance::cmp_finite;
pub use crate::dominance::{dominates, weakly_dominates};

/// Indices (ascending) of the points that survive the Pareto filter.
///
/// Errors on rows of unequal length or non-finite values. An empty input
/// gives an empty output.
pub fn non_dominated_indices<P: AsRef<[f64]>>(points: &[P]) -> Result<Vec<usize>, MetricError> {
    non_dominated_indices_reporting(points, &Silent)
}

/// [`non_dominated_indices`], reporting progress
/// ([`dominance::FILTER_STAGE`]).
pub fn non_dominated_indices_reporting<P: AsRef<[f64]>>(
    points: &[P],
    progress: &dyn Progress,
) -> Result<Vec<usize>, MetricError> {
    let Some(dim) = common_dim("point", points)? else {
        return Ok(Vec::new());
    };
    Ok(dominance::non_dominated_reporting(points, dim, progress))
}

/// The Pareto front of `points` (copies of the surviving rows, input order).
pub fn pareto_front<P: AsRef<[f64]>>(points: &[P]) -> Result<Vec<Vec<f64>>, MetricError> {
    pareto_front_reporting(points, &Silent)
}

/// [`pareto_front`], reporting progress ([`dominance::FILTER_STAGE`]).
pub fn pareto_front_reporting<P: AsRef<[f64]>>(
    points: &[P],
    progress: &dyn Progress,
) -> Result<Vec<Vec<f64>>, MetricError> {
    Ok(non_dominated_indices_reporting(points, progress)?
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
