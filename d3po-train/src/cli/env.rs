//! `d3po-train env …` (to be written by the environments work).
use clap::Args;

/// Arguments of `env`.
#[derive(Args)]
pub struct EnvArgs {}

/// Runs `env`.
pub fn run(_args: EnvArgs) -> anyhow::Result<()> {
    anyhow::bail!("env: not implemented yet")
}
