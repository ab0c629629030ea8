//! A static index answering "does some point weakly dominate `q`?" without
//! looking at every point: a k-d tree whose nodes keep the bounding box of
//! their points (componentwise minimum and maximum) and the smallest *rank*
//! among them.
//!
//! A query walks down from the root and
//! * skips a node whose upper corner does not weakly dominate `q` (no point
//!   inside can), or whose smallest rank is not below the query's (the
//!   Pareto filter asks only about points that sort before `q`);
//! * answers yes at once when the node's lower corner weakly dominates `q`
//!   (then every point inside does, the lowest-ranked one included);
//! * otherwise scans a leaf or visits the children, the one with the larger
//!   values on the split axis first (it is the likelier to hold a dominator).
//!
//! Built once in O(n log n) (median splits on the widest axis, so the depth
//! is ⌈log₂(n / leaf)⌉ whatever the data); a query near the front costs
//! about one root-to-leaf path per dimension-sized neighbourhood instead of
//! the n comparisons of a scan. Each query counts its vector comparisons, so
//! tests can show the scaling without a clock.

use super::cmp_finite;

/// Points per leaf: small enough to prune well, large enough that the
/// tree's overhead stays a fraction of the scans.
const LEAF_SIZE: usize = 16;

/// A node covers `start..end` of the points in tree order.
#[derive(Clone, Copy)]
struct Node {
    start: usize,
    end: usize,
    /// `(low, high)` children (high: the larger values on the split axis).
    children: Option<(usize, usize)>,
    min_rank: usize,
}

/// The index (see the module docs).
pub struct DominanceIndex {
    dim: usize,
    /// Points in tree order, row-major.
    coords: Vec<f64>,
    /// Rank of each point, tree order.
    ranks: Vec<usize>,
    nodes: Vec<Node>,
    /// Per node: the lower corner (`dim` values), then the upper corner.
    corners: Vec<f64>,
}

/// `a ≥ b` in every coordinate (both of the index's dimension).
#[inline]
fn covers(a: &[f64], b: &[f64]) -> bool {
    a.iter().zip(b).all(|(x, y)| x >= y)
}

impl DominanceIndex {
    /// Indexes the rows of `coords` (row-major, `dim` columns, finite), row
    /// `i` with rank `ranks[i]`.
    pub fn new(coords: &[f64], dim: usize, ranks: &[usize]) -> Self {
        let n = ranks.len();
        debug_assert_eq!(coords.len(), n * dim);
        let mut index = DominanceIndex {
            dim,
            coords: Vec::with_capacity(n * dim),
            ranks: Vec::with_capacity(n),
            nodes: Vec::new(),
            corners: Vec::new(),
        };
        let mut order: Vec<usize> = (0..n).collect();
        if n > 0 && dim > 0 {
            index.build(&mut order, 0, coords, ranks);
        }
        for &i in &order {
            index
                .coords
                .extend_from_slice(&coords[i * dim..(i + 1) * dim]);
            index.ranks.push(ranks[i]);
        }
        index
    }

    /// Builds the subtree over `order` (its points start at `start` in tree
    /// order) and returns its node id. Reorders `order` in place.
    fn build(
        &mut self,
        order: &mut [usize],
        start: usize,
        coords: &[f64],
        ranks: &[usize],
    ) -> usize {
        let d = self.dim;
        let point = |i: usize| &coords[i * d..(i + 1) * d];
        let mut lower = point(order[0]).to_vec();
        let mut upper = lower.clone();
        let mut min_rank = usize::MAX;
        for &i in order.iter() {
            for ((lo, hi), &x) in lower.iter_mut().zip(upper.iter_mut()).zip(point(i)) {
                *lo = lo.min(x);
                *hi = hi.max(x);
            }
            min_rank = min_rank.min(ranks[i]);
        }
        // Widest axis; zero width means all points are equal and the
        // corners alone answer every query (see `search`), so it is a leaf.
        let (axis, width) = lower
            .iter()
            .zip(&upper)
            .map(|(lo, hi)| hi - lo)
            .enumerate()
            .fold(
                (0, 0.0),
                |best, (k, w)| if w > best.1 { (k, w) } else { best },
            );
        let id = self.nodes.len();
        self.nodes.push(Node {
            start,
            end: start + order.len(),
            children: None,
            min_rank,
        });
        self.corners.extend_from_slice(&lower);
        self.corners.extend_from_slice(&upper);
        if order.len() > LEAF_SIZE && width > 0.0 {
            let mid = order.len() / 2;
            order.select_nth_unstable_by(mid, |&a, &b| {
                cmp_finite(coords[a * d + axis], coords[b * d + axis])
            });
            let (low_half, high_half) = order.split_at_mut(mid);
            let low = self.build(low_half, start, coords, ranks);
            let high = self.build(high_half, start + mid, coords, ranks);
            self.nodes[id].children = Some((low, high));
        }
        id
    }

