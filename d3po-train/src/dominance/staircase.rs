//! The 3-d Pareto filter's sweep structure: the 2-d non-dominated
//! "staircase" of the (y, z) projections of the points kept so far, in an
//! ordered map y → z. Along increasing y the z values strictly decrease, so
//! the first step at or right of `y` is the highest of all steps there: one
//! O(log n) look-up answers "is (y, z) weakly dominated?".

use std::cmp::Ordering;
use std::collections::BTreeMap;

use super::cmp_finite;

/// A finite f64 ordered by [`cmp_finite`] (so `-0.0` and `0.0` are one key).
#[derive(Clone, Copy, Debug)]
struct Key(f64);
impl PartialEq for Key {
    fn eq(&self, other: &Self) -> bool {
        self.cmp(other).is_eq()
    }
}
impl Eq for Key {}
impl PartialOrd for Key {
    fn partial_cmp(&self, other: &Self) -> Option<Ordering> {
        Some(self.cmp(other))
    }
}
impl Ord for Key {
    fn cmp(&self, other: &Self) -> Ordering {
        cmp_finite(self.0, other.0)
    }
}

/// Mutually non-dominated (y, z) pairs.
#[derive(Default)]
pub(super) struct Staircase {
    steps: BTreeMap<Key, f64>,
}

impl Staircase {
    /// Whether some step has y' ≥ y and z' ≥ z.
    pub(super) fn covers(&self, y: f64, z: f64) -> bool {
        self.steps
            .range(Key(y)..)
            .next()
            .is_some_and(|(_, &step_z)| step_z >= z)
    }

    /// Adds (y, z), which no step covers, and drops the steps it covers:
    /// those at or left of y no higher than z (walking left, z only grows).
    pub(super) fn insert(&mut self, y: f64, z: f64) {
        let covered: Vec<Key> = self
            .steps
            .range(..=Key(y))
            .rev()
            .take_while(|(_, step_z)| **step_z <= z)
            .map(|(k, _)| *k)
            .collect();
        for k in covered {
            self.steps.remove(&k);
        }
        self.steps.insert(Key(y), z);
    }
}
