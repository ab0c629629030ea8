//! Result codes: every function returns one; `d3po_strerror` names it.

use d3po_infer::Error;
use d3po_infer::ipc::IpcError;

/// Result of every fallible libd3po call. Outputs are written only on `D3PO_OK`.
#[repr(C)]
#[allow(non_camel_case_types)]
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum d3po_result {
    /// Success.
    D3PO_OK = 0,
    /// A required pointer argument is NULL.
    D3PO_NULL_POINTER = 1,
    /// A `float` pointer is not aligned for `float`.
    D3PO_MISALIGNED = 2,
    /// A panic inside libd3po was caught at the boundary (a bug: please report).
    D3PO_PANIC = 3,
    /// An unexpected internal error (a bug: please report).
    D3PO_INTERNAL = 4,
    /// A path or service name is not valid UTF-8.
    D3PO_INVALID_UTF8 = 5,
    /// The model file could not be read.
    D3PO_IO = 6,
    /// The bytes are not a valid d3po model (magic, header, sizes, parameters).
    D3PO_MODEL_INVALID = 10,
    /// The model's format version is not supported by this library.
    D3PO_MODEL_VERSION = 11,
    /// The model's checksum does not match (file corrupt).
    D3PO_MODEL_CHECKSUM = 12,
    /// The observation length differs from the model's observation dimension.
    D3PO_OBS_LENGTH = 20,
    /// An observation entry is NaN or infinite.
    D3PO_OBS_NON_FINITE = 21,
    /// The output buffer length differs from what the call writes.
    D3PO_OUTPUT_LENGTH = 22,
    /// The network produced NaN or infinity.
    D3PO_NON_FINITE_OUTPUT = 23,
    /// The preference length differs from the model's preference dimension.
    D3PO_PREF_LENGTH = 30,
    /// A preference entry is NaN or infinite.
    D3PO_PREF_NON_FINITE = 31,
    /// A preference entry is negative.
    D3PO_PREF_NEGATIVE = 32,
    /// All preference entries are zero.
    D3PO_PREF_ZERO = 33,
    /// The service name is not a valid iceoryx2 service name.
    D3PO_IPC_SERVICE_NAME = 40,
    /// The shared-memory service could not be opened or created.
    D3PO_IPC_UNAVAILABLE = 41,
    /// The service exists but is not a d3po preference channel.
    D3PO_IPC_INCOMPATIBLE = 42,
    /// Another live publisher holds the service (one writer at a time).
    D3PO_IPC_PUBLISHER_BUSY = 43,
    /// The value slot is held by a process killed mid-write.
    D3PO_IPC_SLOT_HELD = 44,
}

use d3po_result::*;

/// Every code with its message, for `d3po_strerror` (and its test).
pub(crate) const MESSAGES: &[(d3po_result, &str)] = &[
    (D3PO_OK, "success\0"),
    (D3PO_NULL_POINTER, "a required pointer argument is NULL\0"),
    (
        D3PO_MISALIGNED,
        "a float pointer is not aligned for float\0",
    ),
    (
        D3PO_PANIC,
        "internal panic caught at the libd3po boundary (a bug)\0",
    ),
    (D3PO_INTERNAL, "unexpected internal error (a bug)\0"),
    (
        D3PO_INVALID_UTF8,
        "path or service name is not valid UTF-8\0",
    ),
    (D3PO_IO, "model file could not be read\0"),
    (D3PO_MODEL_INVALID, "not a valid d3po model file\0"),
    (D3PO_MODEL_VERSION, "model format version not supported\0"),
    (
        D3PO_MODEL_CHECKSUM,
        "model checksum mismatch (file corrupt)\0",
    ),
    (
        D3PO_OBS_LENGTH,
        "observation length differs from the model's\0",
    ),
    (
        D3PO_OBS_NON_FINITE,
        "observation entry is NaN or infinite\0",
    ),
    (
        D3PO_OUTPUT_LENGTH,
        "output buffer length differs from what the call writes\0",
    ),
    (D3PO_NON_FINITE_OUTPUT, "policy output is NaN or infinite\0"),
    (
        D3PO_PREF_LENGTH,
        "preference length differs from the model's\0",
    ),
    (
        D3PO_PREF_NON_FINITE,
        "preference entry is NaN or infinite\0",
    ),
    (D3PO_PREF_NEGATIVE, "preference entry is negative\0"),
    (D3PO_PREF_ZERO, "preference is all zeros\0"),
    (D3PO_IPC_SERVICE_NAME, "invalid iceoryx2 service name\0"),
    (
        D3PO_IPC_UNAVAILABLE,
        "preference service could not be opened\0",
    ),
    (
        D3PO_IPC_INCOMPATIBLE,
        "service exists but is not a d3po preference channel\0",
    ),
    (
        D3PO_IPC_PUBLISHER_BUSY,
        "another live publisher holds this service\0",
    ),
    (
        D3PO_IPC_SLOT_HELD,
        "preference slot held by a process killed mid-write\0",
    ),
];

