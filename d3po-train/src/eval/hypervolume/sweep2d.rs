//! Exact 2-d hypervolume by a sweep, O(n) after an O(n log n) sort.

/// Area dominated by `rows` (flat, 2 columns, reference at the origin, all
/// coordinates positive) **sorted by the second coordinate descending**.
/// Dominated rows may be present: they add nothing.
///
/// Sweeping in decreasing y, the union gains the vertical strip
/// `(max x so far, x] × (0, y]` whenever a row reaches further right.
pub(super) fn area_sorted(rows: &[f64]) -> f64 {
    let mut area = 0.0;
    let mut max_x = 0.0;
    for p in rows.chunks_exact(2) {
        let (x, y) = (p[0], p[1]);
        if x > max_x {
            area += (x - max_x) * y;
            max_x = x;
        }
    }
    area
}
