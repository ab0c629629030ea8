//! `d3po-train export --checkpoint FILE --out model.d3po`: a checkpoint's
//! actor (with its frozen observation normaliser) as a d3po-infer model file.

use crate::algo::trainer::{Checkpoint, Trainer};
use anyhow::Context;
use clap::Args;
use std::path::PathBuf;

/// Arguments of `export`.
#[derive(Args)]
pub struct ExportArgs {
    /// A run's checkpoint.json (or the run directory holding it).
    #[arg(long)]
    checkpoint: PathBuf,
    /// Model file to write.
    #[arg(long)]
    out: PathBuf,
}

/// Runs `export`.
pub fn run(args: ExportArgs) -> anyhow::Result<()> {
    let path = if args.checkpoint.is_dir() {
        args.checkpoint.join("checkpoint.json")
    } else {
        args.checkpoint.clone()
    };
    let ckpt = Checkpoint::read(&path)?;
    let (env, steps) = (ckpt.env_id.clone(), ckpt.steps);
    // Rebuilding the trainer checks the checkpoint against its config and the env.
    let trainer = Trainer::resume(ckpt)?;
    let bytes = trainer.export()?;
    std::fs::write(&args.out, &bytes).with_context(|| format!("writing {}", args.out.display()))?;
    eprintln!(
        "wrote {} ({} bytes): {env} actor after {steps} steps",
        args.out.display(),
        bytes.len()
    );
    Ok(())
}
