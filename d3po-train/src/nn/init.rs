//! Orthogonal initialisation (Saxe et al. 2014), as PPO implementations use:
//! hidden layers with gain √2, the policy output with 0.01 (near-uniform
//! initial policy), the value output with 1; biases zero.

use super::Mlp;
use faer::Mat;
use rand::Rng;
use rand_distr::StandardNormal;

/// A `rows × cols` matrix with orthonormal rows or columns (whichever are
/// fewer), times `gain`, row-major. The QR factor's signs are fixed by
/// diag(R) so the distribution is uniform (Haar), as `torch.nn.init.orthogonal_`.
pub fn orthogonal(rows: usize, cols: usize, gain: f64, rng: &mut impl Rng) -> Vec<f32> {
    let (tall, short) = (rows.max(cols), rows.min(cols));
    let g = Mat::<f64>::from_fn(tall, short, |_, _| rng.sample(StandardNormal));
    let qr = g.qr();
    let q = qr.compute_thin_Q();
    let r = qr.thin_R();
    super::simd::clear_upper_vector_state(); // after faer, as in matmul.rs
    let mut out = vec![0.0f32; rows * cols];
    for i in 0..tall {
        for j in 0..short {
            let sign = if r[(j, j)] < 0.0 { -1.0 } else { 1.0 };
            let v = (gain * sign * q[(i, j)]) as f32;
            // Tall: the matrix is Q itself; wide: its transpose.
            let (r_, c_) = if rows >= cols { (i, j) } else { (j, i) };
            out[r_ * cols + c_] = v;
        }
    }
    out
}

/// Initialises every layer of `mlp` orthogonally: gain `hidden_gain` for the
/// hidden layers, `output_gain` for the last; biases zero.
pub fn init_mlp(mlp: &mut Mlp, hidden_gain: f64, output_gain: f64, rng: &mut impl Rng) {
    for l in 0..mlp.layers() {
        let (k, n) = (mlp.sizes()[l], mlp.sizes()[l + 1]);
        let gain = if l + 1 == mlp.layers() {
            output_gain
        } else {
            hidden_gain
        };
        let w = orthogonal(k, n, gain, rng);
        let (w_at, b_at) = mlp.layer_offsets(l);
        mlp.params_mut()[w_at..b_at].copy_from_slice(&w);
        mlp.params_mut()[b_at..b_at + n].fill(0.0);
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    fn gram(m: &[f32], rows: usize, cols: usize, by_columns: bool) -> Vec<f64> {
        let n = if by_columns { cols } else { rows };
        let mut g = vec![0.0; n * n];
        for a in 0..n {
            for b in 0..n {
                g[a * n + b] = if by_columns {
                    (0..rows)
                        .map(|i| m[i * cols + a] as f64 * m[i * cols + b] as f64)
                        .sum()
                } else {
                    (0..cols)
                        .map(|j| m[a * cols + j] as f64 * m[b * cols + j] as f64)
                        .sum()
                };
            }
        }
        g
    }

    #[test]
    fn tall_and_wide_matrices_are_orthogonal_times_gain() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        for (rows, cols, by_columns) in [(7, 3, true), (3, 7, false), (5, 5, true)] {
            let gain = 2f64.sqrt();
            let m = orthogonal(rows, cols, gain, &mut rng);
            let g = gram(&m, rows, cols, by_columns);
            let n = rows.min(cols);
            for a in 0..n {
                for b in 0..n {
                    let want = if a == b { gain * gain } else { 0.0 };
                    assert!(
                        (g[a * n + b] - want).abs() < 1e-5,
                        "{rows}x{cols} G[{a},{b}]={}",
                        g[a * n + b]
                    );
                }
            }
        }
    }

    #[test]
    fn same_seed_same_weights() {
        let a = orthogonal(4, 6, 1.0, &mut ChaCha8Rng::seed_from_u64(9));
        let b = orthogonal(4, 6, 1.0, &mut ChaCha8Rng::seed_from_u64(9));
        let c = orthogonal(4, 6, 1.0, &mut ChaCha8Rng::seed_from_u64(10));
        assert_eq!(a, b);
        assert_ne!(a, c);
    }
}
