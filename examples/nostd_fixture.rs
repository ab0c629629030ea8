//! Writes the model embedded by the no_std proof and prints the action the
//! freestanding program must print (same inputs, std Rust).
//!
//! `cargo run --example nostd_fixture -- OUT.d3po`

use d3po_infer::Policy;
use fixtures::{Shape, random_model};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let path = std::env::args()
        .nth(1)
        .ok_or("usage: nostd_fixture OUT.d3po")?;
    // The Building-9d actor shape: 29 obs + 9 prefs → 64 → 64 → 23.
    let bytes = random_model(&Shape::continuous(29, 9, &[64, 64], 23), 2026);
    std::fs::write(&path, &bytes)?;
    let mut storage = vec![0f32; bytes.len() / 4];
    let policy = Policy::from_bytes_into(&bytes, &mut storage)?;
    let obs: Vec<f32> = (0..policy.obs_dim())
        .map(|i| (i as f32 - 3.0) / 4.0)
        .collect();
    let pref = vec![1.0f32; policy.pref_dim()];
    let mut action = vec![0f32; policy.action_len()];
    policy.act(&obs, &pref, &mut action)?;
    print!("action");
    for a in &action {
        print!(" {a:.6}");
    }
    println!();
    Ok(())
}
