//! Library identity and error messages.

use std::ffi::{c_char, c_int};

use crate::result::{UNKNOWN, d3po_result};

/// The library version, e.g. `"0.1.0"` (static string, never NULL).
#[unsafe(no_mangle)]
pub extern "C" fn d3po_version() -> *const c_char {
    concat!(env!("CARGO_PKG_VERSION"), "\0").as_ptr().cast()
}

/// A static English message for a `d3po_result` code (any int is accepted;
/// unknown codes get a generic message). Never NULL; do not free.
#[unsafe(no_mangle)]
pub extern "C" fn d3po_strerror(code: c_int) -> *const c_char {
    d3po_result::from_int(code)
        .map_or(UNKNOWN, d3po_result::message)
        .as_ptr()
}
