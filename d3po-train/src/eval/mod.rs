//! Multi-objective evaluation toolkit.
