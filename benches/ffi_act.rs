//! `act` through the C ABI (`d3po_policy_act` on a handle) against the direct
//! Rust call (`Policy::act_with` with a kept `Scratch` and checked ω), on the
//! building-9d shape: the cost of the boundary (NULL/length/alignment checks,
//! `catch_unwind`, handle indirection).
//!
//! `cargo bench --bench ffi_act`

use criterion::{Criterion, criterion_group, criterion_main};
use d3po_ffi::{d3po_policy, d3po_policy_act, d3po_policy_free, d3po_policy_load, d3po_result};
use d3po_infer::{Policy, Preference, Scratch};
use fixtures::{Shape, SplitMix, random_model};
use std::hint::black_box;

fn ffi_vs_rust(c: &mut Criterion) {
    let bytes = random_model(&Shape::continuous(29, 9, &[64, 64], 23), 1);
    let mut storage = vec![0f32; bytes.len() / 4];
    let policy = Policy::from_bytes_into(&bytes, &mut storage).unwrap();
    let mut rng = SplitMix(3);
    let obs: Vec<f32> = (0..policy.obs_dim()).map(|_| rng.symmetric(2.0)).collect();
    let uniform = vec![1.0f32; policy.pref_dim()];
    let pref = Preference::for_dim(&uniform, policy.pref_dim()).unwrap();
    let mut out = vec![0f32; policy.action_len()];
    let mut scratch = Scratch::new();

    let mut handle: *mut d3po_policy = std::ptr::null_mut();
    // SAFETY: `bytes` is a live slice of `bytes.len()` bytes; `handle` is a
    // valid out-pointer.
    let rc = unsafe { d3po_policy_load(bytes.as_ptr(), bytes.len(), &mut handle) };
    assert_eq!(rc, d3po_result::D3PO_OK);

    let mut group = c.benchmark_group("act building-9d (29+9-64-64-23)");
    group.bench_function("rust Policy::act_with", |b| {
        b.iter(|| {
            policy.act_with(
                &mut scratch,
                black_box(&obs),
                black_box(&pref),
                black_box(&mut out),
            )
        })
    });
    let mut out_c = vec![0f32; policy.action_len()];
    group.bench_function("C ABI d3po_policy_act", |b| {
        b.iter(|| {
            let (o, n) = (black_box(obs.as_ptr()), black_box(obs.len()));
            // SAFETY: `handle` is live (freed after the group); `obs` and
            // `out_c` are live, non-overlapping buffers of the given lengths.
            unsafe { d3po_policy_act(handle, o, n, out_c.as_mut_ptr(), out_c.len()) }
        })
    });
    group.finish();
    // Same numbers both ways (uniform ω is the handle's default).
    policy
        .act_with(&mut scratch, &obs, &pref, &mut out)
        .unwrap();
    assert_eq!(out, out_c);
    // SAFETY: `handle` came from d3po_policy_load and is freed once.
    unsafe { d3po_policy_free(handle) };
}

criterion_group!(benches, ffi_vs_rust);
criterion_main!(benches);
