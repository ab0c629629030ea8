//! Multi-objective evaluation toolkit (all objectives maximised).
//!
//! * [`pareto`] — non-dominated filter.
//! * [`hypervolume`] — exact HV in any dimension, Monte-Carlo estimate.
//! * [`utility`] — expected utility, maximum utility loss, IGD, cardinality.
//! * [`sparsity`] — SP in morl-baselines' and in the paper's form.
//! * [`weights`] — preference sets: Riesz s-energy, Das–Dennis, Dirichlet(1).
//! * [`crowding`] — crowding distance and the cut to a maximum front size.
//! * [`front_csv`] — reading a front from CSV (the `metrics` CLI's input).
//! * [`summary`] — every front metric at once (used by the CLI and reports).
//! * [`policy_eval`] — roll a preference-conditioned policy out and report.
//!
//! Definitions and sources: docs/METRICS.md.

pub mod crowding;
mod error;
pub mod front_csv;
pub mod hypervolume;
pub mod pareto;
pub mod policy_eval;
pub mod sparsity;
pub mod summary;
pub mod utility;
pub mod weights;

pub use error::MetricError;
pub use hypervolume::{HvMethod, HvOptions, HvResult, HvStrategy, hypervolume};
