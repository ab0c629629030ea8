//! The 2-d staircase that the 3-d and 4-d sweeps maintain, indexed by rank
//! instead of by a search tree.
//!
//! A dimension sweep keeps the 2-d non-dominated set of the (x, y)
//! projections seen so far and needs two operations on it: "which step is
//! the first at or right of x?" (to tell whether a new point is covered, and
//! the height of the staircase there) and "walk left from there" (the steps
//! a new point covers are contiguous just left of it). Beume et al.'s sweep
//! (IEEE TEC 13(5), 2009) answers the first with a balanced tree; HV3D+
//! (Guerreiro & Fonseca, IEEE TEC 22(3), 2018) precomputes it. Here every
//! point gets its rank in the x order once, before the sweep, and the steps
//! live in a doubly linked list over ranks with a 64-ary bit tree beside it
//! ([`RankSet`]): the first step at or after a rank is two or three
//! `trailing_zeros` away (⌈log₆₄ n⌉ words), the walk follows `prev` links, and
//! nothing is allocated during the sweep.
//!
//! Invariant: along the list (increasing rank) x does not decrease and y
//! strictly decreases; the list is bracketed by a head sentinel at x = 0 with
//! y = +∞ (the walk's wall, and the strip that reaches the reference) and a
//! tail sentinel with y = 0 (the height right of every step). Ranks must
//! order x, ties by y ascending (so of two tied points the covered one is on
//! the left, where the walk finds it), one rank per point.

/// Subset of `0..len` with "first member at or after r" in ⌈log₆₄ len⌉ word
/// operations: level 0 holds one bit per rank, level k+1 one bit per
/// non-zero word of level k; the top level is a single word.
#[derive(Default)]
pub(super) struct RankSet {
    levels: Vec<Vec<u64>>,
}

impl RankSet {
    /// Empties the set and sizes it for ranks `0..len`, keeping allocations.
    pub(super) fn reset(&mut self, len: usize) {
        let mut words = len.div_ceil(64).max(1);
        let mut depth = 0;
        loop {
            if self.levels.len() == depth {
                self.levels.push(Vec::new());
            }
            let level = &mut self.levels[depth];
            level.clear();
            level.resize(words, 0);
            depth += 1;
            if words == 1 {
                break;
            }
            words = words.div_ceil(64);
        }
        self.levels.truncate(depth);
    }

    pub(super) fn insert(&mut self, mut r: usize) {
        for level in &mut self.levels {
            let (w, bit) = (r >> 6, 1u64 << (r & 63));
            let was = level[w];
            level[w] = was | bit;
            if was != 0 {
                // The word was already marked above.
                return;
            }
            r = w;
        }
    }

    pub(super) fn remove(&mut self, mut r: usize) {
        for level in &mut self.levels {
            let w = r >> 6;
            level[w] &= !(1u64 << (r & 63));
            if level[w] != 0 {
                return;
            }
            r = w;
        }
    }

    /// The smallest member `≥ r`.
    pub(super) fn first_at_or_after(&self, r: usize) -> Option<usize> {
        let mut depth = 0;
        let mut r = r;
        // Up: the first level where a word holds a member at or after r.
        loop {
            let level = self.levels.get(depth)?;
            let w = r >> 6;
            let bits = level.get(w)? & (!0u64 << (r & 63));
            if bits != 0 {
                r = (w << 6) | bits.trailing_zeros() as usize;
                break;
            }
            r = w + 1;
            depth += 1;
        }
        // Down: the lowest member under that word.
        while depth > 0 {
            depth -= 1;
            r = (r << 6) | self.levels[depth][r].trailing_zeros() as usize;
        }
        Some(r)
    }
}

/// The staircase over ranks `0..len` (see the module docs) and the area it
/// dominates (reference at the origin).
#[derive(Default)]
pub(super) struct Staircase {
    present: RankSet,
    /// x, y, prev, next by rank; `len` is the head, `len + 1` the tail.
    x: Vec<f64>,
    y: Vec<f64>,
    prev: Vec<u32>,
    next: Vec<u32>,
    len: usize,
    /// Area of the union of the steps' boxes.
    pub(super) area: f64,
}

