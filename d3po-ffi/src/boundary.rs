//! What every exported function does at the C boundary: catch panics, turn
//! raw pointers into checked Rust references, and cast handles — the only
//! casts in the crate.

use std::ffi::{CStr, c_char};
use std::panic::{AssertUnwindSafe, catch_unwind};

use crate::result::d3po_result::{self, *};

/// Runs `body`, mapping `Err` to its code and a panic to `D3PO_PANIC`, so
/// that no unwind crosses into C.
pub(crate) fn guard(body: impl FnOnce() -> Result<(), d3po_result>) -> d3po_result {
    match catch_unwind(AssertUnwindSafe(body)) {
        Ok(Ok(())) => D3PO_OK,
        Ok(Err(code)) => code,
        Err(_) => D3PO_PANIC,
    }
}

/// Borrows `len` floats at `ptr`.
///
/// # Safety
/// `ptr`, if not NULL, must point to `len` initialised floats that stay valid
/// and unaliased by writers for the returned lifetime (the C caller's contract).
pub(crate) unsafe fn floats<'a>(ptr: *const f32, len: usize) -> Result<&'a [f32], d3po_result> {
    if ptr.is_null() {
        return Err(D3PO_NULL_POINTER);
    }
    if !ptr.is_aligned() {
        return Err(D3PO_MISALIGNED);
    }
    // SAFETY: non-NULL and aligned (checked above); length and validity are
    // the caller's contract documented on every function taking a buffer.
    Ok(unsafe { std::slice::from_raw_parts(ptr, len) })
}

/// Mutably borrows `len` floats at `ptr`.
///
/// # Safety
/// As [`floats`], and nothing else may access the buffer during the call.
pub(crate) unsafe fn floats_mut<'a>(
    ptr: *mut f32,
    len: usize,
) -> Result<&'a mut [f32], d3po_result> {
    if ptr.is_null() {
        return Err(D3PO_NULL_POINTER);
    }
    if !ptr.is_aligned() {
        return Err(D3PO_MISALIGNED);
    }
    // SAFETY: non-NULL and aligned (checked above); exclusive access for the
    // call is the caller's contract.
    Ok(unsafe { std::slice::from_raw_parts_mut(ptr, len) })
}

/// Reads a NUL-terminated UTF-8 string.
///
/// # Safety
/// `ptr`, if not NULL, must point to a NUL-terminated string valid for the call.
pub(crate) unsafe fn utf8<'a>(ptr: *const c_char) -> Result<&'a str, d3po_result> {
    if ptr.is_null() {
        return Err(D3PO_NULL_POINTER);
    }
    // SAFETY: non-NULL; NUL termination is the caller's contract.
    let s = unsafe { CStr::from_ptr(ptr) };
    s.to_str().map_err(|_| D3PO_INVALID_UTF8)
}

/// Writes `value` through an output pointer.
///
/// # Safety
/// `out`, if not NULL, must be valid for writing one `T`.
pub(crate) unsafe fn write_out<T>(out: *mut T, value: T) -> Result<(), d3po_result> {
    if out.is_null() {
        return Err(D3PO_NULL_POINTER);
    }
    if !out.is_aligned() {
        return Err(D3PO_MISALIGNED);
    }
    // SAFETY: non-NULL and aligned; validity is the caller's contract. `write`
    // does not drop the (possibly uninitialised) old value.
    unsafe { out.write(value) };
    Ok(())
}

/// Checks an output pointer before any work, so that a NULL output is
/// reported before side effects (e.g. a consumed update).
pub(crate) fn require<T>(out: *mut T) -> Result<(), d3po_result> {
    if out.is_null() {
        Err(D3PO_NULL_POINTER)
    } else if !out.is_aligned() {
        Err(D3PO_MISALIGNED)
    } else {
        Ok(())
    }
}

/// Ties a C handle type to the Rust value its pointers point to (the idea
/// of rustls-ffi's `Castable`). The handle type itself is an opaque,
/// never-constructed struct, so C sees only a pointer; every cast between it
/// and the Rust value is one of the functions below, typed by the handle, so
/// a `*mut d3po_pref_subscriber` can only become a `&mut PrefSubscriber`.
/// Each handle is a `Box` made by [`into_handle`] and released by
/// [`free_handle`].
pub(crate) trait Handle {
    /// The value behind the handle.
    type Rust;
}

/// Moves `value` to the heap and hands C an owning pointer to it.
pub(crate) fn into_handle<H: Handle>(value: H::Rust) -> *mut H {
    Box::into_raw(Box::new(value)).cast()
}

/// Frees a handle made by [`into_handle`]; NULL is a no-op.
///
/// # Safety
/// `ptr` must be NULL or come from [`into_handle`] for the same `H`, and not
/// have been freed.
pub(crate) unsafe fn free_handle<H: Handle>(ptr: *mut H) {
    if ptr.is_null() {
        return;
    }
    // Dropping a handle must not unwind into C either.
    let _ = catch_unwind(AssertUnwindSafe(|| {
        // SAFETY: from `into_handle::<H>`, i.e. Box::into_raw of an
        // `H::Rust`, and not yet freed, per contract.
        drop(unsafe { Box::from_raw(ptr.cast::<H::Rust>()) });
    }));
}

/// Borrows the value behind a handle.
///
/// # Safety
/// `ptr` must be NULL or a live handle from [`into_handle`] for the same `H`.
pub(crate) unsafe fn handle<'a, H: Handle>(ptr: *const H) -> Result<&'a H::Rust, d3po_result> {
    // SAFETY: NULL or a live `H::Rust` box, per contract; `as_ref` maps NULL to None.
    unsafe { ptr.cast::<H::Rust>().as_ref() }.ok_or(D3PO_NULL_POINTER)
}

/// Mutably borrows the value behind a handle.
///
/// # Safety
/// As [`handle`], and the handle must not be used elsewhere during the call.
pub(crate) unsafe fn handle_mut<'a, H: Handle>(
    ptr: *mut H,
) -> Result<&'a mut H::Rust, d3po_result> {
    // SAFETY: NULL or a live, exclusively used `H::Rust` box, per contract.
    unsafe { ptr.cast::<H::Rust>().as_mut() }.ok_or(D3PO_NULL_POINTER)
}
