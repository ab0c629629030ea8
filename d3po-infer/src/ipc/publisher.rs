use iceoryx2::port::writer::{EntryHandleMut, EntryHandleMutError, Writer, WriterCreateError};
use iceoryx2::prelude::*;
use std::format;

use super::channel::{self, Blackboard, KEY};
use super::error::IpcError;
use super::wire::{self, Wire};
use crate::preference::Preference;

/// The operator side: writes the current preference. One publisher per
/// service at a time (the blackboard has a single writer); a publisher that
/// crashed is cleaned up when the next one opens.
pub struct PrefPublisher {
    // Field order is drop order: the writer before its service.
    writer: Writer<ipc::Service, u64>,
    service: Blackboard,
    _node: Node<ipc::Service>,
    seq: u64,
}

impl PrefPublisher {
    /// Opens (or creates) the preference service `name` for writing. The
    /// sequence continues from the value already there, so subscribers see a
    /// new publisher's first update as new.
    pub fn open(name: &str) -> Result<Self, IpcError> {
        let node = channel::node()?;
        // A publisher that died without dropping its writer still holds the
        // single writer slot until its node is declared dead and removed.
        node.try_cleanup_dead_nodes();
        let service = channel::open_or_create(&node, name)?;
        let writer = service.writer_builder().create().map_err(|e| match e {
            WriterCreateError::ExceedsMaxSupportedWriters => IpcError::PublisherBusy,
            e => IpcError::Open(format!("{e:?}")),
        })?;
        // Checks the value type now, so `publish` fails only for a stuck slot.
        entry_of(&writer)?;
        let seq = {
            let reader = service
                .reader_builder()
                .create()
                .map_err(|e| IpcError::Open(format!("{e:?}")))?;
            let current = reader
                .entry::<Wire>(&KEY)
                .map_err(|e| IpcError::Incompatible(format!("{e:?}")))?
                .get();
            wire::seq(&current)
        };
        Ok(PrefPublisher {
            writer,
            service,
            _node: node,
            seq,
        })
    }

    /// Checks `raw` ([`Preference::new`]: finite, non-negative, not all zero;
    /// normalised to sum 1) and publishes it. Returns its sequence number.
    /// An invalid preference is not published and does not use a number.
    pub fn publish(&mut self, raw: &[f32]) -> Result<u64, IpcError> {
        let pref = Preference::new(raw).map_err(IpcError::InvalidPreference)?;
        entry_of(&self.writer)?.update_with_copy(wire::encode(self.seq + 1, &pref));
        self.seq += 1;
        Ok(self.seq)
    }

    /// Publishes a raw wire value without checks. Test hook for the
    /// subscriber's own validation (a foreign or buggy writer).
    #[doc(hidden)]
    pub fn publish_unchecked(&mut self, values: &[f32]) -> Result<u64, IpcError> {
        let seq = self.seq + 1;
        let mut raw = wire::EMPTY;
        raw[1] = seq as u32;
        raw[2] = (seq >> 32) as u32;
        raw[3] = values.len() as u32;
        for (slot, v) in raw[4..].iter_mut().zip(values) {
            *slot = v.to_bits();
        }
        entry_of(&self.writer)?.update_with_copy(raw);
        self.seq = seq;
        Ok(seq)
    }

    /// Sequence number of the last value published (or found on opening).
    pub fn seq(&self) -> u64 {
        self.seq
    }

    /// How many other live processes hold the service open right now
    /// (controllers, watchers). 0 means a value published now is lost when
    /// this publisher exits, since nobody keeps the shared memory alive.
    pub fn other_nodes(&self) -> usize {
        let mut alive = 0usize;
        let listed = self.service.nodes(|state| {
            if matches!(state, NodeState::Alive(_)) {
                alive += 1;
            }
            CallbackProgression::Continue
        });
        match listed {
            Ok(()) => alive.saturating_sub(1),
            Err(_) => 0,
        }
    }
}

/// The value slot, held only while writing. iceoryx2 0.10's dead-node cleanup
/// frees a crashed writer's port but not an entry handle it held, so keeping
/// one open would lock the slot for good if this process were killed; holding
/// it for one copy narrows that to a crash inside those few nanoseconds.
fn entry_of(
    writer: &Writer<ipc::Service, u64>,
) -> Result<EntryHandleMut<ipc::Service, u64, Wire>, IpcError> {
    writer.entry::<Wire>(&KEY).map_err(|e| match e {
        EntryHandleMutError::HandleAlreadyExists => IpcError::SlotHeld,
        e => IpcError::Incompatible(format!("{e:?}")),
    })
}

impl core::fmt::Debug for PrefPublisher {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("PrefPublisher")
            .field("seq", &self.seq)
            .finish_non_exhaustive()
    }
}
