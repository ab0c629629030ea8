//! Exact hypervolume in any dimension by WFG: L. While, L. Bradstreet and
//! L. Barone, "A Fast Way of Calculating Exact Hypervolumes", IEEE TEC 16(1),
//! 2012.
//!
//! With the points sorted by their last objective in decreasing order
//! (z₁ ≥ z₂ ≥ …, reference at the origin), slicing along that objective and
//! summing by parts gives
//!
//! ```text
//! HV_d(S) = Σᵢ zᵢ · exclhv_{d−1}(pᵢ′, {p₁′, …, pᵢ₋₁′}),
//! exclhv(p, T) = Πⱼ pⱼ − HV(nds({min(p, q) : q ∈ T}))
//! ```
//!
//! where `′` drops the last coordinate and `nds` keeps the non-dominated
//! rows. WFG's key observation is that the *limited* set `min(p, q)` is
//! usually far smaller after `nds` than the original set, so the recursion
//! shrinks fast. Recursion bottoms out in the exact 3-d sweep
//! ([`super::sweep3d`], O(n log n)) instead of WFG's 2-d base case, which
//! saves a whole level. Worst case remains exponential in d (as for every
//! known exact algorithm).
//!
//! The outer sum is split across threads when asked (each term is
//! independent); terms are added in index order so the value does not depend
//! on the thread count. A shared work counter (rows limited plus dominance
//! comparisons) lets the caller abort a computation that would run too long;
//! the counter's final total is a property of the input, so whether a budget
//! suffices is deterministic.

use std::sync::atomic::{AtomicU64, Ordering};

use super::rows::{box_volume, row, sort_nondominated};
use super::sweep2d::area_sorted;
use super::sweep3d::{Staircase, volume_sorted};
use crate::progress::{Progress, Ticker};

/// Name of the exact computation's stage in [`Progress`] reports (units:
/// top-level terms, one per point; later terms cost more).
pub const WFG_STAGE: &str = "exact hypervolume (WFG)";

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

/// Per-thread scratch: one buffer per recursion level, reused throughout.
struct Worker<'b> {
    levels: Vec<Vec<f64>>,
    limited: Vec<f64>,
    idx: Vec<usize>,
    stair: Staircase,
    budget: &'b Budget,
    pending: u64,
}

impl<'b> Worker<'b> {
    fn new(dim: usize, budget: &'b Budget) -> Self {
        Worker {
            levels: vec![Vec::new(); dim + 1],
            limited: Vec::new(),
            idx: Vec::new(),
            stair: Staircase::default(),
            budget,
            pending: 0,
        }
    }

    fn charge(&mut self, work: u64) -> Result<(), OverBudget> {
        self.pending += work;
        if self.pending >= FLUSH_EVERY {
            self.flush()?;
        }
        Ok(())
    }

    fn flush(&mut self) -> Result<(), OverBudget> {
        let work = std::mem::take(&mut self.pending);
        self.budget.charge(work)
    }

    /// Hypervolume of `n` rows of `set` (`d` columns), which must be sorted by
    /// `rows::cmp_desc_last_first` and mutually non-dominated.
    fn volume(&mut self, set: &[f64], n: usize, d: usize, level: usize) -> Result<f64, OverBudget> {
        match (n, d) {
            (0, _) => Ok(0.0),
            (1, _) => Ok(box_volume(set)),
            (2, _) => {
                // Inclusion–exclusion is cheaper than any sweep here.
                let (a, b) = (row(set, d, 0), row(set, d, 1));
                let both: f64 = a.iter().zip(b).map(|(x, y)| x.min(*y)).product();
                Ok(box_volume(a) + box_volume(b) - both)
            }
            (_, 2) => Ok(area_sorted(set)),
            (_, 3) => {
                self.charge(n as u64)?;
                Ok(volume_sorted(set, &mut self.stair))
            }
            _ => {
                let mut total = 0.0;
                for i in 0..n {
                    total += self.slice_term(set, d, i, level)?;
                }
                Ok(total)
            }
        }
    }

    /// `zᵢ · exclhv(pᵢ′, {p₁′ … pᵢ₋₁′})` for row `i` of a sorted set.
    fn slice_term(
        &mut self,
        set: &[f64],
        d: usize,
        i: usize,
        level: usize,
    ) -> Result<f64, OverBudget> {
        let p = row(set, d, i);
        let (head, z) = (&p[..d - 1], p[d - 1]);
        let inclusive = box_volume(head);
        if i == 0 {
            return Ok(z * inclusive);
        }
        self.limited.clear();
        for q in set[..i * d].chunks_exact(d) {
            let mut covers = true;
            for (&qk, &pk) in q.iter().zip(head) {
                covers &= qk >= pk;
                self.limited.push(qk.min(pk));
            }
            if covers {
                // An earlier row covers p′: its exclusive part is empty.
                return Ok(0.0);
            }
        }
        self.charge(i as u64)?;
        let mut child = std::mem::take(&mut self.levels[level + 1]);
        let mut work = 0;
        let m = sort_nondominated(
            &self.limited,
            i,
            d - 1,
            &mut self.idx,
            &mut child,
            &mut work,
        );
        let result = self
            .charge(work)
            .and_then(|()| self.volume(&child, m, d - 1, level + 1));
        self.levels[level + 1] = child;
        Ok(z * (inclusive - result?))
    }
}

/// Hypervolume of `n` sorted, non-dominated rows of dimension `d ≥ 4`
/// (reference at the origin), using up to `threads` threads.
pub(super) fn volume(
    set: &[f64],
    n: usize,
    d: usize,
    threads: usize,
    budget: &Budget,
    progress: &dyn Progress,
) -> Result<f64, OverBudget> {
    let threads = threads.clamp(1, n.max(1));
    let ticker = Ticker::start(progress, WFG_STAGE, n as u64);
    let mut terms = vec![0.0; n];
    if threads == 1 {
        let mut worker = Worker::new(d, budget);
        for (i, t) in terms.iter_mut().enumerate() {
            *t = worker.slice_term(set, d, i, 0)?;
            ticker.add(1);
        }
        worker.flush()?;
    } else {
        // Interleave indices: later rows have larger limited sets, so
        // round-robin balances the load.
        let results: Vec<Result<Vec<(usize, f64)>, OverBudget>> = std::thread::scope(|s| {
            let handles: Vec<_> = (0..threads)
                .map(|t| {
                    let ticker = &ticker;
                    s.spawn(move || {
                        let mut worker = Worker::new(d, budget);
                        let mut out = Vec::new();
                        for i in (t..n).step_by(threads) {
                            out.push((i, worker.slice_term(set, d, i, 0)?));
                            ticker.add(1);
                        }
                        worker.flush()?;
                        Ok(out)
                    })
                })
                .collect();
            handles
                .into_iter()
                .map(|h| h.join().unwrap_or_else(|e| std::panic::resume_unwind(e)))
                .collect()
        });
        for r in results {
            for (i, t) in r? {
                terms[i] = t;
            }
        }
    }
    ticker.finish();
    Ok(terms.iter().sum())
}
