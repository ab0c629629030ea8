//! d3po-infer against an independent f64 reference written here with plain
//! loops and its own reading of the parameter order in docs/MODEL_FORMAT.md.

use d3po_infer::format::{Layout, encoded_len, write_model};
use d3po_infer::{ActionSpace, Activation, Error, Policy, Squash};
use fixtures::{Shape, SplitMix, objective_names, random_params};

/// Documented tolerance of d3po-infer on actions (fast tanh + f32 arithmetic).
const TOL: f64 = 1e-4;

/// The network as plain f64 arrays, sliced from the blob by the documented order.
struct Reference {
    obs: usize,
    pref: usize,
    widths: Vec<usize>,
    mean: Vec<f64>,
    var: Vec<f64>,
    low: Vec<f64>,
    high: Vec<f64>,
    log_std: Vec<f64>,
    layers: Vec<(Vec<f64>, Vec<f64>)>,
    activation: Activation,
}

impl Reference {
    fn new(shape: &Shape, blob: &[f32]) -> Self {
        let mut at = 0usize;
        let mut take = |n: usize| {
            let v: Vec<f64> = blob[at..at + n].iter().map(|&x| x as f64).collect();
            at += n;
            v
        };
        let (obs, pref) = (shape.obs as usize, shape.pref as usize);
        let out = match shape.action {
            ActionSpace::Continuous { dim, .. } => dim as usize,
            ActionSpace::Discrete { n } => n as usize,
        };
        let mean = take(obs);
        let var = take(obs);
        let (low, high, log_std) = match shape.action {
            ActionSpace::Continuous { .. } => (take(out), take(out), take(out)),
            ActionSpace::Discrete { .. } => (vec![], vec![], vec![]),
        };
        let mut widths = vec![obs + pref];
        widths.extend(shape.hidden.iter().map(|&h| h as usize));
        widths.push(out);
        let mut layers = Vec::new();
        for l in 0..widths.len() - 1 {
            let w = take(widths[l] * widths[l + 1]);
            let b = take(widths[l + 1]);
            layers.push((w, b));
        }
        assert_eq!(at, blob.len(), "reference consumed the whole blob");
        Reference {
            obs,
            pref,
            widths,
            mean,
            var,
            low,
            high,
            log_std,
            layers,
            activation: shape.activation,
        }
    }

    fn forward(&self, obs: &[f32], pref: &[f32]) -> Vec<f64> {
        let sum: f64 = pref.iter().map(|&w| w as f64).sum();
        let mut x: Vec<f64> = (0..self.obs)
            .map(|i| {
                ((obs[i] as f64 - self.mean[i]) / (self.var[i] + 1e-8).sqrt()).clamp(-10.0, 10.0)
            })
            .collect();
        x.extend(pref.iter().map(|&w| w as f64 / sum));
        assert_eq!(x.len(), self.obs + self.pref);
        for (l, (w, b)) in self.layers.iter().enumerate() {
            let (n_in, n_out) = (self.widths[l], self.widths[l + 1]);
            let mut y = b.clone();
            for o in 0..n_out {
                for i in 0..n_in {
                    y[o] += x[i] * w[i * n_out + o];
                }
            }
            if l + 1 < self.layers.len() {
                for v in &mut y {
                    *v = match self.activation {
                        Activation::Tanh => v.tanh(),
                        Activation::Relu => v.max(0.0),
                    };
                }
            }
            x = y;
        }
        x
    }

    fn squash(&self, squash: Squash, raw: &[f64]) -> Vec<f64> {
        raw.iter()
            .enumerate()
            .map(|(k, &m)| match squash {
                Squash::Clip => m.clamp(self.low[k], self.high[k]),
                Squash::Tanh => self.low[k] + 0.5 * (m.tanh() + 1.0) * (self.high[k] - self.low[k]),
                Squash::Identity => m,
            })
            .collect()
    }
}

fn build(shape: &Shape, seed: u64) -> (Vec<u8>, Vec<f32>) {
    let names = objective_names(shape.pref);
    let header = shape.header(&names);
    let layout = Layout::from_header(&header).unwrap();
    let params = random_params(&layout, seed, 1.5);
    let mut bytes = vec![0u8; encoded_len(&header).unwrap()];
    write_model(&header, &params, &mut bytes).unwrap();
    (bytes, params)
}