pub(crate) const UNKNOWN: &str = "unknown d3po result code\0";

impl From<Error> for d3po_result {
    fn from(e: Error) -> Self {
        match e {
            Error::UnsupportedVersion { .. } => D3PO_MODEL_VERSION,
            Error::ChecksumMismatch { .. } => D3PO_MODEL_CHECKSUM,
            Error::Truncated { .. }
            | Error::TrailingBytes { .. }
            | Error::BadMagic
            | Error::ReservedNotZero
            | Error::HeaderMalformed
            | Error::HeaderTrailingBytes
            | Error::DimOutOfRange { .. }
            | Error::InvalidHeader { .. }
            | Error::ObjectiveNames { .. }
            | Error::ParamCount { .. }
            | Error::NonFiniteParam { .. }
            | Error::InvalidParam { .. } => D3PO_MODEL_INVALID,
            Error::ObsLength { .. } => D3PO_OBS_LENGTH,
            Error::ObsNonFinite { .. } => D3PO_OBS_NON_FINITE,
            Error::OutputLength { .. } => D3PO_OUTPUT_LENGTH,
            Error::NonFiniteOutput { .. } => D3PO_NON_FINITE_OUTPUT,
            Error::PrefLength { .. } => D3PO_PREF_LENGTH,
            Error::PrefNonFinite { .. } => D3PO_PREF_NON_FINITE,
            Error::PrefNegative { .. } => D3PO_PREF_NEGATIVE,
            Error::PrefZero => D3PO_PREF_ZERO,
            // Cannot happen through this API (owned aligned storage, no sampling).
            _ => D3PO_INTERNAL,
        }
    }
}

impl From<IpcError> for d3po_result {
    fn from(e: IpcError) -> Self {
        match e {
            IpcError::ServiceName(_) => D3PO_IPC_SERVICE_NAME,
            IpcError::Node(_) | IpcError::Open(_) => D3PO_IPC_UNAVAILABLE,
            IpcError::Incompatible(_) => D3PO_IPC_INCOMPATIBLE,
            IpcError::PublisherBusy => D3PO_IPC_PUBLISHER_BUSY,
            IpcError::SlotHeld => D3PO_IPC_SLOT_HELD,
            IpcError::InvalidPreference(e) => e.into(),
            _ => D3PO_INTERNAL,
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn every_message_is_nul_terminated_once_and_codes_are_unique() {
        for (i, (code, msg)) in MESSAGES.iter().enumerate() {
            assert_eq!(msg.find('\0'), Some(msg.len() - 1), "{code:?}");
            assert!(MESSAGES[..i].iter().all(|(c, _)| c != code));
        }
        assert_eq!(d3po_result::from(Error::PrefZero), D3PO_PREF_ZERO);
        assert_eq!(
            d3po_result::from(IpcError::InvalidPreference(Error::PrefNegative {
                index: 0
            })),
            D3PO_PREF_NEGATIVE
        );
    }
}
