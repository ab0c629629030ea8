//! Every front metric at once, with enough context (weight set, method) for
//! the numbers to be reproduced. Used by `d3po-train metrics` and by
//! [`super::policy_eval`].

use serde::{Deserialize, Serialize};

use super::MetricError;
use super::hypervolume::{HvOptions, HvResult, hypervolume_reporting};
use super::sparsity::{sparsity_morl, sparsity_paper};
use super::utility::{cardinality, expected_utility};
use super::weights::PreferenceSet;
use crate::progress::{Progress, Silent};

/// Default weight set for EU: 100 Riesz-energy weights, seed 42 — what
/// morl-baselines' `equally_spaced_weights(d, 100)` asks pymoo for.
pub const DEFAULT_EU_WEIGHTS: PreferenceSet = PreferenceSet::Energy {
    count: 100,
    seed: 42,
};

/// Metrics of one front.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct FrontMetrics {
    /// Hypervolume and how it was computed.
    pub hv: HvResult,
    /// Reference point of the hypervolume.
    pub ref_point: Vec<f64>,
    /// Expected utility, morl-baselines form: mean over `eu_weights` of the
    /// best `w·v` on the front.
    pub eu: f64,
    /// The weight set of `eu`.
    pub eu_weights: PreferenceSet,
    /// Number of weights in that set.
    pub eu_weights_count: usize,
    /// Sparsity, morl-baselines form (sum of squared per-objective gaps / (N−1)).
    pub sparsity_morl_baselines: f64,
    /// Sparsity, the paper's App. B form (mean Euclidean gap between
    /// consecutive points in lexicographic order).
    pub sparsity_paper_app_b: f64,
    /// Number of points of the front.
    pub cardinality: usize,
}

/// Computes [`FrontMetrics`] of `front` (used as given: pass a Pareto-filtered
/// front, as morl-baselines does). Errors on an empty front (EU undefined),
/// mismatched lengths or non-finite values.
pub fn front_metrics<P: AsRef<[f64]>>(
    front: &[P],
    ref_point: &[f64],
    eu_weights: PreferenceSet,
    hv_options: &HvOptions,
) -> Result<FrontMetrics, MetricError> {
    front_metrics_reporting(front, ref_point, eu_weights, hv_options, &Silent)
}

/// [`front_metrics`], reporting the hypervolume's progress (see
/// [`super::hypervolume::hypervolume_reporting`]); the other metrics take
/// O(n log n) or O(n·|W|) and report nothing.
pub fn front_metrics_reporting<P: AsRef<[f64]>>(
    front: &[P],
    ref_point: &[f64],
    eu_weights: PreferenceSet,
    hv_options: &HvOptions,
    progress: &dyn Progress,
) -> Result<FrontMetrics, MetricError> {
    let hv = hypervolume_reporting(front, ref_point, hv_options, progress)?;
    let weights = eu_weights.generate(ref_point.len())?;
    Ok(FrontMetrics {
        hv,
        ref_point: ref_point.to_vec(),
        eu: expected_utility(front, &weights)?,
        eu_weights,
        eu_weights_count: weights.len(),
        sparsity_morl_baselines: sparsity_morl(front)?,
        sparsity_paper_app_b: sparsity_paper(front)?,
        cardinality: cardinality(front),
    })
}
