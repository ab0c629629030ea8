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
