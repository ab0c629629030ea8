//! Flat row-major point sets (`n × d` in one `Vec<f64>`), the working format
//! of the hypervolume kernels: one allocation per set, cache-friendly scans.

use std::cmp::Ordering;

use crate::eval::pareto::cmp_finite;

/// Row `i` of a flat set with `d` columns.
#[inline]
pub(super) fn row(rows: &[f64], d: usize, i: usize) -> &[f64] {
    &rows[i * d..(i + 1) * d]
}

/// Descending lexicographic order that looks at the *last* coordinate first,
/// then the one before it, …: the order every kernel expects (the last
/// coordinate is the sweep / slicing axis).
#[inline]
pub(super) fn cmp_desc_last_first(a: &[f64], b: &[f64]) -> Ordering {
    a.iter()
        .rev()
        .zip(b.iter().rev())
        .map(|(x, y)| cmp_finite(*y, *x))
        .find(|o| o.is_ne())
        .unwrap_or(Ordering::Equal)
}

/// Sorts the `n` rows of `src` with [`cmp_desc_last_first`] into `dst`,
/// dropping every row weakly dominated by an earlier one (so one copy of
/// duplicates survives). Returns the number of rows written and adds the
/// comparisons made to `work`.
///
/// A row can only be weakly dominated by a row that sorts before it, and
/// dominance is transitive, so comparing with the kept rows is enough.
pub(super) fn sort_nondominated(
    src: &[f64],
    n: usize,
    d: usize,
    idx: &mut Vec<usize>,
    dst: &mut Vec<f64>,
    work: &mut u64,
) -> usize {
    idx.clear();
    idx.extend(0..n);
    idx.sort_unstable_by(|&i, &j| cmp_desc_last_first(row(src, d, i), row(src, d, j)));
    dst.clear();
    let mut kept = 0;
    for &i in idx.iter() {
        let p = row(src, d, i);
        let dominated = dst
            .chunks_exact(d)
            .any(|q| q.iter().zip(p).all(|(a, b)| a >= b));
        *work += kept as u64;
        if !dominated {
            dst.extend_from_slice(p);
            kept += 1;
        }
    }
    kept
}

/// Sorts the rows of a flat set with `D` columns in place by
/// [`cmp_desc_last_first`]. The coordinates must be finite and positive (the
/// shifted points), so `total_cmp` orders them like `<` without NaN checks,
/// and with `D` known the comparison unrolls.
pub(super) fn sort_fixed<const D: usize>(flat: &mut [f64]) {
    flat.as_chunks_mut::<D>().0.sort_unstable_by(|a, b| {
        for k in (0..D).rev() {
            let o = b[k].total_cmp(&a[k]);
            if o.is_ne() {
                return o;
            }
        }
        Ordering::Equal
    });
}

/// [`sort_rows`] into the same buffer, for any number of columns.
pub(super) fn sort_in_place(flat: &mut Vec<f64>, d: usize) {
    let mut idx = Vec::new();
    *flat = sort_rows(flat, flat.len() / d, d, &mut idx);
}

/// Sorts rows with [`cmp_desc_last_first`] without filtering.
pub(super) fn sort_rows(src: &[f64], n: usize, d: usize, idx: &mut Vec<usize>) -> Vec<f64> {
    idx.clear();
    idx.extend(0..n);
    idx.sort_unstable_by(|&i, &j| cmp_desc_last_first(row(src, d, i), row(src, d, j)));
    let mut dst = Vec::with_capacity(n * d);
    for &i in idx.iter() {
        dst.extend_from_slice(row(src, d, i));
    }
    dst
}

/// Volume of the box `[0, p]`.
#[inline]
pub(super) fn box_volume(p: &[f64]) -> f64 {
    p.iter().product()
}
