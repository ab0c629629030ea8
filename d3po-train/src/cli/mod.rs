//! One file per verb.
pub mod env;
pub mod metrics;
pub mod train;