fn random_inputs(rng: &mut SplitMix, shape: &Shape) -> (Vec<f32>, Vec<f32>) {
    let obs = (0..shape.obs).map(|_| rng.symmetric(3.0)).collect();
    // Unnormalised preferences, sometimes with zeros, exercise normalisation.
    let pref = (0..shape.pref)
        .map(|i| {
            if i > 0 && rng.uniform() < 0.2 {
                0.0
            } else {
                0.1 + rng.uniform()
            }
        })
        .collect();
    (obs, pref)
}

fn shapes() -> Vec<(&'static str, Shape)> {
    let mut tanh_squash = Shape::continuous(5, 2, &[16, 8], 3);
    tanh_squash.action = ActionSpace::Continuous {
        dim: 3,
        squash: Squash::Tanh,
    };
    let mut relu = Shape::continuous(6, 3, &[32, 32, 32], 4);
    relu.activation = Activation::Relu;
    vec![
        ("building-9d", Shape::continuous(29, 9, &[64, 64], 23)),
        ("humanoid-2d", Shape::continuous(348, 2, &[64, 64], 17)),
        ("authors-256", Shape::continuous(11, 2, &[256, 256], 3)),
        ("minecart", Shape::discrete(7, 3, &[64, 64], 6)),
        ("dst", Shape::discrete(2, 2, &[64, 64], 4)),
        ("linear", Shape::continuous(3, 2, &[], 2)),
        ("tanh-squash", tanh_squash),
        ("relu-3-layers", relu),
        ("odd-widths", Shape::continuous(1, 1, &[7, 130], 97)),
        // First layers narrower than a wide block, with observations left
        // over after the accumulator sets (once read the ω rows for them).
        ("narrow-first-layer", Shape::continuous(29, 9, &[8], 23)),
        ("narrow-24", Shape::discrete(13, 3, &[24, 8], 5)),
    ]
}

#[test]
fn actions_match_f64_reference() {
    let mut rng = SplitMix(7);
    let mut worst = 0.0f64;
    for (name, shape) in shapes() {
        for seed in 0..3 {
            let (bytes, params) = build(&shape, seed);
            let mut storage = vec![0f32; params.len()];
            let policy = Policy::from_bytes_into(&bytes, &mut storage).unwrap();
            let reference = Reference::new(&shape, &params);
            for _ in 0..20 {
                let (obs, pref) = random_inputs(&mut rng, &shape);
                let raw = reference.forward(&obs, &pref);
                let mut out = vec![0f32; policy.action_len()];
                policy.act(&obs, &pref, &mut out).unwrap();
                match shape.action {
                    ActionSpace::Continuous { squash, .. } => {
                        let expected = reference.squash(squash, &raw);
                        for (k, (&a, &e)) in out.iter().zip(&expected).enumerate() {
                            worst = worst.max((a as f64 - e).abs());
                            assert!(
                                (a as f64 - e).abs() <= TOL,
                                "{name} seed {seed} action {k}: {a} vs {e}"
                            );
                        }
                    }
                    ActionSpace::Discrete { .. } => {
                        let mut order: Vec<usize> = (0..raw.len()).collect();
                        order.sort_by(|&a, &b| raw[b].total_cmp(&raw[a]));
                        // Skip near-ties, which f32 may legitimately order differently.
                        if raw[order[0]] - raw[order[1]] > TOL {
                            assert_eq!(out[0] as usize, order[0], "{name} seed {seed}");
                            assert_eq!(policy.act_discrete(&obs, &pref).unwrap(), order[0]);
                        }
                    }
                }
            }
        }
    }
    eprintln!("max |action - f64 reference| = {worst:.3e}");
}

