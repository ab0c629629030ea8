//! Sparsity (SP), lower is denser. Two different formulas go by this name;
//! both are offered and every report names the one it shows.
//!
//! * [`sparsity_morl`] — morl-baselines `sparsity` (from PGMORL, Xu et al.
//!   2020): for each objective sort the front's values, sum the squared gaps
//!   between neighbours, add over objectives, divide by `N − 1`:
//!   `SP = 1/(N−1) Σⱼ Σᵢ (s̃ⱼ(i+1) − s̃ⱼ(i))²`. 0 if `N < 2`. Squared, per
//!   objective: a mean squared gap.
//! * [`sparsity_paper`] — the paper's App. B Def. 2:
//!   `SP = 1/(K−1) Σₖ ‖u⁽ᵏ⁺¹⁾ − u⁽ᵏ⁾‖₂` over an *ordered* set: the mean
//!   Euclidean distance between consecutive points. The paper does not say
//!   how the points are ordered; we sort lexicographically ascending
//!   (objective 1, then 2, …), which in 2-d is the natural walk along a
//!   Pareto front. 0 if `K < 2`. Not squared: it has the units of the returns.

use std::cmp::Ordering;

use super::error::{MetricError, common_dim};
use super::pareto::cmp_finite;

/// morl-baselines' sparsity (see the module docs).
pub fn sparsity_morl<P: AsRef<[f64]>>(front: &[P]) -> Result<f64, MetricError> {
    let Some(dim) = common_dim("front point", front)? else {
        return Ok(0.0);
    };
    let n = front.len();
    if n < 2 {
        return Ok(0.0);
    }
    let mut column = Vec::with_capacity(n);
    let mut total = 0.0;
    for j in 0..dim {
        column.clear();
        column.extend(front.iter().map(|p| p.as_ref()[j]));
        column.sort_by(|a, b| cmp_finite(*a, *b));
        total += column
            .windows(2)
            .map(|w| (w[1] - w[0]).powi(2))
            .sum::<f64>();
    }
    Ok(total / (n - 1) as f64)
}

/// The paper's App. B sparsity, points ordered lexicographically ascending
/// (see the module docs).
pub fn sparsity_paper<P: AsRef<[f64]>>(front: &[P]) -> Result<f64, MetricError> {
    if common_dim("front point", front)?.is_none() || front.len() < 2 {
        return Ok(0.0);
    }
    let mut ordered: Vec<&[f64]> = front.iter().map(|p| p.as_ref()).collect();
    ordered.sort_by(|a, b| {
        a.iter()
            .zip(b.iter())
            .map(|(x, y)| cmp_finite(*x, *y))
            .find(|o| o.is_ne())
            .unwrap_or(Ordering::Equal)
    });
    let total: f64 = ordered
        .windows(2)
        .map(|w| {
            w[0].iter()
                .zip(w[1])
                .map(|(a, b)| (b - a) * (b - a))
                .sum::<f64>()
                .sqrt()
        })
        .sum();
    Ok(total / (front.len() - 1) as f64)
}
