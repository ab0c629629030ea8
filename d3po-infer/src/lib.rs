//! # d3po-infer
//!
//! Evaluates a trained D3PO preference-conditioned actor π(a | s, ω) from a
//! versioned, checksummed model file — with no heap, no `unsafe` and no panics
//! on any input.
//!
//! ```
//! use d3po_infer::Policy;
//! // A model with 29 observations, 9 objectives and 23 actions (the doc
//! // examples' file: random weights in building-9d's shape).
//! let model_bytes: &[u8] = include_bytes!("../tests/data/example.d3po");
//! let mut storage = [0f32; 4096];            // or Policy::from_bytes for zero-copy
//! let policy = Policy::from_bytes_into(model_bytes, &mut storage)?;
//! let obs = [0.5f32; 29];
//! let pref = [3.0f32, 1.0, 1.0, 3.0, 1.0, 1.0, 3.0, 1.0, 1.0]; // normalised to sum 1
//! let mut action = [0.0f32; 23];
//! policy.act(&obs, &pref, &mut action)?;
//! // Clipped to the action bounds stored in the file.
//! let layout = policy.layout();
//! let (low, high) = (&policy.params()[layout.action_low()], &policy.params()[layout.action_high()]);
//! assert!(action.iter().zip(low).zip(high).all(|((a, lo), hi)| lo <= a && a <= hi));
//! # Ok::<(), d3po_infer::Error>(())
//! ```
//!
//! * [`format`] — the model file: [`format::ModelFile::parse`] validates every
//!   byte, [`format::write_model`] encodes into a caller buffer.
//! * [`Policy`] — deterministic [`Policy::act`] and [`Policy::sample`] with
//!   caller-supplied uniform noise.
//! * [`Preference`] — the checks applied to ω.
//! * [`include_model!`] — embed a model in firmware with the alignment
//!   zero-copy loading needs.
//!
//! * `OwnedPolicy` (feature `alloc`, no std) — a policy that owns its
//!   weights, for hosts that load a model at run time and keep it.
//! * [`ipc`] (feature `ipc`, needs std) — a live preference channel over
//!   iceoryx2 shared memory for running controllers.
//!
//! Evaluation needs a [`Scratch`] of 3.25 KiB (sized by the compile-time
//! limits in [`limits`]; the size is asserted at compile time): on the stack
//! per call with [`Policy::act`], or kept by the caller with
//! [`Policy::act_with`].
#![cfg_attr(not(test), no_std)]
#![forbid(unsafe_code)]
#![warn(missing_docs)]

// The `ipc` feature needs std (iceoryx2), `alloc` the global allocator;
// without them the crate is no_std and allocation-free. `unsafe` stays
// forbidden either way: the channel's payload is a plain `[u32; N]`, which
// iceoryx2 already marks as shareable.
#[cfg(feature = "alloc")]
extern crate alloc;
#[cfg(feature = "ipc")]
extern crate std;

mod embed;
mod error;
pub mod format;
#[cfg(feature = "ipc")]
pub mod ipc;
pub mod limits;
mod policy;
mod preference;

pub use embed::AlignedBytes;
pub use error::Error;
pub use format::{ActionSpace, Activation, Header, Layout, ModelFile, Squash};
#[cfg(feature = "alloc")]
pub use policy::OwnedPolicy;
pub use policy::tanh::fast_tanh;
pub use policy::{Policy, Scratch};
pub use preference::Preference;