    /// Whether some indexed point weakly dominates `q` (`q` has the index's
    /// dimension). Adds the vector comparisons made to `comparisons`.
    pub fn weakly_dominated(&self, q: &[f64], comparisons: &mut u64) -> bool {
        self.weakly_dominated_before(q, usize::MAX, comparisons)
    }

    /// Whether some indexed point of rank below `rank` weakly dominates `q`.
    pub fn weakly_dominated_before(&self, q: &[f64], rank: usize, comparisons: &mut u64) -> bool {
        !self.nodes.is_empty() && self.search(0, q, rank, comparisons)
    }

    fn search(&self, node: usize, q: &[f64], rank: usize, comparisons: &mut u64) -> bool {
        let Node {
            start,
            end,
            children,
            min_rank,
        } = self.nodes[node];
        let d = self.dim;
        let corners = &self.corners[2 * d * node..2 * d * (node + 1)];
        let (lower, upper) = corners.split_at(d);
        *comparisons += 1;
        if min_rank >= rank || !covers(upper, q) {
            return false;
        }
        *comparisons += 1;
        if covers(lower, q) {
            // Every point here weakly dominates q, the one of rank
            // `min_rank` < `rank` among them.
            return true;
        }
        match children {
            Some((low, high)) => {
                self.search(high, q, rank, comparisons) || self.search(low, q, rank, comparisons)
            }
            None => (start..end).any(|i| {
                *comparisons += 1;
                self.ranks[i] < rank && covers(&self.coords[i * d..(i + 1) * d], q)
            }),
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;

    /// The definition, by a scan.
    fn brute(points: &[Vec<f64>], ranks: &[usize], q: &[f64], rank: usize) -> bool {
        points
            .iter()
            .zip(ranks)
            .any(|(p, &r)| r < rank && covers(p, q))
    }

    #[test]
    fn answers_as_a_scan_on_random_points_and_queries_with_ties() {
        let mut rng = ChaCha8Rng::seed_from_u64(7);
        for dim in 1..=9 {
            for n in [0, 1, 5, 17, 100, 700] {
                // Small integer grid: ties, duplicates and queries that equal
                // points are common, so `≥` (not `>`) is exercised.
                let levels = if dim <= 3 { 6 } else { 3 };
                let points: Vec<Vec<f64>> = (0..n)
                    .map(|_| {
                        (0..dim)
                            .map(|_| f64::from(rng.random_range(0..levels)))
                            .collect()
                    })
                    .collect();
                let ranks: Vec<usize> = (0..n).map(|_| rng.random_range(0..n.max(1))).collect();
                let flat: Vec<f64> = points.iter().flatten().copied().collect();
                let index = DominanceIndex::new(&flat, dim, &ranks);
                for _ in 0..300 {
                    let q: Vec<f64> = (0..dim)
                        .map(|_| {
                            f64::from(rng.random_range(0..levels))
                                - 0.5 * f64::from(rng.random_range(0..2))
                        })
                        .collect();
                    let rank = rng.random_range(0..=n);
                    let mut c = 0;
                    assert_eq!(
                        index.weakly_dominated_before(&q, rank, &mut c),
                        brute(&points, &ranks, &q, rank),
                        "dim {dim} n {n} q {q:?} rank {rank}"
                    );
                    assert_eq!(
                        index.weakly_dominated(&q, &mut c),
                        brute(&points, &ranks, &q, usize::MAX),
                        "dim {dim} n {n} q {q:?}"
                    );
                }
            }
        }
    }
}
