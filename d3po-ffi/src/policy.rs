//! The policy handle: a loaded model, its current preference and scratch space.

use std::ffi::c_char;

use d3po_infer::{OwnedPolicy, Policy, Preference, Scratch};

use crate::boundary::{
    Handle, floats, floats_mut, free_handle, guard, handle, handle_mut, into_handle, require, utf8,
    write_out,
};
use crate::result::d3po_result::{self, *};

/// A loaded policy (opaque). Owns an aligned copy of the model's weights,
/// the preference ω in force (uniform after loading) and the evaluation
/// scratch space, so `d3po_policy_act` neither allocates nor re-checks ω.
///
/// Not thread-safe: use one handle per thread (load the model once per
/// thread), or serialise calls on a shared one.
#[allow(non_camel_case_types)]
pub struct d3po_policy {
    _opaque: [u8; 0],
}

impl Handle for d3po_policy {
    type Rust = LoadedPolicy;
}

/// What a `d3po_policy` points to.
pub(crate) struct LoadedPolicy {
    model: OwnedPolicy,
    pub(crate) pref: Preference,
    /// Sequence number of the channel update in force (0: set locally).
    pub(crate) applied_seq: u64,
    scratch: Scratch,
}

impl LoadedPolicy {
    fn from_bytes(bytes: &[u8]) -> Result<Self, d3po_result> {
        let model = OwnedPolicy::from_bytes(bytes)?;
        let uniform = [1.0f32; d3po_infer::limits::MAX_PREF_DIM];
        let pref = Preference::new(&uniform[..model.policy().pref_dim()])?;
        Ok(LoadedPolicy {
            model,
            pref,
            applied_seq: 0,
            scratch: Scratch::new(),
        })
    }

    pub(crate) fn policy(&self) -> Policy<'_> {
        self.model.policy()
    }
}

/// Loads a model from `len` bytes at `bytes` (copied: the buffer may be freed
/// afterwards; any alignment). On success writes a new handle to `*out`;
/// free it with `d3po_policy_free`.
///
/// # Safety
/// `bytes` must point to `len` readable bytes; `out` must be valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_load(
    bytes: *const u8,
    len: usize,
    out: *mut *mut d3po_policy,
) -> d3po_result {
    guard(|| {
        require(out)?;
        if bytes.is_null() {
            return Err(D3PO_NULL_POINTER);
        }
        // SAFETY: non-NULL; `len` readable bytes is the caller's contract.
        let bytes = unsafe { std::slice::from_raw_parts(bytes, len) };
        let policy = LoadedPolicy::from_bytes(bytes)?;
        // SAFETY: `out` checked by `require`; valid for writes per contract.
        unsafe { write_out(out, into_handle::<d3po_policy>(policy)) }
    })
}

/// Loads a model file from `path` (NUL-terminated UTF-8). As `d3po_policy_load`.
/// A file larger than the format allows (67112980 bytes) is refused with
/// `D3PO_MODEL_TOO_LARGE` before it is read (a device or a pipe, which have
/// no size, after reading one byte past the limit).
///
/// # Safety
/// `path` must be a NUL-terminated string; `out` must be valid for writing a pointer.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_load_path(
    path: *const c_char,
    out: *mut *mut d3po_policy,
) -> d3po_result {
    guard(|| {
        require(out)?;
        // SAFETY: NULL or a NUL-terminated string, per contract.
        let path = unsafe { utf8(path) }?;
        let bytes = read_bounded(path)?;
        let policy = LoadedPolicy::from_bytes(&bytes)?;
        // SAFETY: `out` checked by `require`; valid for writes per contract.
        unsafe { write_out(out, into_handle::<d3po_policy>(policy)) }
    })
}

/// The file at `path`, or `D3PO_MODEL_TOO_LARGE` if it is longer than any
/// model file can be: its size is checked first, and at most one byte past
/// the limit is read, so `/dev/zero` or a pipe costs no more than a model.
fn read_bounded(path: &str) -> Result<Vec<u8>, d3po_result> {
    use std::io::Read as _;
    let limit = d3po_infer::limits::MAX_FILE_LEN as u64;
    let file = std::fs::File::open(path).map_err(|_| D3PO_IO)?;
    let size = file.metadata().map_err(|_| D3PO_IO)?.len();
    if size > limit {
        return Err(D3PO_MODEL_TOO_LARGE);
    }
    let mut bytes = Vec::with_capacity(size as usize);
    file.take(limit + 1)
        .read_to_end(&mut bytes)
        .map_err(|_| D3PO_IO)?;
    if bytes.len() as u64 > limit {
        return Err(D3PO_MODEL_TOO_LARGE);
    }
    Ok(bytes)
}

