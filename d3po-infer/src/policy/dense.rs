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

#[inline(always)]
fn block<const B: usize>(x: &[f32], w: &[f32], out: usize, col: usize, acc: &mut [f32]) {
    let mut sum = [0.0f32; B];
    sum.copy_from_slice(&acc[col..col + B]);
    for (&xi, row) in x.iter().zip(w.chunks_exact(out)) {
        let row = &row[col..col + B];
        for (s, &wv) in sum.iter_mut().zip(row) {
            *s += xi * wv;
        }
    }
    acc[col..col + B].copy_from_slice(&sum);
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
    if out == 0 {
        return;
    }
    let mut col = 0;
    while col + WIDE <= out {
        block::<WIDE>(x, w, out, col, y);
        col += WIDE;
    }
    while col + 8 <= out {
        block::<8>(x, w, out, col, y);
        col += 8;
    }
    while col < out {
        block::<1>(x, w, out, col, y);
        col += 1;
    }
}

#[cfg(test)]
mod tests {
    use super::dense;

    #[test]
    fn matches_naive_for_awkward_widths() {
        for (inp, out) in [(1, 1), (3, 7), (38, 64), (64, 23), (5, 97), (2, 130)] {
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
