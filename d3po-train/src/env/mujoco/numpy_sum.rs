//! `np.sum` of a contiguous float64 array, in NumPy's order of additions
//! (`pairwise_sum` in `numpy/_core/src/umath/loops_utils.h.src`): fewer
//! than 8 values are added one by one; up to 128 go into 8 interleaved
//! partial sums combined as ((s0+s1)+(s2+s3))+((s4+s5)+(s6+s7)), then the
//! tail one by one; longer arrays split in two halves (the first a multiple
//! of 8 long) summed the same way. Floating-point addition is not
//! associative, so the costs the reward vectors contain are bit-identical to
//! the reference only in this order (checked in the tests below by values
//! whose sum depends on the order).

const BLOCK: usize = 128;

/// Σ xᵢ in NumPy's order.
pub(crate) fn sum(x: &[f64]) -> f64 {
    let n = x.len();
    if n < 8 {
        x.iter().fold(0.0, |s, &v| s + v)
    } else if n <= BLOCK {
        let mut r = [0.0; 8];
        r.copy_from_slice(&x[..8]);
        let full = n - n % 8;
        for chunk in x[8..full].chunks_exact(8) {
            for (rj, &v) in r.iter_mut().zip(chunk) {
                *rj += v;
            }
        }
        let mut s = ((r[0] + r[1]) + (r[2] + r[3])) + ((r[4] + r[5]) + (r[6] + r[7]));
        for &v in &x[full..] {
            s += v;
        }
        s
    } else {
        let half = n / 2;
        let half = half - half % 8;
        sum(&x[..half]) + sum(&x[half..])
    }
}

/// Σ xᵢ² in NumPy's order (`np.sum(np.square(x))`), into `scratch`.
pub(crate) fn sum_of_squares(x: &[f64], scratch: &mut Vec<f64>) -> f64 {
    scratch.clear();
    scratch.extend(x.iter().map(|v| v * v));
    sum(scratch)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn short_arrays_add_in_order() {
        // (1 + 1e17) + −1e17 = 0 in order (1e17's spacing is 16); 1 in others.
        assert_eq!(sum(&[1.0, 1e17, -1e17]), 0.0);
        assert_eq!(sum(&[]), 0.0);
    }

    #[test]
    fn eight_to_128_values_use_eight_partial_sums() {
        // Partial sums s_j = x_j + x_{j+8}: s0 = 1e17 − 1e17 = 0, s1 = 1, so
        // the sum is 1; in order, 1e17 + 1 rounds to 1e17 and the sum is 0.
        let mut x = vec![0.0; 16];
        x[0] = 1e17;
        x[1] = 1.0;
        x[8] = -1e17;
        assert_eq!(sum(&x), 1.0);
        let sequential = x.iter().fold(0.0, |s, &v| s + v);
        assert_eq!(sequential, 0.0, "the sequential order differs here");
        // A tail after the last full block of 8 is added one by one.
        let x: Vec<f64> = (1..=11).map(f64::from).collect();
        assert_eq!(sum(&x), 66.0);
    }

    #[test]
    fn long_arrays_split_in_halves() {
        let x: Vec<f64> = (0..300).map(f64::from).collect();
        assert_eq!(sum(&x), 299.0 * 300.0 / 2.0);
    }
}
