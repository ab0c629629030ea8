//! y = b + xᵀW for input-major W (`w[i * out + o]`).
//!
//! The output is computed in column blocks of fixed width whose accumulators
//! stay in registers while the kernel streams the input: for every input i it
//! adds `x[i] · W[i, block]` (a contiguous, vectorisable axpy). Storing W
//! input-major is what makes this possible; the output-major dot-product
//! layout does not vectorise (3.9 µs vs 0.3 µs, reference-systems §5).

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

/// Adds `x · W[:, col..col + B]` to `y[col + skip..col + B]`. With `skip > 0`
/// the block overlaps columns an earlier block already covered; their sums
/// are computed but not added, so a ragged tail still runs at full width.
///
/// `K` independent accumulator sets take the inputs in turn (summed at the
/// end): a narrow block has too few accumulators to hide the latency of the
/// vector add (4 cycles), so without them it runs at a quarter of its speed.
#[inline(always)]
fn block<const B: usize, const K: usize>(
    x: &[f32],
    w: &[f32],
    out: usize,
    col: usize,
    skip: usize,
    y: &mut [f32],
) {
    let mut sums = [[0.0f32; B]; K];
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
    for c in skip..B {
        let total: f32 = sums.iter().map(|s| s[c]).sum();
        y[col + c] += total;
    }
}

/// Writes `y = b + xᵀW`. Callers guarantee `w.len() == x.len() * y.len()` and
/// `b.len() == y.len()` (the layout does).
#[inline]
pub(crate) fn dense(x: &[f32], w: &[f32], b: &[f32], y: &mut [f32]) {
    y.copy_from_slice(b);
    accumulate(x, w, y);
}

/// `y += xᵀW` for the `x.len()` rows of `w` (row length `y.len()`). Lets the
/// first layer consume its input in chunks, so no input-sized buffer exists.
#[inline]
pub(crate) fn accumulate(x: &[f32], w: &[f32], y: &mut [f32]) {
    let out = y.len();
    let mut col = 0;
    while col + WIDE <= out {
        block::<WIDE, 1>(x, w, out, col, 0, y);
        col += WIDE;
    }
    while col + 16 <= out {
        block::<16, { SETS.0 }>(x, w, out, col, 0, y);
        col += 16;
    }
    while col + 8 <= out {
        block::<8, { SETS.1 }>(x, w, out, col, 0, y);
        col += 8;
    }
    // The ragged rest (< 8 columns): one overlapping block ending at `out`.
    if col < out {
        if out >= 8 {
            block::<8, { SETS.1 }>(x, w, out, out - 8, col - (out - 8), y);
        } else if out >= 4 {
            block::<4, 8>(x, w, out, 0, 0, y);
            if out > 4 {
                block::<4, 8>(x, w, out, out - 4, 8 - out, y);
            }
        } else {
            for c in 0..out {
                block::<1, 8>(x, w, out, c, 0, y);
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::dense;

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
