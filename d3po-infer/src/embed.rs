/// Bytes with 64-byte alignment, so that a model embedded with
/// [`include_model!`](crate::include_model) can be borrowed without a copy by
/// [`Policy::from_bytes`](crate::Policy::from_bytes) (its weights start at a
/// 16-byte boundary of the file).
#[repr(C, align(64))]
pub struct AlignedBytes<B: ?Sized>(pub B);

/// Embeds a model file at compile time, aligned for zero-copy loading.
///
/// Expands to a `&'static [u8]`:
///
/// ```
/// // Relative to this source file, as for `include_bytes!`.
/// static MODEL: &[u8] = d3po_infer::include_model!("../tests/data/example.d3po");
/// let policy = d3po_infer::Policy::from_bytes(MODEL)?;   // no copy: weights used in place
/// assert_eq!((policy.obs_dim(), policy.pref_dim(), policy.action_len()), (29, 9, 23));
/// # Ok::<(), d3po_infer::Error>(())
/// ```
#[macro_export]
macro_rules! include_model {
    ($path:expr) => {{
        static ALIGNED: &$crate::AlignedBytes<[u8]> = &$crate::AlignedBytes(*include_bytes!($path));
        &ALIGNED.0
    }};
}
