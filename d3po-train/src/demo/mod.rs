//! The live demo (`d3po-train demo`): watch a policy, move the preference
//! sliders, see the trade-off change (issue 7; the paper's appendix L).
//!
//! Two processes, talking only over iceoryx2:
//!
//! ```text
//!  browser ──HTTP/SSE── server (demo) ──pref (blackboard)──▶ policy (demo-policy)
//!                         │  ◀──telemetry (pub-sub, 1 sample/step)──┘
//!                         └───control (pub-sub, state)──────────────▶
//! ```
//!
//! * [`server`] — axum: the page, the API, server-sent events; owns the ω in
//!   force and publishes it with d3po-infer's `PrefPublisher` — the same path
//!   a C controller's operator tool uses; supervises the policy process.
//! * [`policy`] — steps the env with the model, polls `PrefSubscriber` every
//!   step, publishes [`wire::Telemetry`].
//! * [`wire`] — the telemetry and control payloads (`#[repr(C)]`, fixed size).
//! * [`ipc`] — service names `d3po/demo/<instance>/{pref,telemetry,control}`.
//! * [`pref_request`] — checking slider requests; simplex renormalisation.

pub mod ipc;
pub mod model;
pub mod policy;
pub mod pref_request;
pub mod server;
pub mod wire;
