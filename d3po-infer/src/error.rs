use core::fmt;

/// Everything that can go wrong reading a model file or evaluating a policy.
///
/// Every fallible function of this crate returns one of these instead of
/// panicking. The variants carry the offending sizes or indices so that the
/// message names the bad input.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
#[non_exhaustive]
pub enum Error {
    // ---- model file ----
    /// The file is shorter than its sizes say it must be.
    Truncated {
        /// Bytes the file must hold.
        needed: usize,
        /// Bytes it holds.
        len: usize,
    },
    /// Bytes follow the checksum.
    TrailingBytes {
        /// Bytes the file should hold.
        expected: usize,
        /// Bytes it holds.
        len: usize,
    },
    /// The file does not start with `D3PO`.
    BadMagic,
    /// A format version this reader does not know.
    UnsupportedVersion {
        /// Version in the file.
        found: u16,
        /// Version this reader reads.
        supported: u16,
    },
    /// Reserved flag bits or padding bytes are not zero.
    ReservedNotZero,
    /// The CRC-32 stored in the file does not match its contents.
    ChecksumMismatch {
        /// Checksum stored in the file.
        stored: u32,
        /// Checksum of the bytes read.
        computed: u32,
    },
    /// The header could not be decoded (bad tag, overlong varint, bad UTF-8…).
    HeaderMalformed,
    /// The header decoded but did not use all of its declared bytes.
    HeaderTrailingBytes,
    /// A size in the header is zero where it may not be, or above a limit.
    DimOutOfRange {
        /// Which size.
        what: &'static str,
        /// Its value.
        value: u64,
        /// Largest value allowed.
        max: u64,
    },
    /// A header value is invalid (non-finite clip, negative epsilon…).
    InvalidHeader {
        /// Which value, and what was expected.
        what: &'static str,
    },
    /// The objective names do not match the preference dimension.
    ObjectiveNames {
        /// Names found.
        found: usize,
        /// Preference dimension.
        expected: usize,
    },
    /// The parameter count in the file disagrees with the one its header implies.
    ParamCount {
        /// Count the header implies.
        expected: usize,
        /// Count found.
        found: usize,
    },
    /// A stored parameter is NaN or infinite.
    NonFiniteParam {
        /// Index in the parameter blob.
        index: usize,
    },
    /// A stored parameter is finite but invalid (negative variance, low > high).
    InvalidParam {
        /// Which array.
        what: &'static str,
        /// Index in the parameter blob.
        index: usize,
    },
    /// Zero-copy loading needs the weights 4-byte aligned in memory (and a
    /// little-endian target); use [`include_model!`](crate::include_model) or
    /// [`Policy::from_bytes_into`](crate::Policy::from_bytes_into).
    Misaligned,
    /// A caller buffer is too small.
    BufferTooSmall {
        /// Length needed.
        needed: usize,
        /// Length given.
        len: usize,
    },

