//! Compile-time limits. They bound the stack scratch space of
//! [`Policy`](crate::Policy) and the sizes a model file may declare; a file
//! beyond them is rejected by the reader with
//! [`Error::DimOutOfRange`](crate::Error::DimOutOfRange).

/// Widest hidden layer (and largest output layer). The [`Scratch`](crate::Scratch)
/// space holds two buffers of this many `f32` (2 KiB).
pub const MAX_HIDDEN_WIDTH: usize = 256;
/// Most hidden layers.
pub const MAX_HIDDEN_LAYERS: usize = 4;
/// Largest network input, observation + preference. No buffer of this size
/// exists (the first layer reads its input in chunks of [`INPUT_CHUNK`]).
pub const MAX_INPUT_DIM: usize = 4096;
/// Observation entries normalised at a time in the first layer.
pub const INPUT_CHUNK: usize = 64;
/// Most objectives (length of ω).
pub const MAX_PREF_DIM: usize = 16;
/// Largest continuous action dimension or number of discrete actions.
pub const MAX_ACTION_DIM: usize = MAX_HIDDEN_WIDTH;
/// Largest encoded header, in bytes.
pub const MAX_HEADER_LEN: usize = 4096;
/// Most parameters (f32 values) in one file: 16 Mi (64 MiB).
pub const MAX_PARAMS: usize = 1 << 24;
/// Largest model file, in bytes: the 16-byte preamble and the largest header,
/// padded to 16 bytes, then [`MAX_PARAMS`] `f32` and the CRC-32 (the layout
/// of docs/MODEL_FORMAT.md): 67 112 980 bytes. Readers of files compare it
/// with the file's size before reading and read at most one byte more, so a
/// huge file, a device or a pipe costs no more memory than a valid model.
pub const MAX_FILE_LEN: usize = (16 + MAX_HEADER_LEN).div_ceil(16) * 16 + 4 * MAX_PARAMS + 4;

#[cfg(test)]
mod tests {
    #[test]
    fn the_largest_file_is_the_largest_layout() {
        // By hand from the byte-layout table: 16 + H = 4112 is already a
        // multiple of 16, then 4 · 2²⁴ parameter bytes and 4 CRC bytes.
        assert_eq!(super::MAX_FILE_LEN, 4112 + 67_108_864 + 4);
    }
}
