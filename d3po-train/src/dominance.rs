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
//! Method: sort indices lexicographically in descending order; a point can
//! only be weakly dominated by a point that sorts before it, so one pass that
//! compares each point with the points already kept suffices (dominance is
//! transitive, so discarded points never need to be compared against).
//! O(n log n + n·k·d) for k kept points; in 2-d the kept points form a
//! staircase and one comparison with the best second coordinate so far is
//! enough, O(n log n).

use std::cmp::Ordering;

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

/// Indices (ascending) of the points that survive the filter. Rows must be
/// finite and all of length `dim` (a NaN orders as a tie; a shorter row is
/// compared on its common prefix): check untrusted input first, as
/// [`crate::eval::pareto::non_dominated_indices`] does.
pub fn non_dominated<P: AsRef<[f64]>>(points: &[P], dim: usize) -> Vec<usize> {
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
            let y = row(i).get(1).copied().unwrap_or(f64::NEG_INFINITY);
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
    kept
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
}