    // ---- evaluation ----
    /// Observation of the wrong length.
    ObsLength {
        /// The model's observation dimension.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// Observation entry is NaN or infinite.
    ObsNonFinite {
        /// Index of the entry.
        index: usize,
    },
    /// Preference of the wrong length.
    PrefLength {
        /// The model's preference dimension.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// Preference with no entries or more than any model can have
    /// ([`MAX_PREF_DIM`](crate::limits::MAX_PREF_DIM)), found where no model
    /// is involved ([`Preference::new`](crate::Preference::new), the
    /// preference channel).
    PrefDimOutOfRange {
        /// Length given.
        found: usize,
        /// Most objectives a preference can have.
        max: usize,
    },
    /// Preference entry is NaN or infinite.
    PrefNonFinite {
        /// Index of the entry.
        index: usize,
    },
    /// Preference entry is negative.
    PrefNegative {
        /// Index of the entry.
        index: usize,
    },
    /// All preference entries are zero (or their sum underflows).
    PrefZero,
    /// Output buffer of the wrong length.
    OutputLength {
        /// Length needed.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// Noise buffer of the wrong length.
    NoiseLength {
        /// Length needed.
        expected: usize,
        /// Length given.
        found: usize,
    },
    /// A uniform noise value is outside [0, 1) or not finite.
    NoiseOutOfRange {
        /// Index of the value.
        index: usize,
    },
    /// A discrete-only call on a continuous policy, or the reverse.
    WrongActionKind,
    /// The network produced NaN or ±∞ (weights too large for f32).
    NonFiniteOutput {
        /// Index of the output.
        index: usize,
    },
}

impl fmt::Display for Error {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        use Error::*;
        match *self {
            Truncated { needed, len } => {
                write!(f, "model file truncated: needs {needed} bytes, has {len}")
            }
            TrailingBytes { expected, len } => write!(
                f,
                "model file has {} trailing bytes after the checksum ({expected} expected, {len} found)",
                len - expected.min(len)
            ),
            BadMagic => f.write_str("not a d3po model file (magic is not \"D3PO\")"),
            UnsupportedVersion { found, supported } => write!(
                f,
                "model format version {found} is not supported (this reader reads version {supported})"
            ),
            ReservedNotZero => f.write_str("model file reserved bits or padding are not zero"),
            ChecksumMismatch { stored, computed } => write!(
                f,
                "model file checksum mismatch: stored {stored:#010x}, computed {computed:#010x} (file corrupt)"
            ),
            HeaderMalformed => f.write_str("model header cannot be decoded"),
            HeaderTrailingBytes => f.write_str("model header has unused bytes"),
            DimOutOfRange { what, value, max } => {
                write!(f, "model {what} = {value} is out of range (1..={max})")
            }
            InvalidHeader { what } => write!(f, "invalid model header: {what}"),
            ObjectiveNames { found, expected } => write!(
                f,
                "model names {found} objectives but its preference dimension is {expected}"
            ),
            ParamCount { expected, found } => write!(
                f,
                "model holds {found} parameters, its header implies {expected}"
            ),
            NonFiniteParam { index } => write!(f, "model parameter {index} is NaN or infinite"),
            InvalidParam { what, index } => {
                write!(f, "model parameter {index} is invalid: {what}")
            }
            Misaligned => f.write_str(
                "model weights are not 4-byte aligned in memory (or the target is big-endian): \
                 use include_model! or Policy::from_bytes_into",
            ),
            BufferTooSmall { needed, len } => {
                write!(f, "buffer too small: needs {needed}, has {len}")
            }
            ObsLength { expected, found } => write!(
                f,
                "observation has {found} entries, the model expects {expected}"
            ),
            ObsNonFinite { index } => write!(f, "observation entry {index} is NaN or infinite"),
            PrefLength { expected, found } => write!(
                f,
                "preference has {found} entries, the model expects {expected}"
            ),
            PrefDimOutOfRange { found: 0, .. } => f.write_str("preference has no entries"),
            PrefDimOutOfRange { found, max } => write!(
                f,
                "preference has {found} entries, more than the {max} objectives a preference \
                 can have (d3po_infer::limits::MAX_PREF_DIM)"
            ),
            PrefNonFinite { index } => write!(f, "preference entry {index} is NaN or infinite"),
            PrefNegative { index } => write!(f, "preference entry {index} is negative"),
            PrefZero => f.write_str("preference is all zeros"),
            OutputLength { expected, found } => write!(
                f,
                "output buffer has {found} entries, the model writes {expected}"
            ),
            NoiseLength { expected, found } => {
                write!(f, "noise buffer has {found} entries, expected {expected}")
            }
            NoiseOutOfRange { index } => {
                write!(f, "noise entry {index} is not a uniform value in [0, 1)")
            }
            WrongActionKind => f.write_str("call does not match the model's action kind"),
            NonFiniteOutput { index } => {
                write!(f, "policy output {index} is NaN or infinite (f32 overflow)")
            }
        }
    }
}

impl core::error::Error for Error {}
