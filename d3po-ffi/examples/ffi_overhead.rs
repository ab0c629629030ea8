//! Quick FFI-overhead measurement without criterion (and without building the
//! trainer): `d3po_policy_act` through the C ABI vs `Policy::act_with`, same
//! model, same inputs; median of 7 rounds of N calls each.
//!
//! `cargo run --release -p d3po-ffi --example ffi_overhead -- MODEL [N]`
//! (MODEL e.g. from `cargo run --example fixture_model -- m.d3po 29 9 64,64 23`).
//! The criterion version is `cargo bench --bench ffi_act` in the root package.

use std::hint::black_box;
use std::time::Instant;

use d3po::{d3po_policy, d3po_policy_act, d3po_policy_free, d3po_policy_load, d3po_result};
use d3po_infer::{Policy, Preference, Scratch};

fn median_ns(mut f: impl FnMut(), n: u32) -> f64 {
    let mut rounds: Vec<f64> = (0..7)
        .map(|_| {
            let t = Instant::now();
            for _ in 0..n {
                f();
            }
            t.elapsed().as_nanos() as f64 / f64::from(n)
        })
        .collect();
    rounds.sort_by(f64::total_cmp);
    rounds[3]
}

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let model = args.first().ok_or("usage: ffi_overhead MODEL [N]")?;
    let n: u32 = match args.get(1) {
        Some(s) => s.parse()?,
        None => 200_000,
    };
    let bytes = std::fs::read(model)?;
    let mut storage = vec![0f32; bytes.len() / 4];
    let policy = Policy::from_bytes_into(&bytes, &mut storage)?;
    let obs: Vec<f32> = (0..policy.obs_dim())
        .map(|i| (i % 5) as f32 * 0.4 - 1.0)
        .collect();
    let pref = Preference::new(&vec![1.0; policy.pref_dim()])?;
    let mut out = vec![0f32; policy.action_len()];
    let mut out_c = out.clone();
    let mut scratch = Scratch::new();

    let mut handle: *mut d3po_policy = std::ptr::null_mut();
    // SAFETY: `bytes` is a live buffer of `bytes.len()` bytes; `handle` is a valid out-pointer.
    let rc = unsafe { d3po_policy_load(bytes.as_ptr(), bytes.len(), &mut handle) };
    if rc != d3po_result::D3PO_OK {
        return Err(format!("d3po_policy_load: {rc:?}").into());
    }
    let rust = median_ns(
        || {
            let _ = black_box(policy.act_with(
                &mut scratch,
                black_box(&obs),
                black_box(&pref),
                black_box(&mut out),
            ));
        },
        n,
    );
    let ffi = median_ns(
        || {
            // SAFETY: `handle` is live until freed below; `obs` and `out_c`
            // are live, non-overlapping buffers of the lengths passed.
            let rc = unsafe {
                d3po_policy_act(
                    handle,
                    black_box(obs.as_ptr()),
                    obs.len(),
                    out_c.as_mut_ptr(),
                    out_c.len(),
                )
            };
            black_box(rc);
        },
        n,
    );
    // SAFETY: `handle` came from d3po_policy_load and is freed once.
    unsafe { d3po_policy_free(handle) };
    if out != out_c {
        return Err("the C ABI and the Rust call disagree".into());
    }
    println!(
        "act {}+{}→{}: Rust act_with {rust:.1} ns, C ABI d3po_policy_act {ffi:.1} ns, overhead {:.1} ns",
        policy.obs_dim(),
        policy.pref_dim(),
        policy.action_len(),
        ffi - rust
    );
    Ok(())
}
