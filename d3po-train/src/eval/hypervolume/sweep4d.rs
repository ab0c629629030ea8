//! Exact 4-d hypervolume by HV4D+ (A. P. Guerreiro and C. M. Fonseca,
//! "Computing and updating hypervolume contributions in up to four
//! dimensions", IEEE TEC 22(3), 2018): a sweep along the fourth objective
//! that adds each point's 3-d contribution. O(n²), against WFG's O(n³) and
//! worse on the same front.
//!
//! Points come in decreasing w (the last coordinate). Slicing along w and
//! summing by parts,
//!
//! ```text
//! HV₄(S) = Σᵢ wᵢ · Δᵢ,   Δᵢ = λ₃([0, pᵢ′] ∖ ⋃_{j<i} [0, pⱼ′])
//! ```
//!
//! where `′` keeps (x, y, z): Δᵢ is the 3-d volume point i adds to the
//! projections of the points before it. What makes each Δᵢ cost O(live) with
//! a small constant, and no search:
//!
//! * **The live set**: the projections no later one covers (only those can
//!   still cut a box), sorted by z descending. A new point drops the ones it
//!   covers; a point whose own projection is covered adds nothing and never
//!   goes live, so the live points are exactly the distinct non-dominated
//!   ones, and no two share (x, y).
//! * **Delimiters**: every live q remembers its two neighbours in the 2-d
//!   staircase of the (x, y) of the live points *above* it — `left`, the
//!   step of largest x among those with y > q.y, and `right`, the step of
//!   largest y among those with x > q.x (a head sentinel at x = 0, y = +∞
//!   and a tail at y = 0 stand in when there is none). Walking the live set
//!   downwards, linking each point between its delimiters rebuilds that
//!   staircase level by level in O(1) a point: the steps a point covers lie
//!   between its delimiters and simply drop out of the list. A new point
//!   becomes the delimiter of the points below it where it is closer
//!   (one pass over them), and it always replaces a delimiter it covers, so
//!   the links never point at a point that left.
//! * **Δᵢ inside the box**: above zᵢ the staircase gives the uncovered part
//!   of pᵢ's (x, y) face at once (the steps between pᵢ's own delimiters);
//!   going down, each live point shrinks it by what it covers of the face,
//!   read off the steps it drops; the sweep stops at the first point that
//!   reaches past the face in both x and y. Δᵢ = Σ uncovered × slab height:
//!   positive terms, so a small contribution is not the difference of two
//!   large volumes.

use super::budget::{Meter, OverBudget};

/// A point, its delimiters (and their x and y, the coordinates the update
/// compares with first) and its staircase link.
#[derive(Clone, Copy, Default)]
struct Node {
    x: f64,
    y: f64,
    z: f64,
    left_x: f64,
    right_y: f64,
    left: u32,
    right: u32,
    next: u32,
}

/// Reusable buffers of [`Sweep4d::volume_sorted`].
#[derive(Default)]
pub(super) struct Sweep4d {
    /// Points by index, then the head and the tail sentinel.
    nodes: Vec<Node>,
    /// Live point indices, z descending.
    live: Vec<u32>,
    spare: Vec<u32>,
}

impl Sweep4d {
    /// Volume dominated by `points` (reference at the origin, coordinates
    /// positive) **sorted by `rows::cmp_desc_last_first`**, and how many of
    /// them are distinct and non-dominated. Dominated and duplicate points
    /// may be present: they add nothing. Charges the live points scanned to
    /// `meter`.
    pub(super) fn volume_sorted(
        &mut self,
        points: &[[f64; 4]],
        meter: &mut Meter<'_>,
    ) -> Result<(f64, usize), OverBudget> {
        let n = points.len();
        assert!(
            n < u32::MAX as usize - 2,
            "too many points for the 4-d sweep"
        );
        let (head, tail) = (n as u32, n as u32 + 1);
        self.nodes.clear();
        self.nodes.extend(points.iter().map(|p| Node {
            x: p[0],
            y: p[1],
            z: p[2],
            ..Node::default()
        }));
        self.nodes.push(Node {
            x: 0.0,
            y: f64::INFINITY,
            ..Node::default()
        });
        self.nodes.push(Node {
            x: f64::INFINITY,
            y: 0.0,
            ..Node::default()
        });
        self.live.clear();
        let mut volume = 0.0;
        let mut kept = 0;
        for (i, p) in points.iter().enumerate() {
            // The contribution and the update each scan at most the live set.
            meter.charge(self.live.len() as u64 + 1)?;
            let Some((delta, at, left, right)) = self.contribution(i, head, tail) else {
                continue;
            };
            volume += delta * p[3];
            kept += 1;
            self.go_live(i as u32, at, left, right);
        }
        Ok((volume, kept))
    }

