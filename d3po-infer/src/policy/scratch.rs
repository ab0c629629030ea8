use crate::limits::{INPUT_CHUNK, MAX_HIDDEN_WIDTH};

/// Evaluation scratch space: 3328 bytes (3.25 KiB), asserted at compile time.
///
/// [`Policy::act`](crate::Policy::act) creates one on the stack per call;
/// zero-initialising it is part of that call's cost. A control loop that
/// keeps one (e.g. in a `static` cell or its controller struct) and calls
/// [`Policy::act_with`](crate::Policy::act_with) skips that work.
#[derive(Clone, Debug)]
pub struct Scratch {
    pub(crate) chunk: [f32; INPUT_CHUNK],
    /// The two hidden buffers, back to back: a flat array so that `new`
    /// zeroes it in place (`[[0.0; W]; 2]` was built as a temporary and
    /// copied at opt-level "s", 2 KiB more stack per `act`).
    pub(crate) hidden: [f32; 2 * MAX_HIDDEN_WIDTH],
    pub(crate) logits: [f32; MAX_HIDDEN_WIDTH],
}

impl Scratch {
    /// Zeroed scratch space (usable in `const` and `static` items).
    pub const fn new() -> Self {
        Scratch {
            chunk: [0.0; INPUT_CHUNK],
            hidden: [0.0; 2 * MAX_HIDDEN_WIDTH],
            logits: [0.0; MAX_HIDDEN_WIDTH],
        }
    }
}

// The size the docs state (here, in lib.rs and on `Policy`; README refers to
// them): changing a limit must come with updating those.
const _: () = assert!(
    core::mem::size_of::<Scratch>() == 3328,
    "Scratch changed size: update the size stated in the docs"
);

impl Default for Scratch {
    fn default() -> Self {
        Self::new()
    }
}
