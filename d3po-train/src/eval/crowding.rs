//! NSGA-II crowding distance (Deb et al. 2002), as pymoo's
//! `calc_crowding_distance`, and the cut of a front to a maximum size that
//! the authors' evaluation applies (≤ 1024 points).
//!
//! For each objective the points are sorted (stably); a point's distance is
//! the gap between its two neighbours divided by that objective's range
//! (objectives with zero range add 0), the two extremes get +∞; the result is
//! the sum over objectives divided by the number of objectives. With two
//! points or fewer every distance is +∞.

use super::error::{MetricError, common_dim};
use super::pareto::cmp_finite;

/// Crowding distance of every point (input order).
pub fn crowding_distances<P: AsRef<[f64]>>(front: &[P]) -> Result<Vec<f64>, MetricError> {
    let Some(dim) = common_dim("front point", front)? else {
        return Ok(Vec::new());
    };
    let n = front.len();
    if n <= 2 {
        return Ok(vec![f64::INFINITY; n]);
    }
    let mut distance = vec![0.0; n];
    let mut order: Vec<usize> = (0..n).collect();
    for j in 0..dim {
        let value = |i: usize| front[i].as_ref()[j];
        order.sort_by(|&a, &b| cmp_finite(value(a), value(b)));
        let range = value(order[n - 1]) - value(order[0]);
        distance[order[0]] = f64::INFINITY;
        distance[order[n - 1]] = f64::INFINITY;
        if range > 0.0 {
            for k in 1..n - 1 {
                distance[order[k]] += (value(order[k + 1]) - value(order[k - 1])) / range;
            }
        }
    }
    Ok(distance.into_iter().map(|d| d / dim as f64).collect())
}

/// Indices (ascending) of at most `max_points` points with the largest
/// crowding distance, computed once (pymoo's rank-and-crowding survival for
/// "cd" does not recompute after each removal either). Ties keep the lower
/// index (pymoo breaks them at random). All indices if the front is small
/// enough.
pub fn crowding_cut<P: AsRef<[f64]>>(
    front: &[P],
    max_points: usize,
) -> Result<Vec<usize>, MetricError> {
    let distance = crowding_distances(front)?;
    let mut order: Vec<usize> = (0..front.len()).collect();
    if front.len() > max_points {
        order.sort_by(|&a, &b| distance[b].total_cmp(&distance[a]).then(a.cmp(&b)));
        order.truncate(max_points);
        order.sort_unstable();
    }
    Ok(order)
}
