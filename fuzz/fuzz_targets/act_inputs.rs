//! A fixed valid model and arbitrary f32 bit patterns for observation,
//! preference, noise and buffer lengths: Ok or a precise Err, never a panic,
//! and an Ok action always lies within the bounds.
#![no_main]

use d3po_infer::format::{ActionSpace, Activation, Header, Layout, Squash, encoded_len, write_model};
use d3po_infer::Policy;
use libfuzzer_sys::fuzz_target;
use std::sync::OnceLock;

fn model() -> &'static (Vec<u8>, usize) {
    static MODEL: OnceLock<(Vec<u8>, usize)> = OnceLock::new();
    MODEL.get_or_init(|| {
        let header = Header {
            obs_dim: 5,
            pref_dim: 3,
            action: ActionSpace::Continuous { dim: 4, squash: Squash::Clip },
            hidden_layers: 2,
            hidden_sizes: [16, 16, 0, 0],
            activation: Activation::Tanh,
            obs_clip: 10.0,
            obs_epsilon: 1e-8,
            objectives: "a\nb\nc",
            env_id: "fuzz",
        };
        let layout = Layout::from_header(&header).unwrap();
        let mut params: Vec<f32> = (0..layout.param_count()).map(|i| ((i * 37 % 101) as f32 / 50.0) - 1.0).collect();
        for i in layout.obs_var() {
            params[i] = 1.0;
        }
        for (lo, hi) in layout.action_low().zip(layout.action_high()) {
            params[lo] = -1.0;
            params[hi] = 1.0;
        }
        let mut bytes = vec![0u8; encoded_len(&header).unwrap()];
        write_model(&header, &params, &mut bytes).unwrap();
        (bytes, layout.param_count())
    })
}

fuzz_target!(|data: &[u8]| {
    let (bytes, n) = model();
    let mut storage = vec![0f32; *n];
    let policy = Policy::from_bytes_into(bytes, &mut storage).unwrap();
    let floats: Vec<f32> = data.chunks_exact(4).map(|c| f32::from_le_bytes([c[0], c[1], c[2], c[3]])).collect();
    let split = |k: usize| floats.len().min(data.first().map_or(0, |&b| (b as usize >> k) % 8));
    let (obs, rest) = floats.split_at(split(0));
    let (pref, rest) = rest.split_at(split(3).min(rest.len()));
    let mut out = vec![0f32; data.get(1).map_or(4, |&b| b as usize % 6)];
    if policy.act(obs, pref, &mut out).is_ok() {
        assert!(out.iter().all(|a| (-1.0..=1.0).contains(a)));
    }
    let _ = policy.sample(obs, pref, rest, &mut out);
});
