//! y = b + xᵀW for input-major W (`w[i * out + o]`).
//!
//! The output is computed in column blocks of fixed width whose accumulators
//! stay in registers while the kernel streams the input: for every input i it
//! adds `x[i] · W[i, block]` (a contiguous, vectorisable axpy). Storing W
//! input-major is what makes this possible; the output-major dot-product
//! layout does not vectorise (3.9 µs vs 0.3 µs, docs/ANCHORS.md §3).
//!
//! The summation order of every output is fixed by the block sizes below
//! (which inputs share an accumulator, in which order the sets are added), so
//! two targets with the same sizes compute the same bits. Arm uses the SSE2
//! sizes, so Cortex-M and the default x86-64 build agree bit for bit
//! (d3po-infer/embedded-proof checks it); its scalar FPU (32 single
//! registers, no vectors) keeps that order but computes each block a few
//! columns at a time (`parts`), so that the accumulators fit the register
//! file instead of spilling to the stack.

/// Widest block: 64 floats are 8 AVX2 or 4 AVX-512 registers; with only SSE2
/// (16 registers) 32 keeps the accumulators from spilling.
#[cfg(target_feature = "avx2")]
const WIDE: usize = 64;
#[cfg(not(target_feature = "avx2"))]
const WIDE: usize = 32;

/// Accumulator sets of the 16- and 8-wide blocks (see [`block`]). With AVX2
/// a 16/8-wide block is 2/1 registers, so 4/8 sets fill 8 of the 16; with
/// SSE2 the measured best is fewer (more spill than latency to hide).
#[cfg(target_feature = "avx2")]
const SETS: (usize, usize) = (4, 8);
#[cfg(not(target_feature = "avx2"))]
const SETS: (usize, usize) = (1, 4);

/// A block's columns computed `P` at a time, each with the block's `K` sets:
/// the same additions in the same order as one pass over all `B` columns.
/// Parts that lie wholly in the skipped columns are not computed at all.
#[cfg(target_arch = "arm")]
#[inline(always)]
fn parts<const B: usize, const K: usize, const P: usize>(
    x: &[f32],
    w: &[f32],
    at: Columns,
    base: Option<&[f32]>,
    y: &mut [f32],
) {
    if B < P {
        return registers::<B, K>(x, w, at, base, y);
    }
    let mut start = 0;
    while start + P <= B {
        if start + P > at.skip {
            let part = Columns {
                col: at.col + start,
                skip: at.skip.saturating_sub(start),
                ..at
            };
            registers::<P, K>(x, w, part, base, y);
        }
        start += P;
    }
}

/// Which columns a block covers: `col..col + B` of rows `out` long, of which
/// the first `skip` an earlier block already wrote.
#[derive(Clone, Copy)]
struct Columns {
    out: usize,
    col: usize,
    skip: usize,
}

/// `y[cols] = base[cols] + x · W[:, cols]` (base: the bias, or `y` itself).
/// On a scalar FPU 16 accumulators per pass (of its 32 registers; the rest
/// hold the input and the weights in flight). Measured on Cortex-M4F,
/// Building-9d `act_with`: 27.8 k instructions; one-set parts of 8 columns
/// 29.4 k, four-set parts of 2 columns 28.1 k (more loop per product).
#[inline(always)]
fn block<const B: usize, const K: usize>(
    x: &[f32],
    w: &[f32],
    at: Columns,
    base: Option<&[f32]>,
    y: &mut [f32],
) {
    #[cfg(target_arch = "arm")]
    match K {
        1 => parts::<B, K, 16>(x, w, at, base, y),
        2 => parts::<B, K, 8>(x, w, at, base, y),
        4 => parts::<B, K, 4>(x, w, at, base, y),
        _ => parts::<B, K, 2>(x, w, at, base, y),
    }
    #[cfg(not(target_arch = "arm"))]
    registers::<B, K>(x, w, at, base, y)
}

/// Adds `x · W[:, col..col + B]` to `base` into `y[col + skip..col + B]`.
/// With `skip > 0` the block overlaps columns an earlier block already
/// covered; their sums are computed but not stored, so a ragged tail still
/// runs at full width.
///
/// One set (`K = 1`) starts from the base, so each output is the plain
/// running sum b + x₀w₀ + x₁w₁ + …. `K` independent sets take the inputs in
/// turn and are added to the base at the end: a narrow block has too few
/// accumulators to hide the latency of the vector add (4 cycles), so without
/// them it runs at a quarter of its speed.
#[inline(always)]
fn registers<const B: usize, const K: usize>(
    x: &[f32],
    w: &[f32],
    at: Columns,
    base: Option<&[f32]>,
    y: &mut [f32],
) {
    let Columns { out, col, skip } = at;
    let mut sums = [[0.0f32; B]; K];
    let first = K == 1 && skip == 0;
    if first {
        sums[0].copy_from_slice(&base.unwrap_or(&*y)[col..col + B]);
    }
    let (xs, ws) = (x.chunks_exact(K), w.chunks_exact(out * K));
    let (x_rest, w_rest) = (xs.remainder(), ws.remainder());
    for (xk, wk) in xs.zip(ws) {
        for ((sum, &xi), row) in sums.iter_mut().zip(xk).zip(wk.chunks_exact(out)) {
            for (s, &wv) in sum.iter_mut().zip(&row[col..col + B]) {
                *s += xi * wv;
            }
        }
    }
    for (&xi, row) in x_rest.iter().zip(w_rest.chunks_exact(out)) {
        for (s, &wv) in sums[0].iter_mut().zip(&row[col..col + B]) {
            *s += xi * wv;
        }
    }
    if first {
        y[col..col + B].copy_from_slice(&sums[0]);
        return;
    }
    for c in skip..B {
        let total: f32 = sums.iter().map(|s| s[c]).sum();
        let b = base.map_or(y[col + c], |b| b[col + c]);
        y[col + c] = b + total;
    }
}

