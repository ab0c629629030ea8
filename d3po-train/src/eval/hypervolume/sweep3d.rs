//! Exact 3-d hypervolume by the dimension sweep of Beume, Fonseca,
//! López-Ibáñez, Paquete and Vahrenhold, "On the complexity of computing the
//! hypervolume indicator", IEEE TEC 13(5), 2009 (after Fonseca, Paquete and
//! López-Ibáñez, CEC 2006): sweep the points in decreasing z, keep the 2-d
//! non-dominated staircase of their (x, y) projections in a balanced search
//! tree, and update its area incrementally. Every point is inserted once and
//! removed at most once: O(n log n).

use std::cmp::Ordering;
use std::collections::BTreeMap;

/// A positive finite f64 usable as a tree key (inputs are validated finite
/// and shifted to be > 0, so `total_cmp` agrees with `<`).
#[derive(Clone, Copy, Debug, PartialEq)]
struct Key(f64);
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        self.0.total_cmp(&other.0)
    }
}

/// The 2-d staircase: x → y of mutually non-dominated points, so y strictly
/// decreases as x increases. Reused across calls to keep its allocation.
#[derive(Default)]
pub(super) struct Staircase {
    steps: BTreeMap<Key, f64>,
    area: f64,
}

impl Staircase {
    fn clear(&mut self) {
        self.steps.clear();
        self.area = 0.0;
    }

    /// Adds (px, py); updates the dominated area (reference at the origin).
    fn insert(&mut self, px: f64, py: f64) {
        // Dominated if the first step at or right of px is at least as high
        // (it is the highest of those at or right of px).
        if let Some((_, &y)) = self.steps.range(Key(px)..).next()
            && y >= py
        {
            return;
        }
        // Height of the staircase just left of the next step right of px.
        let mut height = self
            .steps
            .range((
                std::ops::Bound::Excluded(Key(px)),
                std::ops::Bound::Unbounded,
            ))
            .next()
            .map_or(0.0, |(_, &y)| y);
        // Walk left from px: steps no higher than py are now dominated; each
        // strip (step x, cur_x] rises from its old height to py.
        let mut cur_x = px;
        let mut gained = 0.0;
        let mut met_higher_step = false;
        let mut remove_from: Option<Key> = None;
        for (&Key(x), &y) in self.steps.range(..=Key(px)).rev() {
            gained += (cur_x - x) * (py - height);
            if y > py {
                met_higher_step = true;
                break;
            }
            remove_from = Some(Key(x));
            height = y;
            cur_x = x;
        }
        if !met_higher_step {
            // The last strip reaches the reference (x = 0).
            gained += cur_x * (py - height);
        }
        if let Some(from) = remove_from {
            let doomed: Vec<Key> = self.steps.range(from..=Key(px)).map(|(k, _)| *k).collect();
            for k in doomed {
                self.steps.remove(&k);
            }
        }
        self.steps.insert(Key(px), py);
        self.area += gained;
    }
}

/// Volume dominated by `rows` (flat, 3 columns, reference at the origin, all
/// coordinates positive) **sorted by z descending**. Dominated rows may be
/// present: they add nothing.
pub(super) fn volume_sorted(rows: &[f64], stair: &mut Staircase) -> f64 {
    stair.clear();
    let mut volume = 0.0;
    let mut points = rows.chunks_exact(3).peekable();
    while let Some(p) = points.next() {
        stair.insert(p[0], p[1]);
        let next_z = points.peek().map_or(0.0, |q| q[2]);
        volume += stair.area * (p[2] - next_z);
    }
    volume
}
