use std::fmt;
use std::string::String;

use crate::error::Error;

/// Why a preference channel could not be opened or written.
#[derive(Clone, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum IpcError {
    /// The service name is not a valid iceoryx2 service name.
    ServiceName(String),
    /// The iceoryx2 node (this process's handle on shared memory) could not be created.
    Node(String),
    /// The blackboard service could not be opened or created; the text is iceoryx2's reason.
    Open(String),
    /// The service exists with another payload or key type (not a d3po preference channel).
    Incompatible(String),
    /// Another live publisher holds the single writer slot of this service.
    PublisherBusy,
    /// The value slot is still marked as being written by a process that was
    /// killed in the middle of a write; it frees when every process has
    /// closed the service (which removes and later recreates it).
    SlotHeld,
    /// The preference to publish fails the checks of [`Preference::new`](crate::Preference::new).
    InvalidPreference(Error),
}

impl fmt::Display for IpcError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            IpcError::ServiceName(name) => write!(
                f,
                "`{name}` is not a valid iceoryx2 service name (non-empty, at most 255 bytes)"
            ),
            IpcError::Node(why) => write!(f, "cannot create an iceoryx2 node: {why}"),
            IpcError::Open(why) => write!(f, "cannot open the preference service: {why}"),
            IpcError::Incompatible(why) => write!(
                f,
                "the service exists but is not a d3po preference channel: {why}"
            ),
            IpcError::PublisherBusy => f.write_str(
                "another live publisher holds this preference service (one writer at a time)",
            ),
            IpcError::SlotHeld => f.write_str(
                "the preference slot is held by a process killed mid-write: \
                 close every process on this service to reset it",
            ),
            IpcError::InvalidPreference(e) => write!(f, "invalid preference: {e}"),
        }
    }
}

impl std::error::Error for IpcError {}
