//! Writes a random but valid model file of a chosen shape, e.g. to test an
//! integration before a trained model exists, or to seed the fuzzer.
//!
//! `cargo run --example fixture_model -- OUT.d3po OBS PREF HIDDEN[,HIDDEN…] ACTIONS [discrete|continuous] [SEED]`
//! e.g. `… -- small.d3po 3 2 8,8 2` (continuous, 2-d action, clipped to [-1, 1]).

use fixtures::{Shape, random_model};

fn main() -> Result<(), Box<dyn std::error::Error>> {
    let usage =
        "usage: fixture_model OUT OBS PREF HIDDEN[,HIDDEN…] ACTIONS [discrete|continuous] [SEED]";
    let args: Vec<String> = std::env::args().skip(1).collect();
    if args.len() < 5 {
        return Err(usage.into());
    }
    let obs: u32 = args[1].parse().map_err(|e| format!("OBS: {e}"))?;
    let pref: u32 = args[2].parse().map_err(|e| format!("PREF: {e}"))?;
    let hidden = args[3]
        .split(',')
        .map(|h| h.parse::<u32>().map_err(|e| format!("HIDDEN `{h}`: {e}")))
        .collect::<Result<Vec<_>, _>>()?;
    let actions: u32 = args[4].parse().map_err(|e| format!("ACTIONS: {e}"))?;
    let mut rest = args[5..].iter().peekable();
    let kind = rest.next_if(|a| matches!(a.as_str(), "discrete" | "continuous"));
    let discrete = kind.is_some_and(|k| k == "discrete");
    let seed: u64 = match rest.next() {
        Some(s) => s.parse().map_err(|e| format!("SEED: {e}"))?,
        None => 1,
    };
    let shape = if discrete {
        Shape::discrete(obs, pref, &hidden, actions)
    } else {
        Shape::continuous(obs, pref, &hidden, actions)
    };
    let bytes = random_model(&shape, seed);
    std::fs::write(&args[0], &bytes)?;
    eprintln!("wrote {} ({} bytes)", args[0], bytes.len());
    Ok(())
}