#[test]
fn samples_match_f64_reference() {
    let mut rng = SplitMix(11);
    for (name, shape) in shapes() {
        let (bytes, params) = build(&shape, 5);
        let mut storage = vec![0f32; params.len()];
        let policy = Policy::from_bytes_into(&bytes, &mut storage).unwrap();
        let reference = Reference::new(&shape, &params);
        for _ in 0..20 {
            let (obs, pref) = random_inputs(&mut rng, &shape);
            let noise: Vec<f32> = (0..policy.noise_len()).map(|_| rng.uniform()).collect();
            let mut out = vec![0f32; policy.action_len()];
            policy.sample(&obs, &pref, &noise, &mut out).unwrap();
            let raw = reference.forward(&obs, &pref);
            match shape.action {
                ActionSpace::Continuous { squash, .. } => {
                    let noisy: Vec<f64> = raw
                        .iter()
                        .enumerate()
                        .map(|(k, &m)| {
                            let (u1, u2) =
                                (noise[2 * (k / 2)] as f64, noise[2 * (k / 2) + 1] as f64);
                            let r = (-2.0 * (1.0 - u1).ln()).sqrt();
                            let theta = 2.0 * std::f64::consts::PI * u2;
                            let z = if k % 2 == 0 {
                                r * theta.cos()
                            } else {
                                r * theta.sin()
                            };
                            m + reference.log_std[k].exp() * z
                        })
                        .collect();
                    let expected = reference.squash(squash, &noisy);
                    for (k, (&a, &e)) in out.iter().zip(&expected).enumerate() {
                        // Box–Muller in f32 adds ~1e-6 relative error per draw.
                        assert!(
                            (a as f64 - e).abs() <= 1e-3,
                            "{name} sample {k}: {a} vs {e}"
                        );
                    }
                }
                ActionSpace::Discrete { .. } => {
                    let max = raw.iter().cloned().fold(f64::MIN, f64::max);
                    let p: Vec<f64> = raw.iter().map(|&z| (z - max).exp()).collect();
                    let total: f64 = p.iter().sum();
                    let mut cumulative = 0.0;
                    let target = noise[0] as f64 * total;
                    let expected = p
                        .iter()
                        .position(|&pk| {
                            cumulative += pk;
                            target < cumulative
                        })
                        .unwrap_or(p.len() - 1);
                    // Skip draws that land within rounding of a bucket edge.
                    let mut edge = 0.0;
                    let near_edge = p.iter().any(|&pk| {
                        edge += pk;
                        (edge - target).abs() < 1e-4 * total
                    });
                    if !near_edge {
                        assert_eq!(out[0] as usize, expected, "{name}");
                    }
                }
            }
        }
    }
}

#[test]
fn zero_copy_and_copying_loaders_agree() {
    let shape = Shape::continuous(29, 9, &[64, 64], 23);
    let (bytes, params) = build(&shape, 1);
    // Place the file in f32-aligned memory so zero-copy works.
    let mut words = vec![0u32; bytes.len().div_ceil(4)];
    let aligned: &mut [u8] = bytemuck_bytes(&mut words, bytes.len());
    aligned.copy_from_slice(&bytes);
    let borrowed = Policy::from_bytes(aligned).unwrap();
    let mut storage = vec![0f32; params.len() + 10];
    let copied = Policy::from_bytes_into(&bytes, &mut storage).unwrap();
    assert_eq!(borrowed.params(), copied.params());
    assert_eq!(borrowed.params(), &params[..]);
    // Misaligned by one byte: zero-copy refuses, copying works.
    let mut shifted = vec![0u8; bytes.len() + 1];
    // Offset 1 is misaligned unless the buffer sits at 3 mod 4; then offset 0 is.
    let start = if (shifted.as_ptr() as usize + 1).is_multiple_of(4) {
        0
    } else {
        1
    };
    shifted[start..start + bytes.len()].copy_from_slice(&bytes);
    let slice = &shifted[start..start + bytes.len()];
    assert!(!(slice.as_ptr() as usize).is_multiple_of(4));
    assert_eq!(Policy::from_bytes(slice).unwrap_err(), Error::Misaligned);
    let mut small = vec![0f32; params.len() - 1];
    assert_eq!(
        Policy::from_bytes_into(&bytes, &mut small).unwrap_err(),
        Error::BufferTooSmall {
            needed: params.len(),
            len: params.len() - 1
        }
    );
}

