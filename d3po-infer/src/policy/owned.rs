//! A policy that owns its weights (feature `alloc`), for hosts that load a
//! model at run time and keep it — the C ABI's handle, say — so that nothing
//! has to borrow from a buffer that lives beside it.

use alloc::boxed::Box;
use alloc::vec;

use super::Policy;
use crate::error::Error;
use crate::format::{Layout, ModelFile};

/// A checked model whose weights live in one heap allocation, made at load.
///
/// [`policy`](Self::policy) lends the evaluator: a [`Policy`] borrowing the
/// weights (a layout and a slice, so lending is free). Everything after
/// loading is as heap-free as [`Policy`] itself.
///
/// ```
/// use d3po_infer::{OwnedPolicy, Policy};
/// let bytes: &[u8] = include_bytes!("../../tests/data/example.d3po");
/// let owned = OwnedPolicy::from_bytes(bytes)?;   // any alignment; `bytes` may go now
/// let (obs, omega) = ([0.5f32; 29], [1.0f32; 9]);
/// let mut action = [0f32; 23];
/// owned.policy().act(&obs, &omega, &mut action)?;
///
/// // The same weights as a borrowed copy give the same action.
/// let mut storage = vec![0f32; owned.policy().layout().param_count()];
/// let mut expected = [0f32; 23];
/// Policy::from_bytes_into(bytes, &mut storage)?.act(&obs, &omega, &mut expected)?;
/// assert_eq!(action, expected);
/// # Ok::<(), d3po_infer::Error>(())
/// ```
#[derive(Clone, Debug)]
pub struct OwnedPolicy {
    layout: Layout,
    params: Box<[f32]>,
}

impl OwnedPolicy {
    /// Parses and checks a model file (any alignment) and copies its weights.
    pub fn from_bytes(bytes: &[u8]) -> Result<Self, Error> {
        let file = ModelFile::parse(bytes)?;
        let mut params = vec![0f32; file.layout.param_count()].into_boxed_slice();
        file.copy_params(&mut params)?;
        Ok(OwnedPolicy {
            layout: file.layout,
            params,
        })
    }

    /// The evaluator over the owned weights.
    pub fn policy(&self) -> Policy<'_> {
        Policy {
            layout: self.layout,
            params: &self.params,
        }
    }
}
