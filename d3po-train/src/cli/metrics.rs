//! `d3po-train metrics …` (to be written by the environments work).
use clap::Args;

/// Arguments of `metrics`.
#[derive(Args)]
pub struct MetricsArgs {}

/// Runs `metrics`.
pub fn run(_args: MetricsArgs) -> anyhow::Result<()> {
    anyhow::bail!("metrics: not implemented yet")
}
