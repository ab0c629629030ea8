//! The Rust twin of examples/c/hvac_controller.c: the same pipe protocol
//! (observation line in, action line out), on d3po-infer directly.
//!
//! `cargo run --release --example building_sim -- 600 50 \
//!     target/release/examples/hvac_controller model.d3po SERVICE`
//! then, from another shell: `d3po-train pref set --service SERVICE w1,…,w9`.

use std::io::{BufRead, Write};

use d3po_infer::ipc::{PrefSubscriber, PrefUpdate};
use d3po_infer::{Policy, Preference, Scratch};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let [model, service] = args.as_slice() else {
        return Err("usage: hvac_controller MODEL SERVICE".into());
    };
    let bytes = std::fs::read(model).map_err(|e| format!("{model}: {e}"))?;
    let mut storage = vec![0f32; bytes.len() / 4];
    let policy = Policy::from_bytes_into(&bytes, &mut storage)?;
    let (obs_dim, pref_dim) = (policy.obs_dim(), policy.pref_dim());
    let mut pref = Preference::new(&vec![1.0; pref_dim])?;
    d3po_infer::ipc::log_errors_only();
    let mut sub = PrefSubscriber::open(service)?;
    let mut scratch = Scratch::new();
    let mut obs = vec![0f32; obs_dim];
    let mut action = vec![0f32; policy.action_len()];
    eprintln!("hvac_controller (Rust): preferences from service '{service}'");

    let stdout = std::io::stdout();
    let mut out = stdout.lock();
    for (tick, line) in std::io::stdin().lock().lines().enumerate() {
        let line = line?;
        for (o, word) in obs.iter_mut().zip(line.split_whitespace()) {
            *o = word.parse()?;
        }
        let changed = match sub.poll() {
            PrefUpdate::Unchanged => None,
            PrefUpdate::Changed { seq, pref: new } => {
                match Preference::for_dim(new.as_slice(), pref_dim) {
                    Ok(p) => {
                        pref = p;
                        Some(seq)
                    }
                    Err(e) => {
                        eprintln!(
                            "tick {tick}: update {seq} rejected ({e}); keeping the previous one"
                        );
                        None
                    }
                }
            }
            PrefUpdate::Rejected { seq, error } => {
                eprintln!("tick {tick}: update {seq} rejected ({error}); keeping the previous one");
                None
            }
        };
        policy.act_with(&mut scratch, &obs, &pref, &mut action)?;
        let mean = action.iter().sum::<f32>() / action.len() as f32;
        if let Some(seq) = changed {
            eprintln!(
                "tick {tick}: applied preference update {seq}: {:?} -> mean action {mean:.4}",
                pref.as_slice()
            );
        } else if tick % 50 == 0 {
            eprintln!(
                "tick {tick}: mean action {mean:.4} (update {})",
                sub.last_seq()
            );
        }
        let text: Vec<String> = action.iter().map(|a| a.to_string()).collect();
        writeln!(out, "{}", text.join(" "))?;
        out.flush()?;
    }
    Ok(())
}
