//! Preference (weight) sets on the unit simplex `{w ≥ 0, Σ w = 1}`, all
//! seeded and reproducible (ChaCha8 streams from `rand_chacha`).
//!
//! * [`energy_weights`] — "equally spaced" weights by Riesz s-energy
//!   minimisation, after pymoo's `get_reference_directions("energy", d, n,
//!   seed)` (what morl-baselines' `equally_spaced_weights` returns).
//! * [`das_dennis`] — the simplex lattice with `C(p + d − 1, d − 1)` points.
//! * [`dirichlet_weights`] — i.i.d. Dirichlet(1) samples (uniform on the
//!   simplex; morl-baselines' `random_weights`).

mod das_dennis;
mod dirichlet;
mod energy;

pub use das_dennis::{das_dennis, das_dennis_count};
pub use dirichlet::dirichlet_weights;
pub use energy::{MAX_ENERGY_WEIGHTS, energy_weights, energy_weights_until};

use serde::{Deserialize, Serialize};

use super::MetricError;

/// A named, reproducible preference set (recorded in reports).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(tag = "kind", rename_all = "kebab-case")]
pub enum PreferenceSet {
    /// `count` Riesz s-energy weights from `seed`.
    Energy {
        /// Number of weights.
        count: usize,
        /// Seed.
        seed: u64,
    },
    /// The Das–Dennis lattice with `partitions` divisions per axis.
    DasDennis {
        /// Divisions per axis.
        partitions: usize,
    },
    /// `count` Dirichlet(1) samples from `seed`.
    Dirichlet {
        /// Number of weights.
        count: usize,
        /// Seed.
        seed: u64,
    },
}

impl PreferenceSet {
    /// The weights of this set in `dim` objectives.
    pub fn generate(&self, dim: usize) -> Result<Vec<Vec<f64>>, MetricError> {
        self.generate_until(dim, &|| false)
    }

    /// [`generate`](Self::generate), giving up with [`MetricError::Stopped`]
    /// once `stop()` is true (energy sets take minutes in the thousands).
    pub fn generate_until(
        &self,
        dim: usize,
        stop: &dyn Fn() -> bool,
    ) -> Result<Vec<Vec<f64>>, MetricError> {
        match *self {
            PreferenceSet::Energy { count, seed } => energy_weights_until(dim, count, seed, stop),
            PreferenceSet::DasDennis { partitions } => das_dennis(dim, partitions),
            PreferenceSet::Dirichlet { count, seed } => dirichlet_weights(dim, count, seed),
        }
    }
}

/// Largest weight set any generator makes: a count from a user (CLI) must
/// give a clear error, not an allocation failure that aborts the process.
pub const MAX_WEIGHTS: usize = 10_000_000;

/// Rejects a zero dimension, a zero count or one above [`MAX_WEIGHTS`]
/// (shared by the generators).
fn check_dim_count(dim: usize, count: usize) -> Result<(), MetricError> {
    if dim == 0 {
        return Err(MetricError::ZeroDimension { what: "weight" });
    }
    if count == 0 {
        return Err(MetricError::InvalidArgument(
            "a weight set needs at least one weight".into(),
        ));
    }
    if count > MAX_WEIGHTS {
        return Err(MetricError::InvalidArgument(format!(
            "a weight set of {count} weights is more than the {MAX_WEIGHTS} allowed"
        )));
    }
    Ok(())
}
