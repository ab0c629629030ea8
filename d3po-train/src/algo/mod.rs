//! D3PO learning (paper §4, Algorithm 1).
//!
//! * [`config`] — hyper-parameters and the `paper` / `authors` presets.
//! * [`agent`] — actor π(a | s, ω) and multi-head critic V(s, ω) ∈ ℝᵈ.
//! * [`rows`] — a batch of equal-width rows, the shape of every per-sample quantity.
//! * [`buffer`] — one rollout, each row with its own ω, and its minibatches.
//! * [`normalize`] — running observation and per-objective reward normalisation.
//! * [`gae`] — per-objective GAE, bootstrapping on truncation only.
//! * [`scalarize`] — ES, MVS and LSW: where ω meets the clipped surrogate.
//! * [`diversity`] — the scaled diversity regulariser (Eq. 2).
//! * [`diagnostics`] — advantage cancellation and gradient conflict (App. E).
//! * [`update`] — the update, top to bottom.
//! * [`export`] — the actor as a d3po-infer model file.
//! * [`trainer`] — rollouts, updates, evaluation, export: a whole run.
//! * [`checkpoint`] — the saved state of a run, and its validation on resume.
//! * [`run`] — the run loop: evaluation schedule, best model, commit order.
//!
//! # Deviations from the paper
//!
//! Two places where the code does something Eq. 2 does not say, both in the
//! diversity term's Gaussian KL (`nn::gaussian::kl_shared_std`):
//!
//! 1. **σ floor.** The KL between two Gaussians that share σ is
//!    Σ (μ − μ′)² / (2σ²); it is computed with σ̃ = max(σ, `div_std_floor`)
//!    (default 0.05). Without it the term grows like 1/σ² as the policy's std
//!    shrinks, and the squared residual of Eq. 2 explodes late in a run.
//! 2. **Stop-gradient on log σ.** σ̃ is a constant inside that KL: the
//!    diversity term moves the *means* apart (how the action changes with ω),
//!    not the exploration noise, which only the surrogate and the entropy
//!    bonus move.
//!
//! Choices the paper leaves open (how App. J's batch is read, normalisation
//! scopes, …) are configuration, not deviations: [`config`] documents each,
//! and `docs/RESULTS.md` gives the evidence for the defaults.

pub mod agent;
pub mod buffer;
pub mod checkpoint;
pub mod config;
pub mod diagnostics;
pub mod diversity;
pub mod export;
pub mod gae;
pub mod normalize;
pub mod rows;
pub mod run;
pub mod scalarize;
pub mod trainer;
pub mod update;

pub use config::{ActionSquash, Config, NormScope, Preset, RewardNorm, Scalarization};
pub use update::{Learner, MinibatchStats, UpdateStats};
