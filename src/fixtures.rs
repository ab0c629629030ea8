//! Workspace root library: seeded random models of a given shape, shared by
//! the integration tests in `tests/`, the criterion benchmarks in `benches/`
//! and the examples.

// The README's Rust examples run as doc tests of this crate (`cargo test
// --doc`), so the README cannot drift from the API.
#[cfg(doctest)]
#[doc = include_str!("../README.md")]
pub struct ReadmeDoctests;

use d3po_infer::format::{
    ActionSpace, Activation, Header, Layout, Squash, encoded_len, write_model,
};

/// SplitMix64: tiny, seedable, good enough for fixture weights.
#[derive(Clone, Debug)]
pub struct SplitMix(pub u64);

impl SplitMix {
    /// Next 64 random bits.
    pub fn next_u64(&mut self) -> u64 {
        self.0 = self.0.wrapping_add(0x9E37_79B9_7F4A_7C15);
        let mut z = self.0;
        z = (z ^ (z >> 30)).wrapping_mul(0xBF58_476D_1CE4_E5B9);
        z = (z ^ (z >> 27)).wrapping_mul(0x94D0_49BB_1331_11EB);
        z ^ (z >> 31)
    }
    /// Uniform in [0, 1).
    pub fn uniform(&mut self) -> f32 {
        (self.next_u64() >> 40) as f32 / (1u64 << 24) as f32
    }
    /// Uniform in [-a, a).
    pub fn symmetric(&mut self, a: f32) -> f32 {
        (2.0 * self.uniform() - 1.0) * a
    }
}

/// The shape of a model to generate.
#[derive(Clone, Debug)]
pub struct Shape {
    /// Observation dimension.
    pub obs: u32,
    /// Preference dimension.
    pub pref: u32,
    /// Hidden widths.
    pub hidden: Vec<u32>,
    /// Action space.
    pub action: ActionSpace,
    /// Activation.
    pub activation: Activation,
}

impl Shape {
    /// obs + pref → hidden… → continuous(dim) with clipping, tanh hidden layers.
    pub fn continuous(obs: u32, pref: u32, hidden: &[u32], dim: u32) -> Self {
        Shape {
            obs,
            pref,
            hidden: hidden.to_vec(),
            action: ActionSpace::Continuous {
                dim,
                squash: Squash::Clip,
            },
            activation: Activation::Tanh,
        }
    }
    /// obs + pref → hidden… → discrete(n), tanh hidden layers.
    pub fn discrete(obs: u32, pref: u32, hidden: &[u32], n: u32) -> Self {
        Shape {
            obs,
            pref,
            hidden: hidden.to_vec(),
            action: ActionSpace::Discrete { n },
            activation: Activation::Tanh,
        }
    }
    /// The header this shape encodes to (objective names o0…, env id "fixture").
    pub fn header<'a>(&self, names: &'a str) -> Header<'a> {
        let mut sizes = [0u32; d3po_infer::limits::MAX_HIDDEN_LAYERS];
        sizes[..self.hidden.len()].copy_from_slice(&self.hidden);
        Header {
            obs_dim: self.obs,
            pref_dim: self.pref,
            action: self.action,
            hidden_layers: self.hidden.len() as u8,
            hidden_sizes: sizes,
            activation: self.activation,
            obs_clip: 10.0,
            obs_epsilon: 1e-8,
            objectives: names,
            env_id: "fixture",
        }
    }
}

/// Objective names `o0\no1…` for `d` objectives.
pub fn objective_names(d: u32) -> String {
    (0..d)
        .map(|i| format!("o{i}"))
        .collect::<Vec<_>>()
        .join("\n")
}

/// Random parameters for `layout`: weights ~ U(±1/√fan_in)·gain, obs mean
/// ~ U(±1), var ~ U(0.5, 2), bounds [-1, 1] (or wider), log-std ~ U(-1, 0).
pub fn random_params(layout: &Layout, seed: u64, gain: f32) -> Vec<f32> {
    let mut rng = SplitMix(seed);
    let mut p = vec![0.0f32; layout.param_count()];
    for i in layout.obs_mean() {
        p[i] = rng.symmetric(1.0);
    }
    for i in layout.obs_var() {
        p[i] = 0.5 + 1.5 * rng.uniform();
    }
    for (lo, hi) in layout.action_low().zip(layout.action_high()) {
        let half = 0.5 + rng.uniform();
        p[lo] = -half;
        p[hi] = half;
    }
    for i in layout.log_std() {
        p[i] = -rng.uniform();
    }
    for l in 0..layout.num_layers() {
        let (n_in, _) = layout.layer_dims(l);
        let a = gain / (n_in as f32).sqrt();
        for i in layout.weights(l) {
            p[i] = rng.symmetric(a);
        }
        for i in layout.bias(l) {
            p[i] = rng.symmetric(0.1);
        }
    }
    p
}

/// A complete model file for `shape` with random parameters.
pub fn random_model(shape: &Shape, seed: u64) -> Vec<u8> {
    let names = objective_names(shape.pref);
    let header = shape.header(&names);
    let layout = Layout::from_header(&header).expect("fixture shape within limits");
    let params = random_params(&layout, seed, 1.5);
    let mut buf = vec![0u8; encoded_len(&header).expect("fixture header encodes")];
    let n = write_model(&header, &params, &mut buf).expect("fixture writes");
    buf.truncate(n);
    buf
}
