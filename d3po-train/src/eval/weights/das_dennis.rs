//! The Das–Dennis simplex lattice (Das & Dennis, "Normal-boundary
//! intersection", SIAM J. Optim. 8(3), 1998): every `w = k / p` with
//! non-negative integers `k` summing to `p`, `C(p + d − 1, d − 1)` points.

use super::check_dim_count;
use crate::eval::MetricError;

/// Lattices larger than this are refused (memory), rather than attempted.
const MAX_POINTS: usize = 10_000_000;

/// `C(p + d − 1, d − 1)`, or `None` on overflow.
pub fn das_dennis_count(dim: usize, partitions: usize) -> Option<usize> {
    if dim == 0 {
        return Some(0);
    }
    // C(n, k) with k = min(d − 1, p), multiplied in increasing order so every
    // intermediate value is itself a binomial coefficient (exact division).
    let n = partitions.checked_add(dim - 1)?;
    let k = (dim - 1).min(partitions);
    let mut c: usize = 1;
    for i in 0..k {
        c = c.checked_mul(n - i)? / (i + 1);
    }
    Some(c)
}

/// The lattice with `partitions` divisions per axis, in lexicographic order.
/// `partitions = 0` gives the centroid `(1/d, …)`, as pymoo does.
pub fn das_dennis(dim: usize, partitions: usize) -> Result<Vec<Vec<f64>>, MetricError> {
    check_dim_count(dim, 1)?;
    if partitions == 0 {
        return Ok(vec![vec![1.0 / dim as f64; dim]]);
    }
    let count = das_dennis_count(dim, partitions)
        .filter(|&c| c <= MAX_POINTS)
        .ok_or_else(|| {
            MetricError::InvalidArgument(format!(
                "Das–Dennis lattice with d = {dim}, p = {partitions} has more than {MAX_POINTS} points"
            ))
        })?;
    let mut out = Vec::with_capacity(count);
    let mut k = vec![0usize; dim];
    compositions(&mut k, 0, partitions, &mut |k| {
        out.push(k.iter().map(|&x| x as f64 / partitions as f64).collect());
    });
    Ok(out)
}

/// Calls `emit` for every `k` with `k[at..]` summing to `left`.
fn compositions(k: &mut [usize], at: usize, left: usize, emit: &mut dyn FnMut(&[usize])) {
    if at + 1 == k.len() {
        k[at] = left;
        emit(k);
        return;
    }
    for v in 0..=left {
        k[at] = v;
        compositions(k, at + 1, left - v, emit);
    }
}