/// Writes `y = b + xᵀW`. Callers guarantee `w.len() == x.len() * y.len()` and
/// `b.len() == y.len()` (the layout does).
#[inline]
pub(crate) fn dense(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    add(x, w, Some(b), y);
}

/// `y = base + xᵀW` for the `x.len()` rows of `w` (row length `y.len()`),
/// where `base` is `b` or, if `None`, `y` itself: lets the first layer
/// consume its input in chunks, so no input-sized buffer exists.
#[inline]
pub(crate) fn add(x: &[f32], w: &[f32], base: Option<&[f32]>, y: &mut [f32]) {
    let out = y.len();
    // Exactly the rows of `x`: the first layer passes a window that can run
    // on into the preference's rows, and the blocks find the rows of their
    // remainder inputs (`x.len() % K`) from the end of `w`.
    let w = &w[..x.len() * out];
    let at = |col, skip| Columns { out, col, skip };
    let mut col = 0;
    while col + WIDE <= out {
        block::<WIDE, 1>(x, w, at(col, 0), base, y);
        col += WIDE;
    }
    while col + 16 <= out {
        block::<16, { SETS.0 }>(x, w, at(col, 0), base, y);
        col += 16;
    }
    while col + 8 <= out {
        block::<8, { SETS.1 }>(x, w, at(col, 0), base, y);
        col += 8;
    }
    // The ragged rest (< 8 columns): one overlapping block ending at `out`.
    if col < out {
        if out >= 8 {
            block::<8, { SETS.1 }>(x, w, at(out - 8, col - (out - 8)), base, y);
        } else if out >= 4 {
            block::<4, 8>(x, w, at(0, 0), base, y);
            if out > 4 {
                block::<4, 8>(x, w, at(out - 4, 8 - out), base, y);
            }
        } else {
            for c in 0..out {
                block::<1, 8>(x, w, at(c, 0), base, y);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::dense;

    /// The first layer's call: `w` runs on past `x`'s rows (into the
    /// preference's), and only `x.len()` of them may be read. Widths that
    /// use several accumulator sets with inputs left over once failed.
    #[test]
    fn reads_only_the_rows_of_its_inputs() {
        for (inp, extra, out) in [(29, 9, 8), (29, 9, 23), (5, 2, 4), (13, 3, 24), (3, 1, 9)] {
            let x: Vec<f32> = (0..inp).map(|i| (i as f32 * 0.37).sin()).collect();
            let w: Vec<f32> = (0..(inp + extra) * out)
                .map(|k| (k as f32 * 0.11).cos())
                .collect();
            let b: Vec<f32> = (0..out).map(|o| o as f32 * 0.01).collect();
            let mut y = vec![0.0; out];
            super::add(&x, &w, Some(&b), &mut y);
            for o in 0..out {
                let r: f64 = b[o] as f64
                    + (0..inp)
                        .map(|i| x[i] as f64 * w[i * out + o] as f64)
                        .sum::<f64>();
                assert!(
                    (y[o] as f64 - r).abs() < 1e-4,
                    "{inp}+{extra}x{out} col {o}: {} vs {r}",
                    y[o]
                );
            }
        }
    }

    #[test]
    fn matches_naive_for_awkward_widths() {
        for (inp, out) in [
            (1, 1),
            (3, 2),
            (3, 3),
            (3, 4),
            (3, 5),
            (3, 7),
            (38, 64),
            (64, 23),
            (5, 97),
            (2, 130),
            (4, 8),
            (4, 9),
        ] {
            let x: Vec<f32> = (0..inp).map(|i| (i as f32 * 0.37).sin()).collect();
            let w: Vec<f32> = (0..inp * out).map(|k| (k as f32 * 0.11).cos()).collect();
            let b: Vec<f32> = (0..out).map(|o| o as f32 * 0.01).collect();
            let mut y = vec![0.0; out];
            dense(&x, &w, &b, &mut y);
            for o in 0..out {
                let r: f64 = b[o] as f64
                    + (0..inp)
                        .map(|i| x[i] as f64 * w[i * out + o] as f64)
                        .sum::<f64>();
                assert!((y[o] as f64 - r).abs() < 1e-4, "{inp}x{out} col {o}");
            }
        }
    }
}
