//! The hypervolume indicator (maximisation).
//!
//! `HV(S; r) = λ(⋃_{u ∈ S} [r, u])`, the Lebesgue measure of the region
//! between the reference point `r` and the points (paper, App. B, Def. 1;
//! morl-baselines computes it with pymoo → moocore on negated values).
//!
//! Semantics, chosen to match moocore's `hypervolume`:
//! * a point that does not **strictly** dominate `r` (some `uᵢ ≤ rᵢ`)
//!   contributes nothing — its box is empty or flat — and is dropped;
//! * dominated and duplicate points contribute nothing extra;
//! * the empty front (or one with no point beyond `r`) has HV = 0, the
//!   measure of an empty union;
//! * a reference point whose length differs from the points' is an error
//!   (morl-baselines bug #66 raised an obscure `IndexError` there), and so is
//!   any NaN or infinite coordinate.
//!
//! Exact algorithms, after O(n log n) preprocessing (shift by `r`, drop
//! points not beyond it, sort in place):
//! * d = 1: the largest coordinate;
//! * d = 2: sweep, O(n log n) ([`sweep2d`]);
//! * d = 3: dimension sweep over a rank-indexed staircase, O(n log n)
//!   ([`sweep3d`], [`staircase`]);
//! * d = 4: sweep along the fourth objective with each point's 3-d
//!   contribution, after HV4D+, O(n²) ([`sweep4d`]); it skips dominated
//!   points itself, so no Pareto filter runs first;
//! * d ≥ 5: WFG (While, Bradstreet, Barone 2012) on the non-dominated set,
//!   with the 4-d sweep as its base case ([`wfg`]).
//!
//! The low dimensions are where most calls are (2–4 objectives), on fronts
//! of tens to hundreds of points, so the preparation is part of the speed:
//! the input is read once into one flat buffer, sorted there as fixed-size
//! rows, and handed to the kernel without further copies.
//!
//! For fronts too large for exact computation, [`hypervolume_with`] can
//! fall back to (or be told to use) a seeded Monte-Carlo estimate with a 95%
//! interval; [`HvResult::method`] always says which one produced the value.
//! Each sample's "is it dominated?" goes through a k-d tree of the front
//! ([`crate::dominance::index`]), so the estimate's cost grows far slower
//! than the front. `Auto` skips WFG outright when its work is certain to
//! exceed the budget (n(n−1)/2 units at least for d ≥ 5, see
//! [`HvStrategy::Auto`]).
//! [`hypervolume_reporting`] reports the progress of the long stages.

mod budget;
mod monte_carlo;
mod rows;
mod staircase;
mod sweep2d;
mod sweep3d;
mod sweep4d;
mod wfg;

use serde::{Deserialize, Serialize};

use super::error::{MetricError, check_vectors};
use crate::dominance;
use crate::progress::{Progress, Silent};

pub use monte_carlo::MONTE_CARLO_STAGE;
pub use wfg::WFG_STAGE;

/// Which exact algorithm computed a value.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "kebab-case")]
pub enum ExactAlgorithm {
    /// No point beyond the reference, one point, or one objective.
    Trivial,
    /// 2-d sweep.
    Sweep2d,
    /// 3-d dimension sweep.
    Sweep3d,
    /// 4-d sweep of 3-d contributions.
    Sweep4d,
    /// WFG with a 4-d sweep base case.
    Wfg,
}

/// How a hypervolume value was obtained.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum HvMethod {
    /// Exact value (up to floating-point rounding).
    Exact {
        /// The algorithm used.
        algorithm: ExactAlgorithm,
    },
    /// Monte-Carlo estimate: uniform samples in the bounding box of the
    /// front and the reference point.
    MonteCarlo {
        /// Number of samples drawn.
        samples: u64,
        /// Seed of the ChaCha8 sample stream.
        seed: u64,
        /// 95% confidence interval (Wilson score interval of the hit rate).
        ci95: [f64; 2],
        /// Why the estimate was used (asked for, or the exact work budget ran out).
        reason: String,
    },
}

/// A hypervolume value with the method that produced it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct HvResult {
    /// The hypervolume (or its estimate).
    pub value: f64,
    /// Exact or Monte-Carlo, with details.
    pub method: HvMethod,
    /// Points that entered the computation: beyond the reference point and,
    /// for d ≥ 4, non-dominated (one copy of duplicates).
    pub points_used: usize,
}

impl HvResult {
    /// Whether the value is exact.
    pub fn is_exact(&self) -> bool {
        matches!(self.method, HvMethod::Exact { .. })
    }
}