    /// Δ of point `i` against the live set, its place there (the first live
    /// point not above it) and its delimiters; `None` if a live projection
    /// covers its own.
    fn contribution(&mut self, i: usize, head: u32, tail: u32) -> Option<(f64, usize, u32, u32)> {
        let nodes = &mut self.nodes;
        let Node {
            x: px,
            y: py,
            z: pz,
            ..
        } = nodes[i];
        nodes[head as usize].next = tail;
        // Above pz: rebuild the staircase, find p's delimiters.
        let (mut left, mut right) = (head, tail);
        let (mut lx, mut ly, mut ry, mut rx) = (0.0, f64::INFINITY, 0.0, f64::INFINITY);
        let mut k = 0;
        while let Some(&q) = self.live.get(k) {
            let nq = nodes[q as usize];
            if nq.z <= pz {
                break;
            }
            // x ≥ px and y ≥ py, as one comparison (exact for finite floats).
            if (nq.x - px).min(nq.y - py) >= 0.0 {
                return None;
            }
            nodes[nq.left as usize].next = q;
            nodes[q as usize].next = nq.right;
            // Selects, not branches: which way they go is a coin toss. Ties
            // (rare) compare the second coordinate too.
            let mut closer_left = (nq.y > py) & (nq.x > lx);
            if nq.x == lx {
                closer_left = nq.y > py && nq.y >= ly;
            }
            left = if closer_left { q } else { left };
            lx = if closer_left { nq.x } else { lx };
            ly = if closer_left { nq.y } else { ly };
            let mut closer_right = (nq.x > px) & (nq.y > ry);
            if nq.y == ry {
                closer_right = nq.x > px && nq.x >= rx;
            }
            right = if closer_right { q } else { right };
            ry = if closer_right { nq.y } else { ry };
            rx = if closer_right { nq.x } else { rx };
            k += 1;
        }
        // The uncovered part of the face at the top: under the steps strictly
        // between the delimiters (left of `left` the face is covered).
        let mut uncovered = 0.0;
        let mut x_from = nodes[left as usize].x;
        let mut c = nodes[left as usize].next;
        while c != right {
            let s = nodes[c as usize];
            uncovered += (s.x - x_from) * (py - s.y);
            x_from = s.x;
            c = s.next;
        }
        uncovered += (px - x_from) * (py - nodes[right as usize].y);

        // Below: each point covers part of what is left of the face.
        let mut delta = 0.0;
        let mut z = pz;
        for &q in &self.live[k..] {
            let nq = nodes[q as usize];
            if nq.z < z {
                delta += uncovered * (z - nq.z);
                z = nq.z;
            }
            if nq.x >= px && nq.y >= py {
                // Covered from here down; at pz itself, p′ is covered.
                return (z < pz).then_some((delta, k, left, right));
            }
            // q covers the steps between its delimiters; over each the face
            // gains (q's height − the step's), both clipped to the face.
            let (l, r) = (nq.left, nq.right);
            let mut x_from = nodes[l as usize].x;
            if x_from < px {
                let qy = nq.y.min(py);
                let mut gain = 0.0;
                let mut c = nodes[l as usize].next;
                loop {
                    let s = nodes[c as usize];
                    if c == r || s.x >= px {
                        let x_to = if c == r { nq.x.min(px) } else { px };
                        gain += (x_to - x_from) * (qy - s.y.min(py));
                        break;
                    }
                    gain += (s.x - x_from) * (qy - s.y.min(py));
                    x_from = s.x;
                    c = s.next;
                }
                uncovered -= gain;
            }
            nodes[l as usize].next = q;
            nodes[q as usize].next = r;
        }
        Some((delta + uncovered * z, k, left, right))
    }

    /// Adds point `p` (delimiters `left`, `right`) to the live set at `at`;
    /// below it, drops the points it covers and becomes the delimiter of
    /// those it is closer to.
    ///
    /// The pass stops after the first point below that strictly covers p′
    /// in (x, y), r say (HV4D+'s early exit): for every later q, r is above
    /// q and at least as close a delimiter as p, and p covers nothing r does
    /// not; a delimiter that p covers (and drops) is then never a later
    /// point's either, r being strictly closer. With (x, y) equal to p's, r
    /// is covered itself, so the pass goes on.
    fn go_live(&mut self, p: u32, at: usize, left: u32, right: u32) {
        let nodes = &mut self.nodes;
        let (left_x, right_y) = (nodes[left as usize].x, nodes[right as usize].y);
        let np = &mut nodes[p as usize];
        (np.left, np.left_x, np.right, np.right_y) = (left, left_x, right, right_y);
        let (px, py) = (np.x, np.y);
        // Every point from `at` on is below p (z ≤ pz). The ones the pass
        // sees are kept in `spare` and put back with p in front.
        self.spare.clear();
        self.spare.push(p);
        let mut end = self.live.len();
        for (j, &q) in self.live.iter().enumerate().skip(at) {
            let nq = nodes[q as usize];
            if (nq.x <= px) & (nq.y <= py) {
                // p′ covers q′ (q is not above p): q can cut no later box
                // that p does not, so it leaves.
                continue;
            }
            self.spare.push(q);
            if (nq.x >= px) & (nq.y >= py) {
                end = j + 1;
                break;
            }
            // (x, y) ≥ the delimiter's, lexicographically; the second
            // coordinate is read only on a tie of the first (rare).
            let mut closer_left = (py > nq.y) & (px > nq.left_x);
            if px == nq.left_x {
                closer_left = py > nq.y && py >= nodes[nq.left as usize].y;
            }
            let mut closer_right = (px > nq.x) & (py > nq.right_y);
            if py == nq.right_y {
                closer_right = px > nq.x && px >= nodes[nq.right as usize].x;
            }
            let node = &mut nodes[q as usize];
            node.left = if closer_left { p } else { node.left };
            node.left_x = if closer_left { px } else { node.left_x };
            node.right = if closer_right { p } else { node.right };
            node.right_y = if closer_right { py } else { node.right_y };
        }
        self.live.splice(at..end, self.spare.iter().copied());
    }
}
