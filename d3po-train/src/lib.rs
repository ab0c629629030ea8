//! d3po-train: the D3PO trainer, multi-objective environments and the
//! evaluation toolkit.
//!
//! * [`dominance`] — Pareto dominance and the non-dominated filter (used by
//!   the envs' known fronts and by the metrics).
//! * [`env`] — the [`env::MoEnv`] interface, native environments, vector env, registry.
//! * [`eval`] — Pareto filter, hypervolume, expected utility, sparsity, IGD,
//!   preference sets and policy evaluation.
//! * [`nn`] — MLP with hand-written backprop on faer, Adam, action distributions.
//! * [`demo`] (feature `demo`) — the live web demo (policy process + server
//!   over iceoryx2).
//! * [`algo`] — D3PO learning, and the export of its actor to the d3po-infer
//!   model file ([`algo::export`]); [`plot`] — front SVGs.
//! * [`progress`] — progress reports of long computations (filter, HV).
//!
//! * [`cli`] (feature `cli`) — the `d3po-train` command line, shared by the
//!   binary and the Python package.
//!
//! Features: `cli` (the command line: clap, signal-hook), `demo` (the live
//! demo and the `demo`/`pref` verbs: axum, tokio, iceoryx2), both on by
//! default; `mujoco` (native MuJoCo envs), `python` is not a feature: the
//! Python extension is its own crate (`d3po-train/python`). The library
//! alone needs none: `default-features = false`.

pub mod algo;
#[cfg(feature = "cli")]
pub mod cli;
#[cfg(feature = "demo")]
pub mod demo;
pub mod dominance;
pub mod env;
pub mod eval;
pub mod nn;
pub mod plot;
pub mod progress;