/// Frees a policy handle. NULL is a no-op.
///
/// # Safety
/// `policy` must be NULL or a handle from `d3po_policy_load*` not yet freed.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_free(policy: *mut d3po_policy) {
    // SAFETY: NULL or a live handle from `into_handle`, per contract.
    unsafe { free_handle(policy) }
}

/// Writes the observation dimension to `*out`.
///
/// # Safety
/// `policy` must be NULL or a live handle; `out` must be valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_obs_dim(
    policy: *const d3po_policy,
    out: *mut usize,
) -> d3po_result {
    // SAFETY: per contract (NULL or live handle; `out` writable or NULL).
    guard(|| unsafe { write_out(out, handle(policy)?.policy().obs_dim()) })
}

/// Writes the preference dimension (number of objectives) to `*out`.
///
/// # Safety
/// `policy` must be NULL or a live handle; `out` must be valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_pref_dim(
    policy: *const d3po_policy,
    out: *mut usize,
) -> d3po_result {
    // SAFETY: per contract (NULL or live handle; `out` writable or NULL).
    guard(|| unsafe { write_out(out, handle(policy)?.policy().pref_dim()) })
}

/// Writes the length of the action buffer `d3po_policy_act` fills to `*out`
/// (the action dimension; 1 for a discrete model, the index as a float).
///
/// # Safety
/// `policy` must be NULL or a live handle; `out` must be valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_action_len(
    policy: *const d3po_policy,
    out: *mut usize,
) -> d3po_result {
    // SAFETY: per contract (NULL or live handle; `out` writable or NULL).
    guard(|| unsafe { write_out(out, handle(policy)?.policy().action_len()) })
}

/// Sets the preference ω (`len` must equal the preference dimension; entries
/// finite, non-negative, not all zero; normalised to sum 1). On error the
/// previous preference stays in force.
///
/// # Safety
/// `policy` must be NULL or a live handle; `pref` must point to `len` floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_set_preference(
    policy: *mut d3po_policy,
    pref: *const f32,
    len: usize,
) -> d3po_result {
    guard(|| {
        // SAFETY: per contract (NULL or live handle, used only by this call).
        let p = unsafe { handle_mut(policy) }?;
        // SAFETY: NULL or `len` floats, per contract.
        let raw = unsafe { floats(pref, len) }?;
        p.pref = Preference::for_dim(raw, p.policy().pref_dim())?;
        p.applied_seq = 0;
        Ok(())
    })
}

/// Copies the normalised preference in force into `out` (`len` must equal
/// the preference dimension).
///
/// # Safety
/// `policy` must be NULL or a live handle; `out` must point to `len` writable floats.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_get_preference(
    policy: *const d3po_policy,
    out: *mut f32,
    len: usize,
) -> d3po_result {
    guard(|| {
        // SAFETY: per contract.
        let p = unsafe { handle(policy) }?;
        // SAFETY: NULL or `len` writable floats, per contract.
        let out = unsafe { floats_mut(out, len) }?;
        let pref = p.pref.as_slice();
        if out.len() != pref.len() {
            return Err(D3PO_OUTPUT_LENGTH);
        }
        out.copy_from_slice(pref);
        Ok(())
    })
}

/// Writes the sequence number of the preference-channel update in force
/// (0 if ω was set locally or never changed) to `*out`.
///
/// # Safety
/// `policy` must be NULL or a live handle; `out` must be valid for writing.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_preference_seq(
    policy: *const d3po_policy,
    out: *mut u64,
) -> d3po_result {
    // SAFETY: per contract (NULL or live handle; `out` writable or NULL).
    guard(|| unsafe { write_out(out, handle(policy)?.applied_seq) })
}

/// Deterministic action for `obs` under the preference in force, written to
/// `out` (`out_len` = `d3po_policy_action_len`). `obs_len` must equal the
/// observation dimension. No allocation; `out` is untouched on error.
///
/// # Safety
/// `policy` must be NULL or a live handle not used concurrently; `obs` must
/// point to `obs_len` floats and `out` to `out_len` writable floats; the two
/// buffers must not overlap.
#[unsafe(no_mangle)]
pub unsafe extern "C" fn d3po_policy_act(
    policy: *mut d3po_policy,
    obs: *const f32,
    obs_len: usize,
    out: *mut f32,
    out_len: usize,
) -> d3po_result {
    guard(|| {
        // SAFETY: per contract (NULL or live handle, used only by this call).
        let p = unsafe { handle_mut(policy) }?;
        // SAFETY: NULL or `obs_len` floats, per contract.
        let obs = unsafe { floats(obs, obs_len) }?;
        // SAFETY: NULL or `out_len` writable floats, per contract.
        let out = unsafe { floats_mut(out, out_len) }?;
        p.model
            .policy()
            .act_with(&mut p.scratch, obs, &p.pref, out)?;
        Ok(())
    })
}
