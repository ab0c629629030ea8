//! Errors of the metric functions: bad shapes and non-finite values are
//! reported, never panicked on, because fronts often come from user files.

use std::fmt;

/// What went wrong in a metric computation.
#[derive(Clone, Debug, PartialEq)]
pub enum MetricError {
    /// A reference point, weight or point with no coordinates.
    ZeroDimension {
        /// Which input (e.g. "reference point").
        what: &'static str,
    },
    /// A vector whose length differs from the others (morl-baselines issue
    /// #66: a wrong-length reference point must not fail obscurely).
    DimensionMismatch {
        /// Which input (e.g. "front point", "reference point").
        what: &'static str,
        /// Index of the offending vector in its list (0 for a single vector).
        index: usize,
        /// Length every vector must have.
        expected: usize,
        /// Length found.
        found: usize,
    },
    /// A NaN or infinite coordinate.
    NonFinite {
        /// Which input.
        what: &'static str,
        /// Index of the offending vector.
        index: usize,
        /// Coordinate within it.
        coordinate: usize,
    },
    /// A metric that is undefined on an empty set (e.g. EU needs a max).
    Empty {
        /// Which input is empty.
        what: &'static str,
    },
    /// A parameter outside its domain (sample count 0, negative weight, …).
    InvalidArgument(String),
    /// The caller asked a long computation to stop (Ctrl-C during training).
    Stopped,
}

impl fmt::Display for MetricError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            MetricError::ZeroDimension { what } => write!(f, "{what} has no coordinates"),
            MetricError::DimensionMismatch {
                what,
                index,
                expected,
                found,
            } => write!(
                f,
                "{what} {index} has {found} coordinates, expected {expected}"
            ),
            MetricError::NonFinite {
                what,
                index,
                coordinate,
            } => write!(
                f,
                "{what} {index} has a non-finite value (NaN or ±inf) at coordinate {coordinate}"
            ),
            MetricError::Empty { what } => write!(f, "{what} is empty"),
            MetricError::InvalidArgument(m) => f.write_str(m),
            MetricError::Stopped => f.write_str("stopped on request"),
        }
    }
}

impl std::error::Error for MetricError {}

/// Checks that every vector has `dim` finite coordinates.
pub(crate) fn check_vectors<P: AsRef<[f64]>>(
    what: &'static str,
    vectors: &[P],
    dim: usize,
) -> Result<(), MetricError> {
    if dim == 0 {
        return Err(MetricError::ZeroDimension { what });
    }
    for (index, v) in vectors.iter().enumerate() {
        let v = v.as_ref();
        if v.len() != dim {
            return Err(MetricError::DimensionMismatch {
                what,
                index,
                expected: dim,
                found: v.len(),
            });
        }
        if let Some(coordinate) = v.iter().position(|x| !x.is_finite()) {
            return Err(MetricError::NonFinite {
                what,
                index,
                coordinate,
            });
        }
    }
    Ok(())
}

/// The common dimension of a non-empty list, checked; `None` if empty.
pub(crate) fn common_dim<P: AsRef<[f64]>>(
    what: &'static str,
    vectors: &[P],
) -> Result<Option<usize>, MetricError> {
    match vectors.first() {
        None => Ok(None),
        Some(first) => {
            let dim = first.as_ref().len();
            check_vectors(what, vectors, dim)?;
            Ok(Some(dim))
        }
    }
}
