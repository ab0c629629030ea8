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
//! shrinks fast. Recursion bottoms out in the exact 4-d sweep
//! ([`super::sweep4d`], O(n²)) instead of WFG's 2-d base case, which saves
//! two whole levels: a 5-d front costs n 4-d sweeps. Worst case remains
//! exponential in d (as for every known exact algorithm).
//!
//! **The 5-d level** hands its limited sets to the 4-d sweep without the
//! sort and the Pareto filter of the other levels (they were most of the
//! time): limiting by p (`min(p, q)`) keeps every coordinate's order, so a
//! limited set gathered in the order of one coordinate, by a sort done once
//! per 5-d set, is already sorted for a sweep along it; only the rows beyond
//! p there tie, at p's value, and the sweep needs no order among ties. The
//! sweep drops dominated rows itself. Which coordinate the sweep runs along
//! is free (the volume does not depend on the coordinates' order): it is the
//! one in which the fewest rows reach beyond p, so that the tied first slab,
//! where the sweep has pruned nothing yet, is small (this alone took a 5-d
//! front of 500 points from 6.5 ms to 2.6 ms). The first row gathered that
//! reaches beyond p in the three other coordinates ends the set: every
//! later row is inside its box.
//!
//! The outer sum is split across threads when asked (each term is
//! independent); terms are added in index order so the value does not depend
//! on the thread count. The work counter of [`super::budget`] lets the
//! caller abort a computation that would run too long.

use super::budget::{Budget, Meter, OverBudget};
use super::rows::{box_volume, row, sort_nondominated};
use super::sweep4d::Sweep4d;
use crate::progress::{Progress, Ticker};

/// Name of the exact computation's stage in [`Progress`] reports (units:
/// top-level terms, one per point; later terms cost more).
pub const WFG_STAGE: &str = "exact hypervolume (WFG)";

/// Per-thread scratch: one buffer per recursion level, reused throughout.
struct Worker<'b> {
    levels: Vec<Vec<f64>>,
    /// Per level, a 5-d set's row orders (see [`Orders`]).
    orders: Vec<Orders>,
    limited: Vec<f64>,
    idx: Vec<usize>,
    sweep4d: Sweep4d,
    meter: Meter<'b>,
}

impl<'b> Worker<'b> {
    fn new(dim: usize, budget: &'b Budget) -> Self {
        Worker {
            levels: vec![Vec::new(); dim + 1],
            orders: (0..=dim).map(|_| Orders::default()).collect(),
            limited: Vec::new(),
            idx: Vec::new(),
            sweep4d: Sweep4d::default(),
            meter: Meter::new(budget),
        }
    }

    /// Hypervolume of `n` rows of `set` (`d ≥ 4` columns), which must be
    /// sorted by `rows::cmp_desc_last_first` and mutually non-dominated.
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
            (_, 4) => Ok(self
                .sweep4d
                .volume_sorted(set.as_chunks().0, &mut self.meter)?
                .0),
            (_, 5) => {
                let mut orders = std::mem::take(&mut self.orders[level]);
                orders.build(set, n);
                let total =
                    (0..n).try_fold(0.0, |t, i| Ok(t + self.slice_term_5d(set, i, &orders)?));
                self.orders[level] = orders;
                total
            }
            _ => (0..n).try_fold(0.0, |t, i| Ok(t + self.slice_term(set, d, i, level)?)),
        }
    }

    /// [`Self::slice_term`] of a 5-d set, whose limited set goes to the 4-d
    /// sweep as it is, with no sort and no quadratic filter per term (they
    /// were most of the time of a 5-d front): gathered in the order of one of
    /// the first four coordinates, descending, it is in the order the sweep
    /// needs with that coordinate as its fourth (limiting keeps the order;
    /// the volume does not depend on which coordinate is which), and the
    /// sweep skips dominated rows itself. The coordinate is the one in which
    /// the fewest rows reach past pᵢ: those all share pᵢ's value there after
    /// limiting, and the first slab of the sweep holds them.
    fn slice_term_5d(&mut self, set: &[f64], i: usize, orders: &Orders) -> Result<f64, OverBudget> {
        let p = row(set, 5, i);
        let inclusive = box_volume(&p[..4]);
        if i == 0 {
            return Ok(p[4] * inclusive);
        }
        let axis = (0..4).min_by_key(|&k| orders.position[i][k]).unwrap_or(3);
        // The other three coordinates, then the sweep's.
        let mut perm = [0, 1, 2, 3];
        perm[axis] = 3;
        perm[3] = axis;
        let head = perm.map(|k| p[k]);
        self.limited.clear();
        for &j in &orders.by[axis] {
            if j as usize >= i {
                continue;
            }
            let q = row(set, 5, j as usize);
            let limited = perm.map(|k| q[k].min(p[k]));
            self.limited.extend_from_slice(&limited);
            if limited[..3] == head[..3] {
                if limited[3] == head[3] {
                    // An earlier row covers p′: its exclusive part is empty.
                    return Ok(0.0);
                }
                // This row reaches past p′ in the other three coordinates:
                // every later one (lower in the sweep's) is inside its box.
                break;
            }
        }
        self.meter.charge(i as u64)?;
        let (covered, _) = self
            .sweep4d
            .volume_sorted(self.limited.as_chunks().0, &mut self.meter)?;
        Ok(p[4] * (inclusive - covered))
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
        self.meter.charge(i as u64)?;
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
            .meter
            .charge(work)
            .and_then(|()| self.volume(&child, m, d - 1, level + 1));
        self.levels[level + 1] = child;
        Ok(z * (inclusive - result?))
    }
}

/// Hypervolume of `n` sorted, non-dominated rows of dimension `d ≥ 5`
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
    let mut order = Orders::default();
    if d == 5 {
        order.build(set, n);
    }
    let order = &order;
    let term = move |worker: &mut Worker<'_>, i: usize| {
        if d == 5 {
            worker.slice_term_5d(set, i, order)
        } else {
            worker.slice_term(set, d, i, 0)
        }
    };
    let mut terms = vec![0.0; n];
    if threads == 1 {
        let mut worker = Worker::new(d, budget);
        for (i, t) in terms.iter_mut().enumerate() {
            *t = term(&mut worker, i)?;
            ticker.add(1);
        }
        worker.meter.flush()?;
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
                            out.push((i, term(&mut worker, i)?));
                            ticker.add(1);
                        }
                        worker.meter.flush()?;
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

/// The rows of a 5-d set in decreasing order of each of their first four
/// coordinates (ties in any order: the 4-d sweep does not mind), and each
/// row's position in each order.
#[derive(Default)]
struct Orders {
    by: [Vec<u32>; 4],
    position: Vec<[u32; 4]>,
}

impl Orders {
    fn build(&mut self, set: &[f64], n: usize) {
        self.position.clear();
        self.position.resize(n, [0; 4]);
        for (k, order) in self.by.iter_mut().enumerate() {
            order.clear();
            order.extend(0..n as u32);
            order.sort_unstable_by(|&a, &b| {
                row(set, 5, b as usize)[k].total_cmp(&row(set, 5, a as usize)[k])
            });
            for (pos, &j) in order.iter().enumerate() {
                self.position[j as usize][k] = pos as u32;
            }
        }
    }
}
