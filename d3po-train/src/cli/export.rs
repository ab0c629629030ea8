//! `d3po-train export --checkpoint FILE --out model.d3po`: a checkpoint's
//! actor (with its frozen observation normaliser) as a d3po-infer model file.

use crate::algo::trainer::{Checkpoint, Trainer};
use crate::env::registry::python_id;
use anyhow::{Context, bail};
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
    /// The checkpoint's environment id: needed (and must match) when it is a
    /// Python env, which rebuilding the trainer starts.
    #[arg(long)]
    env: Option<String>,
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
    // A checkpoint is data, like a model file: its env id starts Python
    // (importing what a `gym:module:Env-v0` id names) only when the user
    // names that env too.
    match &args.env {
        Some(e) if *e != env => bail!("{} is a run on {env}, not {e}", path.display()),
        None if python_id(&env).is_some() => bail!(
            "{}: the checkpoint is a run on `{env}`, an environment of the Python bridge, which \
             rebuilding its trainer starts; pass --env {env} if you trust the file",
            path.display()
        ),
        _ => {}
    }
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