/// Exact, Monte-Carlo, or exact within a work budget with a Monte-Carlo
/// fallback.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum HvStrategy {
    /// Always exact, however long it takes.
    Exact,
    /// Always the Monte-Carlo estimate.
    MonteCarlo,
    /// Exact unless the work counter exceeds `work_budget`, then the
    /// estimate. The counter depends only on the input, so the choice is
    /// deterministic (not a wall-clock timeout). With n non-dominated points
    /// beyond the reference (d ≥ 5) WFG's counter reaches at least
    /// n(n−1)/2, so when that exceeds the budget the estimate is used at
    /// once, without spending the budget first (same result, sooner). d ≤ 3
    /// is always exact (O(n log n)); d = 4 (O(n²)) counts the 4-d sweep's
    /// scans of its live set, which has no such floor.
    Auto {
        /// Work units (rows limited + dominance comparisons) allowed.
        work_budget: u64,
    },
}

/// Default work budget of [`HvStrategy::Auto`]: about a minute of one core
/// on the benchmark machine, which does ≈ 3·10⁷ units/s (a 9-d front of
/// 2000 random sphere points, 1419 non-dominated, costs 4.9·10⁸ units, ≈ 15 s,
/// and stays exact; see docs/METRICS.md).
pub const DEFAULT_WORK_BUDGET: u64 = 2_000_000_000;

/// Default Monte-Carlo sample count (about ±0.1–0.3% relative 95% interval on
/// typical fronts).
pub const DEFAULT_SAMPLES: u64 = 1_000_000;

/// Options of [`hypervolume_with`].
#[derive(Clone, Debug, PartialEq)]
pub struct HvOptions {
    /// Exact, Monte-Carlo or auto.
    pub strategy: HvStrategy,
    /// Monte-Carlo samples.
    pub samples: u64,
    /// Monte-Carlo seed.
    pub seed: u64,
    /// Threads for WFG's outer loop (1 = current thread only). The value
    /// does not depend on it.
    pub threads: usize,
    /// The caller promises the points are mutually non-dominated and
    /// distinct (the output of [`crate::eval::pareto::pareto_front`]), so the
    /// d ≥ 4 filter WFG needs is not run a second time. A wrong promise
    /// gives a wrong exact value; leave it `false` unless the points come
    /// straight from that filter.
    pub non_dominated: bool,
}

impl Default for HvOptions {
    fn default() -> Self {
        HvOptions {
            strategy: HvStrategy::Auto {
                work_budget: DEFAULT_WORK_BUDGET,
            },
            samples: DEFAULT_SAMPLES,
            seed: 0,
            threads: 1,
            non_dominated: false,
        }
    }
}

/// Points shifted so the reference is the origin, with the points not
/// strictly beyond it removed, sorted by `rows::cmp_desc_last_first` (and,
/// when `filtered`, non-dominated without duplicates).
struct Prepared {
    d: usize,
    n: usize,
    rows: Vec<f64>,
    filtered: bool,
}

fn prepare<P: AsRef<[f64]>>(
    points: &[P],
    reference: &[f64],
    progress: &dyn Progress,
) -> Result<Prepared, MetricError> {
    prepare_with(points, reference, false, progress)
}

/// [`prepare`]; for d ≥ 5 it runs the Pareto filter WFG needs unless the
/// points are known to be non-dominated (those beyond the reference are then
/// non-dominated too). d ≤ 4 is never filtered: the kernels ignore dominated
/// points at less cost than the filter.
fn prepare_with<P: AsRef<[f64]>>(
    points: &[P],
    reference: &[f64],
    non_dominated: bool,
    progress: &dyn Progress,
) -> Result<Prepared, MetricError> {
    check_vectors("reference point", &[reference], reference.len())?;
    let d = reference.len();
    check_vectors("front point", points, d)?;
    let mut rows = Vec::with_capacity(points.len() * d);
    for p in points {
        let p = p.as_ref();
        if p.iter().zip(reference).all(|(x, r)| x > r) {
            rows.extend(p.iter().zip(reference).map(|(x, r)| x - r));
        }
    }
    let mut prep = Prepared {
        d,
        n: rows.len() / d,
        rows,
        filtered: non_dominated,
    };
    match d {
        1 => {}
        2 => rows::sort_fixed::<2>(&mut prep.rows),
        3 => rows::sort_fixed::<3>(&mut prep.rows),
        4 => rows::sort_fixed::<4>(&mut prep.rows),
        _ if non_dominated => rows::sort_in_place(&mut prep.rows, d),
        _ => filter(&mut prep, progress),
    }
    Ok(prep)
}

