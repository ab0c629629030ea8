//! Single-sample `act` latency for the paper's actor shapes, against a naive
//! baseline in the same run (output-major dot products + `libm::tanhf`, the
//! layout most ports start from).
//!
//! `cargo bench --bench act`; with AVX2/FMA:
//! `RUSTFLAGS="-C target-cpu=x86-64-v3" cargo bench --bench act --target-dir target-v3`

use criterion::{Criterion, criterion_group, criterion_main};
use d3po_infer::{Policy, Preference, Scratch};
use fixtures::{Shape, SplitMix, random_model};
use std::hint::black_box;

/// Output-major copy of the same network, evaluated with dot products.
struct Naive {
    layers: Vec<(usize, usize, Vec<f32>, Vec<f32>)>,
    mean: Vec<f32>,
    inv_std: Vec<f32>,
    low: Vec<f32>,
    high: Vec<f32>,
}

impl Naive {
    fn new(policy: &Policy<'_>) -> Self {
        let l = policy.layout();
        let p = policy.params();
        let layers = (0..l.num_layers())
            .map(|k| {
                let (n_in, n_out) = l.layer_dims(k);
                let w = &p[l.weights(k)];
                let mut t = vec![0.0; n_in * n_out];
                for i in 0..n_in {
                    for o in 0..n_out {
                        t[o * n_in + i] = w[i * n_out + o];
                    }
                }
                (n_in, n_out, t, p[l.bias(k)].to_vec())
            })
            .collect();
        let inv_std = p[l.obs_var()]
            .iter()
            .map(|v| 1.0 / (v + 1e-8).sqrt())
            .collect();
        Naive {
            layers,
            mean: p[l.obs_mean()].to_vec(),
            inv_std,
            low: p[l.action_low()].to_vec(),
            high: p[l.action_high()].to_vec(),
        }
    }

    fn act(&self, obs: &[f32], pref: &[f32], out: &mut [f32]) {
        let mut x: Vec<f32> = obs
            .iter()
            .zip(&self.mean)
            .zip(&self.inv_std)
            .map(|((o, m), s)| ((o - m) * s).clamp(-10.0, 10.0))
            .collect();
        let sum: f32 = pref.iter().sum();
        x.extend(pref.iter().map(|w| w / sum));
        let last = self.layers.len() - 1;
        for (k, (n_in, n_out, w, b)) in self.layers.iter().enumerate() {
            let mut y = vec![0.0f32; *n_out];
            for o in 0..*n_out {
                let mut s = b[o];
                for i in 0..*n_in {
                    s += w[o * n_in + i] * x[i];
                }
                y[o] = if k < last { libm::tanhf(s) } else { s };
            }
            x = y;
        }
        for (k, a) in out.iter_mut().enumerate() {
            *a = x[k].clamp(
                self.low.get(k).copied().unwrap_or(f32::MIN),
                self.high.get(k).copied().unwrap_or(f32::MAX),
            );
        }
    }
}

fn bench_shape(c: &mut Criterion, name: &str, shape: Shape) {
    let bytes = random_model(&shape, 1);
    let mut storage = vec![0f32; bytes.len() / 4];
    let policy = Policy::from_bytes_into(&bytes, &mut storage).expect("fixture model loads");
    let mut rng = SplitMix(3);
    let obs: Vec<f32> = (0..policy.obs_dim()).map(|_| rng.symmetric(2.0)).collect();
    let pref: Vec<f32> = (0..policy.pref_dim())
        .map(|_| 0.1 + rng.uniform())
        .collect();
    let mut out = vec![0f32; policy.action_len()];
    let mut group = c.benchmark_group(format!("act/{name}"));
    group.bench_function("d3po-infer", |b| {
        b.iter(|| policy.act(black_box(&obs), black_box(&pref), black_box(&mut out)))
    });
    // The control-loop path: preference checked once, scratch reused.
    let checked = Preference::for_dim(&pref, policy.pref_dim()).expect("fixture preference");
    let mut scratch = Scratch::new();
    group.bench_function("d3po-infer-act_with", |b| {
        b.iter(|| {
            policy.act_with(
                &mut scratch,
                black_box(&obs),
                black_box(&checked),
                black_box(&mut out),
            )
        })
    });
    if let d3po_infer::ActionSpace::Continuous { .. } = policy.layout().action() {
        let naive = Naive::new(&policy);
        let mut out2 = vec![0f32; policy.action_len()];
        group.bench_function("naive-output-major-libm-tanh", |b| {
            b.iter(|| naive.act(black_box(&obs), black_box(&pref), black_box(&mut out2)))
        });
    }
    group.finish();
}

fn act(c: &mut Criterion) {
    bench_shape(
        c,
        "building-9d (29+9-64-64-23)",
        Shape::continuous(29, 9, &[64, 64], 23),
    );
    bench_shape(
        c,
        "humanoid-2d (348+2-64-64-17)",
        Shape::continuous(348, 2, &[64, 64], 17),
    );
    bench_shape(
        c,
        "minecart (7+3-64-64-6, discrete)",
        Shape::discrete(7, 3, &[64, 64], 6),
    );
}

criterion_group!(benches, act);
criterion_main!(benches);