impl Staircase {
    /// Empties the staircase and sizes it for ranks `0..len`.
    pub(super) fn reset(&mut self, len: usize) {
        assert!(
            len < u32::MAX as usize - 1,
            "too many points for a staircase"
        );
        self.len = len;
        self.present.reset(len);
        for v in [&mut self.x, &mut self.y] {
            v.clear();
            v.resize(len + 2, 0.0);
        }
        self.prev.clear();
        self.prev.resize(len + 2, 0);
        self.next.clear();
        self.next.resize(len + 2, 0);
        self.y[len] = f64::INFINITY;
        self.link(len, len + 1);
        self.area = 0.0;
    }

    #[inline]
    fn link(&mut self, a: usize, b: usize) {
        self.next[a] = b as u32;
        self.prev[b] = a as u32;
    }

    /// Adds the step (x, y) at `rank`; returns the area it adds (0 if the
    /// staircase already covers it).
    #[inline]
    pub(super) fn insert(&mut self, rank: usize, x: f64, y: f64) -> f64 {
        let tail = self.len + 1;
        let right = self.present.first_at_or_after(rank).unwrap_or(tail);
        // The first step right of the rank is the highest there.
        if self.y[right] >= y {
            return 0.0;
        }
        let mut cur = self.prev[right] as usize;
        // Walk left: each strip (step x, cur_x] rises from its old height to
        // y; steps no higher than y are covered and leave. The head (y = +∞,
        // x = 0) always stops the walk, its strip reaching the reference.
        let mut height = self.y[right];
        let mut cur_x = x;
        let mut gained = 0.0;
        loop {
            let step_x = self.x[cur];
            gained += (cur_x - step_x) * (y - height);
            if self.y[cur] > y {
                break;
            }
            self.present.remove(cur);
            height = self.y[cur];
            cur_x = step_x;
            cur = self.prev[cur] as usize;
        }
        self.link(cur, rank);
        self.link(rank, right);
        self.x[rank] = x;
        self.y[rank] = y;
        self.present.insert(rank);
        self.area += gained;
        gained
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::seq::SliceRandom;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn rank_set_finds_the_next_member_across_levels() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        for len in [1, 63, 64, 65, 4095, 4096, 4097, 300_000] {
            let mut set = RankSet::default();
            set.reset(len);
            let mut members = vec![false; len];
            for _ in 0..(len / 3).max(2) {
                let r = rng.random_range(0..len);
                if rng.random_bool(0.7) {
                    set.insert(r);
                    members[r] = true;
                } else {
                    set.remove(r);
                    members[r] = false;
                }
            }
            for _ in 0..200 {
                let r = rng.random_range(0..len);
                let want = (r..len).find(|&i| members[i]);
                assert_eq!(set.first_at_or_after(r), want, "len {len}, from {r}");
            }
        }
    }

    /// Area of the union of boxes [0, p] by brute force over the x breaks.
    fn union_area(points: &[(f64, f64)]) -> f64 {
        let mut xs: Vec<f64> = points.iter().map(|p| p.0).collect();
        xs.push(0.0);
        xs.sort_by(f64::total_cmp);
        xs.dedup();
        xs.windows(2)
            .map(|w| {
                let h = points
                    .iter()
                    .filter(|p| p.0 >= w[1])
                    .map(|p| p.1)
                    .fold(0.0, f64::max);
                (w[1] - w[0]) * h
            })
            .sum()
    }

    #[test]
    fn area_matches_brute_force_with_ties() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let mut stair = Staircase::default();
        for round in 0..300 {
            let n = rng.random_range(1..40);
            // Small integers: many equal x and y.
            let pts: Vec<(f64, f64)> = (0..n)
                .map(|_| (rng.random_range(1..8) as f64, rng.random_range(1..8) as f64))
                .collect();
            let mut order: Vec<usize> = (0..n).collect();
            order.sort_by(|&a, &b| {
                pts[a]
                    .0
                    .total_cmp(&pts[b].0)
                    .then(pts[a].1.total_cmp(&pts[b].1))
            });
            let mut rank = vec![0; n];
            for (r, &i) in order.iter().enumerate() {
                rank[i] = r;
            }
            stair.reset(n);
            let mut seen = Vec::new();
            let mut inserted: Vec<usize> = (0..n).collect();
            // Insertion order unrelated to the ranks.
            inserted.shuffle(&mut rng);
            for &i in &inserted {
                let before = stair.area;
                let gained = stair.insert(rank[i], pts[i].0, pts[i].1);
                seen.push(pts[i]);
                assert_eq!(stair.area, before + gained);
                assert_eq!(stair.area, union_area(&seen), "round {round}");
            }
        }
    }
}
