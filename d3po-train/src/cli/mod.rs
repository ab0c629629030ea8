//! One file per verb.
pub mod demo;
pub mod env;
pub mod eval;
pub mod export;
pub mod human;
pub mod metrics;
pub mod plot;
pub mod pref;
pub mod run_dir;
mod stderr_progress;
pub mod train;
