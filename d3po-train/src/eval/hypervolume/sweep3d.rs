//! Exact 3-d hypervolume by the dimension sweep of Beume, Fonseca,
//! López-Ibáñez, Paquete and Vahrenhold, "On the complexity of computing the
//! hypervolume indicator", IEEE TEC 13(5), 2009 (after Fonseca, Paquete and
//! López-Ibáñez, CEC 2006): sweep the points in decreasing z, keep the 2-d
//! non-dominated staircase of their (x, y) projections, and update its area
//! incrementally; the volume is Σ area × (zᵢ − zᵢ₊₁). Every point is
//! inserted once and removed at most once.
//!
//! The staircase is the rank-indexed one of [`super::staircase`]: one sort
//! by x before the sweep instead of a search tree during it (the tree made
//! the old version 2× slower than moocore's HV3D+ at a few hundred points).
//! O(n log n) for the two sorts, O(n log₆₄ n) for the sweep.

use super::staircase::Staircase;

/// Reusable buffers of [`volume_sorted`].
#[derive(Default)]
pub(super) struct Scratch {
    pub(super) stair: Staircase,
    keys: Vec<(u64, u64, u32)>,
    pub(super) ranks: Vec<u32>,
}

/// Fills `ranks[i]` with the position of point `i` in the order x
/// ascending, ties by y ascending (the staircase's rank order). The
/// coordinates are positive and finite, so their bit patterns order like
/// their values and the sort compares integers.
pub(super) fn x_ranks(
    xy: impl ExactSizeIterator<Item = (f64, f64)>,
    keys: &mut Vec<(u64, u64, u32)>,
    ranks: &mut Vec<u32>,
) {
    keys.clear();
    keys.extend(
        xy.enumerate()
            .map(|(i, (x, y))| (x.to_bits(), y.to_bits(), i as u32)),
    );
    keys.sort_unstable();
    ranks.clear();
    ranks.resize(keys.len(), 0);
    for (r, &(_, _, i)) in keys.iter().enumerate() {
        ranks[i as usize] = r as u32;
    }
}

/// Volume dominated by `points` (reference at the origin, all coordinates
/// positive) **sorted by z descending**. Dominated points may be present:
/// they add nothing.
pub(super) fn volume_sorted(points: &[[f64; 3]], scratch: &mut Scratch) -> f64 {
    let Scratch { stair, keys, ranks } = scratch;
    x_ranks(points.iter().map(|p| (p[0], p[1])), keys, ranks);
    stair.reset(points.len());
    let mut volume = 0.0;
    for (i, p) in points.iter().enumerate() {
        stair.insert(ranks[i] as usize, p[0], p[1]);
        let next_z = points.get(i + 1).map_or(0.0, |q| q[2]);
        volume += stair.area * (p[2] - next_z);
    }
    volume
}
