//! Utility-based metrics (Zintgraf et al., "Quality Assessment of MORL
//! Algorithms: A Utility-Based Approach", 2015, as in morl-baselines'
//! `performance_indicators.py`), IGD (pymoo/moocore's definition) and
//! cardinality. Linear utility `u(w, v) = w·v`.

use super::error::{MetricError, check_vectors, common_dim};

fn dot(a: &[f64], b: &[f64]) -> f64 {
    a.iter().zip(b).map(|(x, y)| x * y).sum()
}

/// Checks a non-empty list of vectors of one dimension and returns it.
fn nonempty_dim<P: AsRef<[f64]>>(what: &'static str, v: &[P]) -> Result<usize, MetricError> {
    common_dim(what, v)?.ok_or(MetricError::Empty { what })
}

/// `max_{v ∈ front} w·v` for each weight.
fn best_utilities<P: AsRef<[f64]>, W: AsRef<[f64]>>(front: &[P], weights: &[W]) -> Vec<f64> {
    weights
        .iter()
        .map(|w| {
            front
                .iter()
                .map(|v| dot(w.as_ref(), v.as_ref()))
                .fold(f64::NEG_INFINITY, f64::max)
        })
        .collect()
}

fn check_front_and_weights<P: AsRef<[f64]>, W: AsRef<[f64]>>(
    front: &[P],
    weights: &[W],
) -> Result<(), MetricError> {
    let dim = nonempty_dim("front", front)?;
    if weights.is_empty() {
        return Err(MetricError::Empty { what: "weight set" });
    }
    check_vectors("weight", weights, dim)
}

/// Expected utility: `EU = (1/|W|) Σ_{w ∈ W} max_{v ∈ front} w·v`
/// (morl-baselines `expected_utility`). Errors on an empty front or weight
/// set (the max is undefined), on mismatched lengths and non-finite values.
pub fn expected_utility<P: AsRef<[f64]>, W: AsRef<[f64]>>(
    front: &[P],
    weights: &[W],
) -> Result<f64, MetricError> {
    check_front_and_weights(front, weights)?;
    let best = best_utilities(front, weights);
    Ok(best.iter().sum::<f64>() / best.len() as f64)
}

/// Maximum utility loss: `MUL = max_{w ∈ W} (max_{v ∈ R} w·v − max_{v ∈ front} w·v)`
/// against a reference front `R` (morl-baselines `maximum_utility_loss`).
/// Negative when the front beats the reference for every weight.
pub fn maximum_utility_loss<P: AsRef<[f64]>, R: AsRef<[f64]>, W: AsRef<[f64]>>(
    front: &[P],
    reference_front: &[R],
    weights: &[W],
) -> Result<f64, MetricError> {
    check_front_and_weights(front, weights)?;
    let dim = nonempty_dim("reference front", reference_front)?;
    check_vectors("front point", front, dim)?;
    let ours = best_utilities(front, weights);
    let theirs = best_utilities(reference_front, weights);
    Ok(theirs
        .iter()
        .zip(&ours)
        .map(|(r, o)| r - o)
        .fold(f64::NEG_INFINITY, f64::max))
}

/// Inverted generational distance: the mean, over the points of the known
/// front, of the Euclidean distance to the nearest point of the estimate,
/// `IGD = (1/|K|) Σ_{k ∈ K} min_{a ∈ A} ‖k − a‖₂` (pymoo `IGD(pf)(A)`, which
/// morl-baselines calls as `igd(known_front, current_estimate)`; no
/// normalisation). Lower is better; 0 iff every known point was found.
pub fn igd<K: AsRef<[f64]>, A: AsRef<[f64]>>(
    known_front: &[K],
    estimate: &[A],
) -> Result<f64, MetricError> {
    let dim = nonempty_dim("known front", known_front)?;
    if estimate.is_empty() {
        return Err(MetricError::Empty {
            what: "estimated front",
        });
    }
    check_vectors("estimated front point", estimate, dim)?;
    let total: f64 = known_front
        .iter()
        .map(|k| {
            estimate
                .iter()
                .map(|a| {
                    k.as_ref()
                        .iter()
                        .zip(a.as_ref())
                        .map(|(x, y)| (x - y) * (x - y))
                        .sum::<f64>()
                        .sqrt()
                })
                .fold(f64::INFINITY, f64::min)
        })
        .sum();
    Ok(total / known_front.len() as f64)
}

/// Cardinality: the number of points of the front (morl-baselines counts
/// whatever it is given; pass a Pareto-filtered front).
pub fn cardinality<P>(front: &[P]) -> usize {
    front.len()
}

/// The paper's EU (App. B, Def. 3): `E_ω[ωᵀ G^{π_ω}]`, the mean utility of
/// the policy's *own* return under the preference it was conditioned on,
/// estimated over the evaluation preferences: `(1/N) Σᵢ ωᵢ·Gᵢ`. Unlike
/// [`expected_utility`] it does not take the best point of the front.
pub fn conditioned_utility<W: AsRef<[f64]>, G: AsRef<[f64]>>(
    preferences: &[W],
    returns: &[G],
) -> Result<f64, MetricError> {
    let dim = nonempty_dim("preferences", preferences)?;
    if returns.len() != preferences.len() {
        return Err(MetricError::InvalidArgument(format!(
            "{} preferences but {} returns",
            preferences.len(),
            returns.len()
        )));
    }
    check_vectors("return", returns, dim)?;
    let total: f64 = preferences
        .iter()
        .zip(returns)
        .map(|(w, g)| dot(w.as_ref(), g.as_ref()))
        .sum();
    Ok(total / preferences.len() as f64)
}