/// Fronts up to this size are filtered by sort-and-scan, larger ones by the
/// indexed filter (the crossing point measured at d = 5, docs/BENCHMARKS.md).
const SMALL_FRONT: usize = 256;

/// Keeps the non-dominated rows of `prep` (one copy of duplicates), sorted.
fn filter(prep: &mut Prepared, progress: &dyn Progress) {
    let d = prep.d;
    if prep.n <= SMALL_FRONT {
        // Sort and scan: quadratic, but on a small front cheaper than
        // building the index.
        let (mut idx, mut kept, mut work) = (Vec::new(), Vec::new(), 0);
        prep.n = rows::sort_nondominated(&prep.rows, prep.n, d, &mut idx, &mut kept, &mut work);
        prep.rows = kept;
        prep.filtered = true;
        return;
    }
    // The sort-and-scan would be quadratic on a large front, the indexed
    // filter is not.
    let all: Vec<&[f64]> = prep.rows.chunks_exact(d).collect();
    let kept = dominance::non_dominated_reporting(&all, d, progress);
    let mut front = Vec::with_capacity(kept.len() * d);
    for &i in &kept {
        front.extend_from_slice(all[i]);
    }
    rows::sort_in_place(&mut front, d);
    prep.n = kept.len();
    prep.rows = front;
    prep.filtered = true;
}

fn exact(
    prep: &Prepared,
    threads: usize,
    budget: Option<u64>,
    progress: &dyn Progress,
) -> Result<HvResult, budget::OverBudget> {
    let Prepared { d, n, ref rows, .. } = *prep;
    let mut points_used = n;
    let (value, algorithm) = if n == 0 {
        (0.0, ExactAlgorithm::Trivial)
    } else if n == 1 || d == 1 {
        let v = rows
            .chunks_exact(d)
            .map(rows::box_volume)
            .fold(0.0, f64::max);
        (v, ExactAlgorithm::Trivial)
    } else if d == 2 {
        (sweep2d::area_sorted(rows), ExactAlgorithm::Sweep2d)
    } else if d == 3 {
        let mut scratch = sweep3d::Scratch::default();
        (
            sweep3d::volume_sorted(rows.as_chunks().0, &mut scratch),
            ExactAlgorithm::Sweep3d,
        )
    } else if d == 4 {
        let budget = budget::Budget::new(budget);
        let mut meter = budget::Meter::new(&budget);
        let (v, kept) =
            sweep4d::Sweep4d::default().volume_sorted(rows.as_chunks().0, &mut meter)?;
        meter.flush()?;
        points_used = kept;
        (v, ExactAlgorithm::Sweep4d)
    } else {
        let budget = budget::Budget::new(budget);
        (
            wfg::volume(rows, n, d, threads, &budget, progress)?,
            ExactAlgorithm::Wfg,
        )
    };
    Ok(HvResult {
        value,
        method: HvMethod::Exact { algorithm },
        points_used,
    })
}

fn monte_carlo(
    prep: &mut Prepared,
    samples: u64,
    seed: u64,
    reason: &str,
    progress: &dyn Progress,
) -> HvResult {
    if prep.d >= 4 && !prep.filtered {
        // Same estimate either way (dominated points hit nothing new and do
        // not widen the box); filtered, `points_used` keeps its meaning.
        filter(prep, progress);
    }
    let (value, ci95) = monte_carlo::estimate(&prep.rows, prep.n, prep.d, samples, seed, progress);
    HvResult {
        value,
        method: HvMethod::MonteCarlo {
            samples,
            seed,
            ci95,
            reason: reason.to_string(),
        },
        points_used: prep.n,
    }
}

/// Exact hypervolume of `points` w.r.t. `reference` (maximisation), on the
/// current thread. See the module docs for the semantics and errors.
///
/// ```
/// use d3po_train::eval::hypervolume::hypervolume;
/// let front = [[1.0, 3.0], [2.0, 2.0], [3.0, 1.0]];
/// assert_eq!(hypervolume(&front, &[0.0, 0.0]).unwrap(), 6.0);
/// ```
pub fn hypervolume<P: AsRef<[f64]>>(points: &[P], reference: &[f64]) -> Result<f64, MetricError> {
    let prep = prepare(points, reference, &Silent)?;
    match exact(&prep, 1, None, &Silent) {
        Ok(r) => Ok(r.value),
        // Unreachable without a budget; reported rather than panicking.
        Err(budget::OverBudget) => Err(MetricError::InvalidArgument(
            "hypervolume: work budget exceeded".into(),
        )),
    }
}

