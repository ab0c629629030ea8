//! D3PO learning (paper §4, Algorithm 1).
//!
//! * [`config`] — hyper-parameters and the `paper` / `authors` presets.
//! * [`agent`] — actor π(a | s, ω) and multi-head critic V(s, ω) ∈ ℝᵈ.
//! * [`buffer`] — one rollout, each row with its own ω.
//! * [`normalize`] — running observation and per-objective reward normalisation.
//! * [`gae`] — per-objective GAE, bootstrapping on truncation only.
//! * [`scalarize`] — ES, MVS and LSW: where ω meets the clipped surrogate.
//! * [`diversity`] — the scaled diversity regulariser (Eq. 2).
//! * [`diagnostics`] — advantage cancellation and gradient conflict (App. E).
//! * [`update`] — the update, top to bottom.
//! * [`export`] — the actor as a d3po-infer model file.
//! * [`trainer`] — rollouts, updates, evaluation, export: a whole run.

pub mod agent;
pub mod buffer;
pub mod config;
pub mod diagnostics;
pub mod diversity;
pub mod export;
pub mod gae;
pub mod normalize;
pub mod scalarize;
pub mod trainer;
pub mod update;

pub use config::{ActionSquash, Config, Preset, RewardNorm, Scalarization};
pub use update::{Learner, UpdateStats};
