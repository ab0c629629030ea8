//! Calls `act` in a loop, for instruction counting and profiling:
//! `valgrind --tool=callgrind target/release/examples/act_loop building 100000`.
//! Shapes: building (29+9-64-64-23), humanoid (348+2-64-64-17), minecart (discrete).

use d3po_infer::{Policy, Preference, Scratch};
use fixtures::{Shape, SplitMix, random_model};
use std::hint::black_box;

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let mut args = std::env::args().skip(1);
    let shape = match args.next().as_deref() {
        Some("humanoid") => Shape::continuous(348, 2, &[64, 64], 17),
        Some("minecart") => Shape::discrete(7, 3, &[64, 64], 6),
        _ => Shape::continuous(29, 9, &[64, 64], 23),
    };
    let n: usize = args
        .next()
        .map(|s| s.parse())
        .transpose()?
        .unwrap_or(100_000);
    let with_scratch = args.next().as_deref() == Some("scratch");
    let bytes = random_model(&shape, 1);
    let mut storage = vec![0f32; bytes.len() / 4];
    let policy = Policy::from_bytes_into(&bytes, &mut storage)?;
    let mut rng = SplitMix(3);
    let obs: Vec<f32> = (0..policy.obs_dim()).map(|_| rng.symmetric(2.0)).collect();
    let pref: Vec<f32> = (0..policy.pref_dim())
        .map(|_| 0.1 + rng.uniform())
        .collect();
    let checked = Preference::for_dim(&pref, policy.pref_dim())?;
    let mut out = vec![0f32; policy.action_len()];
    let mut scratch = Scratch::new();
    let t = std::time::Instant::now();
    for _ in 0..n {
        if with_scratch {
            policy.act_with(
                &mut scratch,
                black_box(&obs),
                black_box(&checked),
                black_box(&mut out),
            )?;
        } else {
            policy.act(black_box(&obs), black_box(&pref), black_box(&mut out))?;
        }
    }
    let dt = t.elapsed();
    eprintln!(
        "{n} calls, {:.1} ns/call, out[0] = {}",
        dt.as_nanos() as f64 / n as f64,
        out[0]
    );
    Ok(())
}
