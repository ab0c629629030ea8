//! The exact algorithms' work counter: a shared total that lets the caller
//! abort a computation that would run too long. The units (rows limited,
//! dominance comparisons, staircase steps visited) depend only on the input,
//! so whether a budget suffices is deterministic, never a wall-clock timeout.

use std::sync::atomic::{AtomicU64, Ordering};

/// The work budget was exhausted.
#[derive(Debug)]
pub(super) struct OverBudget;

/// Work allowed for one exact computation (shared by its threads).
pub(super) struct Budget {
    limit: Option<u64>,
    used: AtomicU64,
}

impl Budget {
    pub(super) fn new(limit: Option<u64>) -> Self {
        Budget {
            limit,
            used: AtomicU64::new(0),
        }
    }

    /// Work units spent so far.
    pub(super) fn used(&self) -> u64 {
        self.used.load(Ordering::Relaxed)
    }

    fn charge(&self, work: u64) -> Result<(), OverBudget> {
        let total = self.used.fetch_add(work, Ordering::Relaxed) + work;
        match self.limit {
            Some(limit) if total > limit => Err(OverBudget),
            _ => Ok(()),
        }
    }
}

/// Work is flushed to the shared counter in chunks to keep contention low.
const FLUSH_EVERY: u64 = 1 << 14;

/// One thread's view of a [`Budget`]: counts locally, flushes in chunks.
pub(super) struct Meter<'b> {
    budget: &'b Budget,
    pending: u64,
}

impl<'b> Meter<'b> {
    pub(super) fn new(budget: &'b Budget) -> Self {
        Meter { budget, pending: 0 }
    }

    #[inline]
    pub(super) fn charge(&mut self, work: u64) -> Result<(), OverBudget> {
        self.pending += work;
        if self.pending >= FLUSH_EVERY {
            self.flush()?;
        }
        Ok(())
    }

    /// Hands the local count to the budget (call once at the end).
    pub(super) fn flush(&mut self) -> Result<(), OverBudget> {
        let work = std::mem::take(&mut self.pending);
        self.budget.charge(work)
    }
}
