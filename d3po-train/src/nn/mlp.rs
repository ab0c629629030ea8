//! A multi-layer perceptron: `tanh` after every layer but the last.

use super::matmul;
use super::simd::vectorised;
use anyhow::{bail, ensure};
use d3po_infer::fast_tanh;

/// Layer sizes and one flat parameter vector. Layer `l` occupies
/// `W_l` (`sizes[l] × sizes[l+1]`, input-major) followed by `b_l`.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Mlp {
    sizes: Vec<usize>,
    params: Vec<f32>,
}

/// What a forward pass keeps for the backward pass, reusable across calls.
#[derive(Default, Debug)]
pub struct MlpCache {
    rows: usize,
    /// `acts[0]` is the input, `acts[l]` the output of layer `l - 1`.
    acts: Vec<Vec<f32>>,
    delta: Vec<f32>,
    delta_prev: Vec<f32>,
}

impl MlpCache {
    /// The output of the last forward pass, `[rows × output_dim]`.
    pub fn output(&self) -> &[f32] {
        self.acts.last().map_or(&[], |a| a.as_slice())
    }

    /// Rows of the last forward pass.
    pub fn rows(&self) -> usize {
        self.rows
    }
}

impl Mlp {
    /// A network with all parameters zero (see [`super::init`]).
    pub fn new(sizes: &[usize]) -> anyhow::Result<Self> {
        ensure!(
            sizes.len() >= 2,
            "an MLP needs an input and an output size, got {sizes:?}"
        );
        if let Some(z) = sizes.iter().position(|&s| s == 0) {
            bail!("layer size {z} is zero in {sizes:?}");
        }
        let count = sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum();
        Ok(Self {
            sizes: sizes.to_vec(),
            params: vec![0.0; count],
        })
    }

    /// Checks a deserialised network against the layer sizes it must have:
    /// the sizes themselves, the parameter count they imply, and finite
    /// parameters. Call it before anything else on an `Mlp` read from a file
    /// (the accessors below assume at least two sizes). The error names the field.
    pub fn check(&self, sizes: &[usize]) -> anyhow::Result<()> {
        ensure!(
            self.sizes == sizes,
            "sizes {:?} differ from the {sizes:?} the config and env give",
            self.sizes
        );
        let count: usize = sizes.windows(2).map(|w| w[0] * w[1] + w[1]).sum();
        ensure!(
            self.params.len() == count,
            "params has {} entries, sizes {sizes:?} need {count}",
            self.params.len()
        );
        if let Some(i) = self.params.iter().position(|p| !p.is_finite()) {
            bail!("params[{i}] = {} is not finite", self.params[i]);
        }
        Ok(())
    }

    pub fn sizes(&self) -> &[usize] {
        &self.sizes
    }

    pub fn input_dim(&self) -> usize {
        self.sizes[0]
    }

    pub fn output_dim(&self) -> usize {
        self.sizes[self.sizes.len() - 1]
    }

    pub fn layers(&self) -> usize {
        self.sizes.len() - 1
    }

    pub fn params(&self) -> &[f32] {
        &self.params
    }

    pub fn params_mut(&mut self) -> &mut [f32] {
        &mut self.params
    }

    /// Offsets of `W_l` and `b_l` in [`params`](Self::params).
    pub fn layer_offsets(&self, l: usize) -> (usize, usize) {
        let start: usize = self
            .sizes
            .windows(2)
            .take(l)
            .map(|w| w[0] * w[1] + w[1])
            .sum();
        (start, start + self.sizes[l] * self.sizes[l + 1])
    }

