//! Prints the result lines the Cortex-M proof must print, bit for bit
//! (d3po-infer/embedded-proof/run.sh compares them): the firmware's own
//! `cases.rs`, run here with std and no cost probe.
//!
//! `cargo run -p d3po-infer --example embedded_fixture`
//!
//! An example of d3po-infer rather than of the root package: `cases.rs`
//! needs only d3po-infer and its dependencies, and the root package's
//! dev-dependencies (d3po-train and its tree) took ≈ 20 min to build for it.

// `footprint()` is the firmware's size-budget build; the host does not need it.
#[allow(dead_code)]
#[path = "../embedded-proof/src/cases.rs"]
mod cases;

/// Costs are the board's business; the host only runs the calls.
struct NoProbe;

impl cases::Probe for NoProbe {
    fn measure<R>(&mut self, _: &str, _: &str, f: impl FnOnce() -> R) -> R {
        f()
    }
}

fn main() -> Result<(), std::fmt::Error> {
    let mut text = String::new();
    cases::run(&mut text, &mut NoProbe)?;
    print!("{text}");
    Ok(())
}
