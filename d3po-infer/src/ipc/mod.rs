//! Live preference channel over iceoryx2 shared memory (feature `ipc`, std).
//!
//! An operator tool ([`PrefPublisher`]) writes the current preference ω; each
//! running controller ([`PrefSubscriber`]) picks up the newest one on its next
//! tick with [`PrefSubscriber::poll`] — no lock, no syscall, no blocking.
//!
//! ```
//! use d3po_infer::ipc::{PrefPublisher, PrefSubscriber, PrefUpdate};
//! let mut sub = PrefSubscriber::open("d3po-doc/floor3/pref")?;   // controller
//! let mut publ = PrefPublisher::open("d3po-doc/floor3/pref")?;   // operator tool
//! let seq = publ.publish(&[2.0, 3.0, 5.0])?;                     // checked, normalised
//! match sub.poll() {
//!     PrefUpdate::Changed { seq: applied, pref } => {
//!         assert_eq!((applied, pref.as_slice()), (seq, &[0.2, 0.3, 0.5][..]));
//!     }
//!     other => panic!("expected the update, got {other:?}"),
//! }
//! assert!(matches!(sub.poll(), PrefUpdate::Unchanged));           // reported once
//! # Ok::<(), d3po_infer::ipc::IpcError>(())
//! ```
//!
//! # Why a blackboard, not publish-subscribe
//! The preference is *state* ("the trade-off now in force"), not a stream of
//! events: a controller wants the latest value and nothing else. iceoryx2's
//! blackboard stores exactly that in the service's own shared memory:
//! * a value written by a short-lived tool (`d3po-train pref set`) stays
//!   readable after the tool exits, as long as any controller holds the
//!   service; with pub-sub the sample lives in the *publisher's* memory and
//!   history is only delivered to subscribers the publisher sees connect;
//! * the reader's check for "changed?" is one atomic load of a generation
//!   counter ([`is_up_to_date`](iceoryx2::port::reader::EntryHandle::is_up_to_date)),
//!   and a read is a lock-free copy — no queue to drain, no overflow policy;
//! * any number of readers (controllers) see the same value.
//!
//! The price is one writer at a time: a second live publisher gets
//! [`IpcError::PublisherBusy`]. A crashed one is cleaned up when the next
//! opens (dead-node cleanup, below).
//!
//! # Sequence numbers
//! Every published value carries a sequence number, 1 for the first and +1
//! per update; a new publisher continues from the value it finds. The
//! subscriber reports each new number once, as [`PrefUpdate::Changed`] or —
//! if the value fails the [`Preference`](crate::Preference) checks —
//! [`PrefUpdate::Rejected`]; the caller keeps its previous ω then.
//!
//! # Lifetime and stale shared memory
//! Whichever side opens a service name first creates it (value: sequence 0,
//! "nothing published"); the last process to drop its handle removes it.
//! A process killed with SIGKILL leaves its node's files under `/tmp/iceoryx2`
//! and its share of the service; every new [`PrefPublisher`] runs iceoryx2's
//! dead-node cleanup first (and node creation does too, iceoryx2's default
//! `cleanup_dead_nodes_on_creation`), which frees the writer slot and removes
//! a service nobody alive holds. To clean by hand: `iox2 node cleanup` or
//! delete `/tmp/iceoryx2` while no iceoryx2 process runs.
//!
//! Nodes are created with signal handling disabled: SIGINT/SIGTERM handling
//! stays the controller's decision.
//!
//! Ports are not thread-safe: use each publisher/subscriber from one thread.

mod channel;
mod error;
mod publisher;
mod subscriber;
mod wire;

pub use error::IpcError;

/// Sets iceoryx2's process-wide log level to errors only, unless the user
/// chose one with `IOX2_LOG_LEVEL`. iceoryx2 warns on stderr, e.g. when no
/// config file exists; tools and the C library call this, a Rust
/// application may prefer its own setting.
pub fn log_errors_only() {
    iceoryx2::prelude::set_log_level_from_env_or(iceoryx2::prelude::LogLevel::Error);
}
pub use publisher::PrefPublisher;
pub use subscriber::{PrefSubscriber, PrefUpdate};
