//! Workspace root: shared fixtures for the integration tests in `tests/` and
//! the criterion benchmarks in `benches/`.

pub mod fixtures;