fn bytemuck_bytes(words: &mut [u32], len: usize) -> &mut [u8] {
    let bytes: &mut [u8] = bytemuck::cast_slice_mut(words);
    &mut bytes[..len]
}

#[test]
fn evaluation_errors_are_precise() {
    let shape = Shape::continuous(4, 3, &[8], 2);
    let (bytes, params) = build(&shape, 2);
    let mut storage = vec![0f32; params.len()];
    let p = Policy::from_bytes_into(&bytes, &mut storage).unwrap();
    let obs = [0.1f32, 0.2, 0.3, 0.4];
    let pref = [0.2f32, 0.3, 0.5];
    let mut out = [0f32; 2];
    assert!(p.act(&obs, &pref, &mut out).is_ok());
    assert_eq!(
        p.act(&obs[..3], &pref, &mut out),
        Err(Error::ObsLength {
            expected: 4,
            found: 3
        })
    );
    assert_eq!(
        p.act(&[0.1, f32::NAN, 0.3, 0.4], &pref, &mut out),
        Err(Error::ObsNonFinite { index: 1 })
    );
    assert_eq!(
        p.act(&[0.1, 0.2, f32::INFINITY, 0.4], &pref, &mut out),
        Err(Error::ObsNonFinite { index: 2 })
    );
    assert_eq!(
        p.act(&obs, &pref[..2], &mut out),
        Err(Error::PrefLength {
            expected: 3,
            found: 2
        })
    );
    assert_eq!(
        p.act(&obs, &[0.2, f32::NAN, 0.5], &mut out),
        Err(Error::PrefNonFinite { index: 1 })
    );
    assert_eq!(
        p.act(&obs, &[0.2, 0.3, f32::NEG_INFINITY], &mut out),
        Err(Error::PrefNonFinite { index: 2 })
    );
    assert_eq!(
        p.act(&obs, &[0.2, -0.3, 0.5], &mut out),
        Err(Error::PrefNegative { index: 1 })
    );
    assert_eq!(
        p.act(&obs, &[0.0, 0.0, 0.0], &mut out),
        Err(Error::PrefZero)
    );
    assert_eq!(
        p.act(&obs, &pref, &mut [0f32; 3]),
        Err(Error::OutputLength {
            expected: 2,
            found: 3
        })
    );
    assert_eq!(p.act_discrete(&obs, &pref), Err(Error::WrongActionKind));
    assert_eq!(
        p.sample(&obs, &pref, &[0.5], &mut out),
        Err(Error::NoiseLength {
            expected: 2,
            found: 1
        })
    );
    assert_eq!(
        p.sample(&obs, &pref, &[0.5, 1.0], &mut out),
        Err(Error::NoiseOutOfRange { index: 1 })
    );
    assert_eq!(
        p.sample(&obs, &pref, &[-0.5, 0.5], &mut out),
        Err(Error::NoiseOutOfRange { index: 0 })
    );
    // Unnormalised preference gives the same action as its normalised form.
    let mut a = [0f32; 2];
    let mut b = [0f32; 2];
    p.act(&obs, &[2.0, 3.0, 5.0], &mut a).unwrap();
    p.act(&obs, &[0.2, 0.3, 0.5], &mut b).unwrap();
    assert_eq!(a, b);
    // A failed call leaves the output untouched.
    let mut untouched = [7f32; 2];
    let _ = p.act(&obs, &[0.0, 0.0, 0.0], &mut untouched);
    assert_eq!(untouched, [7.0, 7.0]);
}

#[test]
fn overflowing_weights_report_non_finite_output() {
    let shape = Shape::continuous(2, 2, &[], 1);
    let names = objective_names(2);
    let header = shape.header(&names);
    let layout = Layout::from_header(&header).unwrap();
    let mut params = random_params(&layout, 0, 1.0);
    for i in layout.weights(0) {
        params[i] = f32::MAX;
    }
    let p = Policy::new(layout, &params).unwrap();
    let mut out = [0f32; 1];
    assert_eq!(
        p.act(&[5.0, 5.0], &[0.5, 0.5], &mut out),
        Err(Error::NonFiniteOutput { index: 0 })
    );
}
