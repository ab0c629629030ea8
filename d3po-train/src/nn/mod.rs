//! Neural networks with hand-written backpropagation, on faer (`Par::Seq`).
//!
//! * [`Mlp`] — dense layers, tanh between them, identity at the output; its
//!   parameters live in one flat `Vec<f32>` laid out exactly like the d3po-infer
//!   model file (per layer: W input-major, then b), so export is a copy and the
//!   optimiser and gradient clipping see one slice.
//! * [`init`] — orthogonal initialisation (the PPO convention).
//! * [`Adam`] and [`clip_grad_norm`].
//! * [`gaussian`], [`categorical`] — the action distributions: log-probability,
//!   entropy, KL and their gradients with respect to the network outputs.
//!
//! Batches are row-major `[rows × features]` `f32` slices. Results are
//! bit-reproducible on one machine for one build (faer's sequential kernels
//! pick SIMD paths by CPU, so another CPU may round differently).

pub mod categorical;
pub mod gaussian;
pub mod init;
mod matmul;
mod mlp;
mod optim;
mod simd;

pub use mlp::{Mlp, MlpCache};
pub use optim::{Adam, clip_grad_norm, dot, grad_norm};