    /// Forward pass over `rows` inputs (`x` is `[rows × input_dim]`); the
    /// output is [`MlpCache::output`].
    pub fn forward<'c>(&self, x: &[f32], rows: usize, cache: &'c mut MlpCache) -> &'c [f32] {
        assert_eq!(x.len(), rows * self.input_dim(), "MLP input shape");
        cache.rows = rows;
        cache.acts.resize_with(self.sizes.len(), Vec::new);
        cache.acts[0].clear();
        cache.acts[0].extend_from_slice(x);
        for l in 0..self.layers() {
            let (k, n) = (self.sizes[l], self.sizes[l + 1]);
            let (w_at, b_at) = self.layer_offsets(l);
            let (done, rest) = cache.acts.split_at_mut(l + 1);
            let y = &mut rest[0];
            y.resize(rows * n, 0.0);
            matmul::forward(&done[l], &self.params[w_at..b_at], y, rows, k, n);
            let b = &self.params[b_at..b_at + n];
            if l + 1 < self.layers() {
                // The same rational tanh as d3po-infer (|error| ≤ 1e-6), so
                // training and deployment compute the same network; it also
                // vectorises, libm's tanhf does not.
                vectorised(
                    #[inline(always)]
                    || {
                        for row in y.chunks_exact_mut(n) {
                            for (v, &bv) in row.iter_mut().zip(b) {
                                *v = fast_tanh(*v + bv);
                            }
                        }
                    },
                );
            } else {
                for row in y.chunks_exact_mut(n) {
                    for (v, &bv) in row.iter_mut().zip(b) {
                        *v += bv;
                    }
                }
            }
        }
        cache.output()
    }

    /// Backward pass of the last [`forward`](Self::forward) into `cache`:
    /// given `d_out = ∂L/∂output` (`[rows × output_dim]`), **adds** ∂L/∂θ to
    /// `grads` (same layout as the parameters).
    pub fn backward(&self, cache: &mut MlpCache, d_out: &[f32], grads: &mut [f32]) {
        let rows = cache.rows;
        assert_eq!(
            d_out.len(),
            rows * self.output_dim(),
            "MLP output-gradient shape"
        );
        assert_eq!(grads.len(), self.params.len(), "gradient buffer length");
        cache.delta.clear();
        cache.delta.extend_from_slice(d_out);
        for l in (0..self.layers()).rev() {
            let (k, n) = (self.sizes[l], self.sizes[l + 1]);
            let (w_at, b_at) = self.layer_offsets(l);
            let x = &cache.acts[l];
            matmul::weight_grad(x, &cache.delta, &mut grads[w_at..b_at], rows, k, n);
            let db = &mut grads[b_at..b_at + n];
            let delta = &cache.delta;
            vectorised(
                #[inline(always)]
                || {
                    for row in delta.chunks_exact(n) {
                        for (g, &d) in db.iter_mut().zip(row) {
                            *g += d;
                        }
                    }
                },
            );
            if l == 0 {
                break; // no gradient with respect to the input is needed
            }
            cache.delta_prev.resize(rows * k, 0.0);
            matmul::input_grad(
                &cache.delta,
                &self.params[w_at..b_at],
                &mut cache.delta_prev,
                rows,
                k,
                n,
            );
            // Through the tanh that produced this layer's input: 1 - h².
            let delta_prev = &mut cache.delta_prev;
            vectorised(
                #[inline(always)]
                || {
                    for (d, &h) in delta_prev.iter_mut().zip(x) {
                        *d *= 1.0 - h * h;
                    }
                },
            );
            std::mem::swap(&mut cache.delta, &mut cache.delta_prev);
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn net(seed: u32) -> Mlp {
        let mut m = Mlp::new(&[3, 5, 4, 2]).unwrap();
        for (i, p) in m.params_mut().iter_mut().enumerate() {
            *p = ((i as f32 + seed as f32) * 0.731).sin() * 0.6;
        }
        m
    }

    /// Plain loops in f64: the reference the faer path is checked against.
    fn reference(m: &Mlp, x: &[f64]) -> Vec<f64> {
        let mut h = x.to_vec();
        for l in 0..m.layers() {
            let (k, n) = (m.sizes()[l], m.sizes()[l + 1]);
            let (w, b) = m.layer_offsets(l);
            let mut y: Vec<f64> = (0..n).map(|o| m.params()[b + o] as f64).collect();
            for (i, &hi) in h.iter().enumerate().take(k) {
                for (o, yo) in y.iter_mut().enumerate() {
                    *yo += hi * m.params()[w + i * n + o] as f64;
                }
            }
            if l + 1 < m.layers() {
                y.iter_mut().for_each(|v| *v = v.tanh());
            }
            h = y;
        }
        h
    }

    #[test]
    fn forward_matches_plain_loops() {
        let m = net(1);
        let x: Vec<f32> = (0..12).map(|i| (i as f32 * 0.37).cos()).collect();
        let mut cache = MlpCache::default();
        let out = m.forward(&x, 4, &mut cache).to_vec();
        for r in 0..4 {
            let xr: Vec<f64> = x[r * 3..r * 3 + 3].iter().map(|&v| v as f64).collect();
            for (a, b) in out[r * 2..r * 2 + 2].iter().zip(reference(&m, &xr)) {
                assert!((*a as f64 - b).abs() < 1e-5, "{a} vs {b}");
            }
        }
    }

    #[test]
    fn backward_matches_central_differences() {
        // L = Σ c ⊙ output, so ∂L/∂output = c.
        let m = net(2);
        let rows = 3;
        let x: Vec<f32> = (0..rows * 3).map(|i| (i as f32 * 0.53).sin()).collect();
        let c: Vec<f64> = (0..rows * 2).map(|i| 1.0 - 0.3 * i as f64).collect();
        let loss = |m: &Mlp| -> f64 {
            (0..rows)
                .flat_map(|r| {
                    let xr: Vec<f64> = x[r * 3..r * 3 + 3].iter().map(|&v| v as f64).collect();
                    reference(m, &xr)
                })
                .zip(&c)
                .map(|(o, c)| o * c)
                .sum()
        };
        let mut cache = MlpCache::default();
        m.forward(&x, rows, &mut cache);
        let mut grads = vec![0.0; m.params().len()];
        let d_out: Vec<f32> = c.iter().map(|&v| v as f32).collect();
        m.backward(&mut cache, &d_out, &mut grads);
        for (i, &analytic) in grads.iter().enumerate() {
            let h = 1e-3f32;
            let mut plus = m.clone();
            plus.params_mut()[i] += h;
            let mut minus = m.clone();
            minus.params_mut()[i] -= h;
            let numeric = (loss(&plus) - loss(&minus)) / (2.0 * h as f64);
            assert!(
                (analytic as f64 - numeric).abs() < 2e-3,
                "param {i}: {analytic} vs {numeric}"
            );
        }
        // Backward accumulates.
        m.forward(&x, rows, &mut cache);
        let before = grads.clone();
        m.backward(&mut cache, &d_out, &mut grads);
        for (a, b) in grads.iter().zip(&before) {
            assert!((a - 2.0 * b).abs() <= 1e-5 * b.abs().max(1.0));
        }
    }

    /// The actor's two diversity branches share one pass over stacked rows:
    /// its gradient must be the sum of the two separate passes' gradients.
    #[test]
    fn backward_over_stacked_rows_sums_the_parts() {
        let m = net(3);
        let (xa, xb): (Vec<f32>, Vec<f32>) = (
            (0..6).map(|i| (i as f32 * 0.41).sin()).collect(),
            (0..9).map(|i| (i as f32 * 0.77).cos()).collect(),
        );
        let (da, db): (Vec<f32>, Vec<f32>) = (
            (0..4).map(|i| 0.5 - 0.2 * i as f32).collect(),
            (0..6).map(|i| (i as f32 * 1.3).sin()).collect(),
        );
        let mut cache = MlpCache::default();
        let mut parts = vec![0.0; m.params().len()];
        m.forward(&xa, 2, &mut cache);
        m.backward(&mut cache, &da, &mut parts);
        m.forward(&xb, 3, &mut cache);
        m.backward(&mut cache, &db, &mut parts);
        let stacked_x: Vec<f32> = xa.iter().chain(&xb).copied().collect();
        let stacked_d: Vec<f32> = da.iter().chain(&db).copied().collect();
        let mut stacked = vec![0.0; m.params().len()];
        m.forward(&stacked_x, 5, &mut cache);
        m.backward(&mut cache, &stacked_d, &mut stacked);
        for (a, b) in stacked.iter().zip(&parts) {
            assert!((a - b).abs() <= 1e-5 * b.abs().max(1.0), "{a} vs {b}");
        }
    }

    #[test]
    fn sizes_are_checked() {
        assert!(Mlp::new(&[3]).is_err());
        assert!(Mlp::new(&[3, 0, 2]).is_err());
        assert_eq!(
            Mlp::new(&[3, 4, 2]).unwrap().params().len(),
            3 * 4 + 4 + 4 * 2 + 2
        );
    }
}
