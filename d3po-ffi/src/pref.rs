//! Preference channel handles: a subscriber for controllers, a publisher for tools.

use std::ffi::c_char;
use std::sync::Once;

use d3po_infer::Preference;
use d3po_infer::ipc::{PrefPublisher, PrefSubscriber, PrefUpdate};

use crate::boundary::{
    Handle, floats, free_handle, guard, handle_mut, into_handle, require, utf8, write_out,
};
use crate::policy::d3po_policy;
use crate::result::d3po_result;

/// Subscriber to a preference service (opaque). Not thread-safe: poll from
/// the thread that opened it.
#[allow(non_camel_case_types)]
pub struct d3po_pref_subscriber {
    _opaque: [u8; 0],
}

impl Handle for d3po_pref_subscriber {
    type Rust = PrefSubscriber;
}

/// Publisher to a preference service (opaque); one live publisher per service.
#[allow(non_camel_case_types)]
pub struct d3po_pref_publisher {
    _opaque: [u8; 0],
}

impl Handle for d3po_pref_publisher {
    type Rust = PrefPublisher;
}

/// iceoryx2 logs warnings (e.g. "no config file") to stderr by default; a
/// library should stay quiet unless asked: errors only, unless `IOX2_LOG_LEVEL`
/// is set.
fn quiet_iceoryx2() {
    static ONCE: Once = Once::new();
    ONCE.call_once(d3po_infer::ipc::log_errors_only);
}

/// Opens (or creates) the preference service `name` (NUL-terminated UTF-8)
/// for reading. Works whether or not a publisher exists yet. Installs no
/// signal handlers. Free with `d3po_pref_subscriber_free`.
///
/// # Safety
/// `name` must be a NUL-terminated string; `out` must be valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_pref_subscriber_open(
    name: *const c_char,
    out: *mut *mut d3po_pref_subscriber,
) -> d3po_result {
    guard(|| {
        require(out)?;
        // SAFETY: NULL or NUL-terminated, per contract.
        let name = unsafe { utf8(name) }?;
        quiet_iceoryx2();
        let inner = PrefSubscriber::open(name)?;
        // SAFETY: checked by `require`; writable per contract.
        unsafe { write_out(out, into_handle::<d3po_pref_subscriber>(inner)) }
    })
}

/// Frees a subscriber. NULL is a no-op.
///
/// # Safety
/// `sub` must be NULL or a handle from `d3po_pref_subscriber_open` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_pref_subscriber_free(sub: *mut d3po_pref_subscriber) {
    // SAFETY: NULL or a live handle from `into_handle`, per contract.
    unsafe { free_handle(sub) }
}

/// Applies the newest published preference, if any, to `policy`. Non-blocking,
/// no syscalls: call it every control tick.
///
/// On `D3PO_OK`, `*changed` (if not NULL) says whether ω changed and `*seq`
/// (if not NULL) receives the sequence number in force on `policy`.
/// A new update that is invalid, or has the wrong dimension for `policy`,
/// returns its error code once (`D3PO_PREF_*`) and leaves the previous ω in
/// force; later polls report "unchanged" until the next update.
///
/// # Safety
/// `sub` and `policy` must be NULL or live handles not used concurrently;
/// `changed`/`seq` must be NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_pref_poll(
    sub: *mut d3po_pref_subscriber,
    policy: *mut d3po_policy,
    changed: *mut bool,
    seq: *mut u64,
) -> d3po_result {
    guard(|| {
        // SAFETY: per contract (NULL or live, exclusively used handles).
        let (sub, policy) = unsafe { (handle_mut(sub)?, handle_mut(policy)?) };
        // Check optional outputs before consuming the update.
        if !changed.is_null() {
            require(changed)?;
        }
        if !seq.is_null() {
            require(seq)?;
        }
        let did_change = match sub.poll() {
            PrefUpdate::Unchanged => false,
            PrefUpdate::Changed { seq, pref } => {
                policy.pref = Preference::for_dim(pref.as_slice(), policy.policy().pref_dim())?;
                policy.applied_seq = seq;
                true
            }
            PrefUpdate::Rejected { error, .. } => return Err(error.into()),
        };
        if !changed.is_null() {
            // SAFETY: non-NULL and aligned (checked above); writable per contract.
            unsafe { write_out(changed, did_change) }?;
        }
        if !seq.is_null() {
            // SAFETY: as above.
            unsafe { write_out(seq, policy.applied_seq) }?;
        }
        Ok(())
    })
}

/// Opens (or creates) the preference service `name` for writing. Fails with
/// `D3PO_IPC_PUBLISHER_BUSY` while another live publisher holds it; a
/// crashed one is cleaned up first. Free with `d3po_pref_publisher_free`.
///
/// # Safety
/// `name` must be a NUL-terminated string; `out` must be valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_pref_publisher_open(
    name: *const c_char,
    out: *mut *mut d3po_pref_publisher,
) -> d3po_result {
    guard(|| {
        require(out)?;
        // SAFETY: NULL or NUL-terminated, per contract.
        let name = unsafe { utf8(name) }?;
        quiet_iceoryx2();
        let inner = PrefPublisher::open(name)?;
        // SAFETY: checked by `require`; writable per contract.
        unsafe { write_out(out, into_handle::<d3po_pref_publisher>(inner)) }
    })
}

/// Publishes `len` preference weights (checked: finite, non-negative, not all
/// zero; normalised). On success `*seq` (if not NULL) receives its sequence
/// number. The channel does not know the controllers' dimension: a controller
/// whose model has another one rejects the update with `D3PO_PREF_LENGTH`.
///
/// # Safety
/// `publisher` must be NULL or a live handle; `pref` must point to `len`
/// floats; `seq` must be NULL or valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_pref_publish(
    publisher: *mut d3po_pref_publisher,
    pref: *const f32,
    len: usize,
    seq: *mut u64,
) -> d3po_result {
    guard(|| {
        // SAFETY: per contract.
        let p = unsafe { handle_mut(publisher) }?;
        // SAFETY: NULL or `len` floats, per contract.
        let raw = unsafe { floats(pref, len) }?;
        if !seq.is_null() {
            require(seq)?;
        }
        let n = p.publish(raw)?;
        if !seq.is_null() {
            // SAFETY: non-NULL and aligned (checked above); writable per contract.
            unsafe { write_out(seq, n) }?;
        }
        Ok(())
    })
}

/// Frees a publisher (the published value stays readable while any
/// subscriber holds the service). NULL is a no-op.
///
/// # Safety
/// `publisher` must be NULL or a handle from `d3po_pref_publisher_open` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_pref_publisher_free(publisher: *mut d3po_pref_publisher) {
    // SAFETY: NULL or a live handle from `into_handle`, per contract.
    unsafe { free_handle(publisher) }
}
