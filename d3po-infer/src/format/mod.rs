//! The `.d3po` model file: see `docs/MODEL_FORMAT.md` for the byte layout.
//!
//! ```text
//! 0   "D3PO"            magic
//! 4   u16 LE            format version (1)
//! 6   u16 LE            reserved, 0
//! 8   u32 LE            header length H (postcard bytes)
//! 12  u32 LE            parameter count P (f32 values)
//! 16  H bytes           header (postcard), then zero padding to a 16-byte boundary
//! W   4·P bytes         parameters, little-endian f32, in `Layout` order
//! W+4P u32 LE           CRC-32 (IEEE) of every byte before it
//! ```
mod checksum;
mod header;
mod layout;
mod read;
mod write;

pub use checksum::crc32;
pub use header::{ActionSpace, Activation, Header, Squash};
pub use layout::Layout;
pub use read::ModelFile;
pub use write::{encoded_len, write_model};

/// First four bytes of every model file.
pub const MAGIC: [u8; 4] = *b"D3PO";
/// The format version this crate reads and writes.
pub const FORMAT_VERSION: u16 = 1;
/// Bytes before the header.
pub const PREAMBLE_LEN: usize = 16;
/// The parameter blob starts at a multiple of this offset.
pub const PARAM_ALIGN: usize = 16;
/// Bytes of the trailing checksum.
pub const CHECKSUM_LEN: usize = 4;

/// Offset of the parameter blob for a header of `header_len` bytes.
pub(crate) const fn param_offset(header_len: usize) -> usize {
    (PREAMBLE_LEN + header_len).div_ceil(PARAM_ALIGN) * PARAM_ALIGN
}
