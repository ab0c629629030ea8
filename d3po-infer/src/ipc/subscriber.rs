use iceoryx2::port::reader::{BlackboardValue, EntryHandle, Reader};
use iceoryx2::prelude::*;
use std::format;

use super::channel::{self, Blackboard, KEY};
use super::error::IpcError;
use super::wire::{self, Decoded, Wire};
use crate::error::Error;
use crate::preference::Preference;

/// What [`PrefSubscriber::poll`] saw.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum PrefUpdate {
    /// Nothing new since the last poll (or nothing ever published).
    Unchanged,
    /// A new, valid preference; `seq` numbers it (strictly increasing per service).
    Changed {
        /// Sequence number of this update.
        seq: u64,
        /// The checked, normalised preference.
        pref: Preference,
    },
    /// A new value that fails the checks (a writer that bypassed them, or
    /// another program on the same name). Reported once; keep the previous ω.
    Rejected {
        /// Sequence number of the rejected update.
        seq: u64,
        /// What is wrong with it.
        error: Error,
    },
}

/// The controller side: reads the newest preference without blocking.
///
/// Not thread-safe (iceoryx2 `ipc::Service` ports are not): poll from the
/// thread that opened it. Dropping it releases the service; the last process
/// to release a service removes its shared memory.
pub struct PrefSubscriber {
    // Field order is drop order: the entry handle before its reader and service.
    entry: EntryHandle<ipc::Service, u64, Wire>,
    _reader: Reader<ipc::Service, u64>,
    _service: Blackboard,
    _node: Node<ipc::Service>,
    last: Option<BlackboardValue<Wire>>,
    seen_seq: u64,
}

impl PrefSubscriber {
    /// Opens (or creates, if no process holds it yet) the preference service
    /// `name`. A publisher may start before or after, crash, and be replaced.
    pub fn open(name: &str) -> Result<Self, IpcError> {
        let node = channel::node()?;
        let service = channel::open_or_create(&node, name)?;
        let reader = service
            .reader_builder()
            .create()
            .map_err(|e| IpcError::Open(format!("{e:?}")))?;
        let entry = reader
            .entry::<Wire>(&KEY)
            .map_err(|e| IpcError::Incompatible(format!("{e:?}")))?;
        Ok(PrefSubscriber {
            entry,
            _reader: reader,
            _service: service,
            _node: node,
            last: None,
            seen_seq: 0,
        })
    }

    /// The newest update, if any, since the previous poll. Non-blocking and
    /// free of syscalls: one atomic load when nothing changed, a lock-free copy
    /// of 80 bytes from shared memory when something did.
    pub fn poll(&mut self) -> PrefUpdate {
        if let Some(last) = &self.last
            && self.entry.is_up_to_date(last)
        {
            return PrefUpdate::Unchanged;
        }
        let value = self.entry.get();
        let raw: Wire = *value;
        self.last = Some(value);
        if wire::seq(&raw) == self.seen_seq {
            return PrefUpdate::Unchanged;
        }
        match wire::decode(&raw) {
            Decoded::Empty => PrefUpdate::Unchanged,
            Decoded::Valid(seq, pref) => {
                self.seen_seq = seq;
                PrefUpdate::Changed { seq, pref }
            }
            Decoded::Invalid(seq, error) => {
                self.seen_seq = seq;
                PrefUpdate::Rejected { seq, error }
            }
        }
    }

    /// Sequence number of the newest update [`poll`](Self::poll) reported (0: none yet).
    pub fn last_seq(&self) -> u64 {
        self.seen_seq
    }
}

impl core::fmt::Debug for PrefSubscriber {
    fn fmt(&self, f: &mut core::fmt::Formatter<'_>) -> core::fmt::Result {
        f.debug_struct("PrefSubscriber")
            .field("last_seq", &self.seen_seq)
            .finish_non_exhaustive()
    }
}
