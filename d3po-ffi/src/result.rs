//! Result codes: every function returns one; `d3po_strerror` names it.

use std::ffi::{CStr, c_int};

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
    /// The model file is larger than the format allows (`MAX_FILE_LEN`,
    /// 67112980 bytes); it was not read past that.
    D3PO_MODEL_TOO_LARGE = 13,
    /// The observation length differs from the model's observation dimension.
    D3PO_OBS_LENGTH = 20,
    /// An observation entry is NaN or infinite.
    D3PO_OBS_NON_FINITE = 21,
    /// The output buffer length differs from what the call writes.
    D3PO_OUTPUT_LENGTH = 22,
    /// The network produced NaN or infinity.
    D3PO_NON_FINITE_OUTPUT = 23,
    /// The preference length differs from the model's preference dimension,
    /// or (where no model is involved, e.g. publishing) is 0 or above 16.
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

impl d3po_result {
    /// Every code, so that `d3po_strerror` can find one from a C `int`
    /// without a cast (a unit test checks it against the header's enum).
    pub(crate) const ALL: [d3po_result; 24] = [
        D3PO_OK,
        D3PO_NULL_POINTER,
        D3PO_MISALIGNED,
        D3PO_PANIC,
        D3PO_INTERNAL,
        D3PO_INVALID_UTF8,
        D3PO_IO,
        D3PO_MODEL_INVALID,
        D3PO_MODEL_VERSION,
        D3PO_MODEL_CHECKSUM,
        D3PO_MODEL_TOO_LARGE,
        D3PO_OBS_LENGTH,
        D3PO_OBS_NON_FINITE,
        D3PO_OUTPUT_LENGTH,
        D3PO_NON_FINITE_OUTPUT,
        D3PO_PREF_LENGTH,
        D3PO_PREF_NON_FINITE,
        D3PO_PREF_NEGATIVE,
        D3PO_PREF_ZERO,
        D3PO_IPC_SERVICE_NAME,
        D3PO_IPC_UNAVAILABLE,
        D3PO_IPC_INCOMPATIBLE,
        D3PO_IPC_PUBLISHER_BUSY,
        D3PO_IPC_SLOT_HELD,
    ];

    /// The code with this value, if any.
    pub(crate) fn from_int(code: c_int) -> Option<Self> {
        Self::ALL.into_iter().find(|c| *c as c_int == code)
    }

    /// The static message of `d3po_strerror`. An exhaustive `match`: a new
    /// code does not compile until it has one.
    pub(crate) const fn message(self) -> &'static CStr {
        match self {
            D3PO_OK => c"success",
            D3PO_NULL_POINTER => c"a required pointer argument is NULL",
            D3PO_MISALIGNED => c"a float pointer is not aligned for float",
            D3PO_PANIC => c"internal panic caught at the libd3po boundary (a bug)",
            D3PO_INTERNAL => c"unexpected internal error (a bug)",
            D3PO_INVALID_UTF8 => c"path or service name is not valid UTF-8",
            D3PO_IO => c"model file could not be read",
            D3PO_MODEL_INVALID => c"not a valid d3po model file",
            D3PO_MODEL_VERSION => c"model format version not supported",
            D3PO_MODEL_CHECKSUM => c"model checksum mismatch (file corrupt)",
            D3PO_MODEL_TOO_LARGE => {
                c"model file larger than the format allows (67112980 bytes); not read"
            }
            D3PO_OBS_LENGTH => c"observation length differs from the model's",
            D3PO_OBS_NON_FINITE => c"observation entry is NaN or infinite",
            D3PO_OUTPUT_LENGTH => c"output buffer length differs from what the call writes",
            D3PO_NON_FINITE_OUTPUT => c"policy output is NaN or infinite",
            D3PO_PREF_LENGTH => {
                c"preference length differs from the model's, or is 0 or above 16 (the most objectives)"
            }
            D3PO_PREF_NON_FINITE => c"preference entry is NaN or infinite",
            D3PO_PREF_NEGATIVE => c"preference entry is negative",
            D3PO_PREF_ZERO => c"preference is all zeros",
            D3PO_IPC_SERVICE_NAME => c"invalid iceoryx2 service name",
            D3PO_IPC_UNAVAILABLE => c"preference service could not be opened",
            D3PO_IPC_INCOMPATIBLE => c"service exists but is not a d3po preference channel",
            D3PO_IPC_PUBLISHER_BUSY => c"another live publisher holds this service",
            D3PO_IPC_SLOT_HELD => c"preference slot held by a process killed mid-write",
        }
    }
}

/// `d3po_strerror` for a value that is no code.
pub(crate) const UNKNOWN: &CStr = c"unknown d3po result code";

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
            Error::PrefLength { .. } | Error::PrefDimOutOfRange { .. } => D3PO_PREF_LENGTH,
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
    fn every_code_is_listed_once_and_matches_the_header() {
        // The header's enum (cbindgen's reading of the enum above, kept
        // fresh by tests/header.rs) is the reference for what ALL must hold.
        let header = include_str!("../../include/d3po.h");
        let body = header
            .split_once("typedef enum {")
            .and_then(|(_, rest)| rest.split_once("} d3po_result;"))
            .map(|(body, _)| body)
            .expect("include/d3po.h declares the d3po_result enum");
        let declared: Vec<(String, c_int)> = body
            .lines()
            .map(str::trim)
            .filter(|l| l.starts_with("D3PO_"))
            .map(|l| {
                let (name, value) = l.trim_end_matches(',').split_once(" = ").unwrap();
                (name.to_string(), value.parse().unwrap())
            })
            .collect();
        let listed: Vec<(String, c_int)> = d3po_result::ALL
            .iter()
            .map(|c| (format!("{c:?}"), *c as c_int))
            .collect();
        assert_eq!(listed, declared);
        for code in d3po_result::ALL {
            assert_eq!(d3po_result::from_int(code as c_int), Some(code));
            assert!(!code.message().is_empty(), "{code:?}");
        }
        assert_eq!(d3po_result::from_int(-1), None);
        assert_eq!(d3po_result::from_int(9), None);
    }

    #[test]
    fn the_limits_in_the_messages_are_the_formats() {
        let limit = d3po_infer::limits::MAX_FILE_LEN.to_string();
        assert!(
            D3PO_MODEL_TOO_LARGE
                .message()
                .to_str()
                .unwrap()
                .contains(&limit)
        );
        let header = include_str!("../../include/d3po.h");
        assert!(
            header.contains(&format!("{limit} bytes")),
            "d3po.h states the limit"
        );
        // A publisher has no model: its length error must say the range too.
        let most = format!("above {}", d3po_infer::limits::MAX_PREF_DIM);
        let message = D3PO_PREF_LENGTH.message().to_str().unwrap();
        assert!(message.contains(&most), "{message}");
        assert!(header.contains(&most), "d3po.h states the range");
    }

    #[test]
    fn errors_map_to_their_codes() {
        assert_eq!(d3po_result::from(Error::PrefZero), D3PO_PREF_ZERO);
        assert_eq!(
            d3po_result::from(IpcError::InvalidPreference(Error::PrefNegative {
                index: 0
            })),
            D3PO_PREF_NEGATIVE
        );
    }
}