/// Seeded Monte-Carlo estimate of the hypervolume with a 95% interval.
pub fn hypervolume_monte_carlo<P: AsRef<[f64]>>(
    points: &[P],
    reference: &[f64],
    samples: u64,
    seed: u64,
) -> Result<HvResult, MetricError> {
    if samples == 0 {
        return Err(MetricError::InvalidArgument(
            "Monte-Carlo hypervolume needs at least one sample".into(),
        ));
    }
    let mut prep = prepare(points, reference, &Silent)?;
    Ok(monte_carlo(&mut prep, samples, seed, "requested", &Silent))
}

/// Hypervolume by the strategy in `options`; the result says which method
/// produced it.
pub fn hypervolume_with<P: AsRef<[f64]>>(
    points: &[P],
    reference: &[f64],
    options: &HvOptions,
) -> Result<HvResult, MetricError> {
    hypervolume_reporting(points, reference, options, &Silent)
}

/// [`hypervolume_with`], reporting the progress of its stages: the Pareto
/// filter for d ≥ 5 ([`crate::dominance::FILTER_STAGE`]), [`WFG_STAGE`] or
/// [`MONTE_CARLO_STAGE`].
pub fn hypervolume_reporting<P: AsRef<[f64]>>(
    points: &[P],
    reference: &[f64],
    options: &HvOptions,
    progress: &dyn Progress,
) -> Result<HvResult, MetricError> {
    if options.samples == 0 && options.strategy != HvStrategy::Exact {
        return Err(MetricError::InvalidArgument(
            "Monte-Carlo hypervolume needs at least one sample".into(),
        ));
    }
    let mut prep = prepare_with(points, reference, options.non_dominated, progress)?;
    let threads = options.threads.max(1);
    let (samples, seed) = (options.samples, options.seed);
    match options.strategy {
        HvStrategy::MonteCarlo => Ok(monte_carlo(&mut prep, samples, seed, "requested", progress)),
        HvStrategy::Exact => exact(&prep, threads, None, progress).map_err(|budget::OverBudget| {
            MetricError::InvalidArgument("hypervolume: work budget exceeded".into())
        }),
        HvStrategy::Auto { work_budget } => {
            let floor = wfg_work_floor(&prep);
            if floor > work_budget {
                let reason = format!(
                    "exact WFG needs at least n(n-1)/2 = {floor} work units for n = {} \
                     non-dominated points, more than its budget of {work_budget}",
                    prep.n
                );
                return Ok(monte_carlo(&mut prep, samples, seed, &reason, progress));
            }
            match exact(&prep, threads, Some(work_budget), progress) {
                Ok(r) => Ok(r),
                Err(budget::OverBudget) => {
                    let reason = format!(
                        "exact {} exceeded its work budget of {work_budget} units",
                        if prep.d == 4 { "4-d sweep" } else { "WFG" }
                    );
                    Ok(monte_carlo(&mut prep, samples, seed, &reason, progress))
                }
            }
        }
    }
}

/// A lower bound on WFG's work counter (d ≥ 5), known before starting: at
/// the top level, term i limits all i earlier rows (no earlier row can cover
/// a row's projection, since that row would then weakly dominate it, and the
/// set is non-dominated without duplicates), so the counter reaches at least
/// 0 + 1 + … + (n−1). When this exceeds the budget, WFG is certain to run
/// out, and `Auto` skips it instead of spending the budget first. The 4-d
/// sweep has no such floor (a point's scan can stop at once).
fn wfg_work_floor(prep: &Prepared) -> u64 {
    if prep.d < 5 || prep.n < 2 {
        return 0;
    }
    let n = prep.n as u64;
    n.saturating_mul(n - 1) / 2
}

/// Work units the exact computation spends on a front (for calibrating
/// budgets and benches): WFG's for d ≥ 5, the 4-d sweep's for d = 4, the
/// number of points for d ≤ 3.
pub fn exact_work<P: AsRef<[f64]>>(points: &[P], reference: &[f64]) -> Result<u64, MetricError> {
    let prep = prepare(points, reference, &Silent)?;
    if prep.d < 4 || prep.n < 2 {
        return Ok(prep.n as u64);
    }
    let budget = budget::Budget::new(None);
    // Without a limit the computation cannot run out of budget.
    let _ = if prep.d == 4 {
        let mut meter = budget::Meter::new(&budget);
        let _ = sweep4d::Sweep4d::default().volume_sorted(prep.rows.as_chunks().0, &mut meter);
        meter.flush()
    } else {
        wfg::volume(&prep.rows, prep.n, prep.d, 1, &budget, &Silent).map(|_| ())
    };
    Ok(budget.used())
}
