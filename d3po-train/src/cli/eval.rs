//! `d3po-train eval --model FILE --env ID`: the evaluation protocol on a
//! saved model, run by d3po-infer exactly as a deployment would.

use crate::env::{EnvOptions, make};
use crate::eval::policy_eval::{CheckedModel, Protocol, evaluate_threads};
use crate::eval::weights::PreferenceSet;
use anyhow::{Context, ensure};
use clap::{Args, ValueEnum};
use std::path::PathBuf;

#[derive(Clone, Copy, ValueEnum)]
enum ProtocolArg {
    /// App. I: 100 energy ω × 5 episodes, returns discounted with the env's γ.
    Paper,
    /// The authors' code: 1024 Dirichlet ω × 1 episode, undiscounted, crowding cut to 1024.
    Authors,
}

/// Arguments of `eval`.
#[derive(Args)]
pub struct EvalArgs {
    /// Model file written by `train` (model.d3po or best.d3po).
    #[arg(long)]
    model: PathBuf,
    /// Environment id; must match the model's dimensions (default: the id stored in the model,
    /// unless it is a Python env: a model file never starts Python on its own).
    #[arg(long)]
    env: Option<String>,
    /// Evaluation protocol.
    #[arg(long, value_enum, default_value_t = ProtocolArg::Paper)]
    protocol: ProtocolArg,
    /// Override the protocol's preference count (energy weights for `paper`, Dirichlet for `authors`).
    #[arg(long)]
    prefs: Option<usize>,
    /// Override the protocol's episodes per preference.
    #[arg(long)]
    episodes: Option<usize>,
    /// Seed of the episode seeds (and of Dirichlet weights).
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Hypervolume reference point, comma-separated (default: the env's).
    #[arg(
        long,
        value_name = "R1,R2,...",
        value_delimiter = ',',
        allow_hyphen_values = true
    )]
    ref_point: Option<Vec<f64>>,
    /// Environment option KEY=VALUE (repeatable).
    #[arg(long = "option", value_name = "KEY=VALUE")]
    options: Vec<String>,
    /// Write the full report (JSON) here; a summary goes to stdout either way.
    #[arg(long)]
    out: Option<PathBuf>,
    /// Write a plot of the front (SVG) here.
    #[arg(long, value_name = "FILE.svg")]
    plot: Option<PathBuf>,
    /// No summary on stdout (the report goes to `--out` only).
    #[arg(long)]
    quiet: bool,
    /// Threads that run the episodes (default: one per core); the report does
    /// not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
}

/// Runs `eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    use crate::algo::config::limits::{MAX_EVAL_EPISODES, MAX_EVAL_PREFS};
    for (flag, value, max) in [
        ("--prefs", args.prefs, MAX_EVAL_PREFS),
        ("--episodes", args.episodes, MAX_EVAL_EPISODES),
    ] {
        if let Some(v) = value {
            ensure!(
                (1..=max).contains(&v),
                "{flag} {v} is outside 1..={max} (the limit of {flag})"
            );
        }
    }
    let options = EnvOptions::parse(&args.options)?;
    let checked = CheckedModel::load(&args.model, args.env.as_deref(), &options)?;
    let (id, spec) = (checked.env_id.clone(), checked.spec.clone());
    let mut storage = vec![0f32; checked.bytes.len() / 4 + 1];
    let policy = d3po_infer::Policy::from_bytes_into(&checked.bytes, &mut storage)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.model.display()))?;
    if !checked.trained_on.is_empty() && checked.trained_on != id {
        eprintln!(
            "note: the model was trained on {}, evaluating on {id}",
            checked.trained_on
        );
    }
    let mut protocol = match args.protocol {
        ProtocolArg::Paper => Protocol::paper(args.seed),
        ProtocolArg::Authors => Protocol::authors(args.seed),
    };
    if let Some(r) = &args.ref_point {
        ensure!(
            r.len() == spec.reward_dim() && r.iter().all(|x| x.is_finite()),
            "--ref-point needs {} finite numbers for {id}, got {r:?}",
            spec.reward_dim()
        );
        protocol.ref_point = Some(r.clone());
    }
    let make_env = || Ok(make(&id, options.clone())?);
    // The protocol's own set, or its kind with `--prefs` points.
    let set = match (args.protocol, protocol.default_preferences()) {
        (ProtocolArg::Paper, PreferenceSet::Energy { count, seed }) => PreferenceSet::Energy {
            count: args.prefs.unwrap_or(count),
            seed,
        },
        (_, PreferenceSet::Dirichlet { count, seed }) => PreferenceSet::Dirichlet {
            count: args.prefs.unwrap_or(count),
            seed,
        },
        (_, other) => other,
    };
    let weights = set.generate(spec.reward_dim())?;
    let mut report = evaluate_threads(
        make_env,
        &policy,
        &weights,
        args.episodes.unwrap_or(protocol.default_episodes()),
        &protocol,
        super::train::threads_or_cores(args.threads),
        &|| false,
    )?;
    report.preference_set = Some(set);
    if let Some(out) = &args.out {
        std::fs::write(out, serde_json::to_string_pretty(&report)?)
            .with_context(|| format!("writing {}", out.display()))?;
    }
    if let Some(plot) = &args.plot {
        std::fs::write(
            plot,
            crate::plot::report_svg(
                &report,
                &spec.objectives,
                &run_name(&args.model),
                &options,
                None,
            ),
        )
        .with_context(|| format!("writing {}", plot.display()))?;
    }
    let m = &report.metrics;
    super::metrics::estimate_notice("eval", &m.hv);
    let summary = serde_json::json!({
        "env": id,
        "protocol": report.protocol.name,
        "gamma": report.gamma,
        "preferences": report.preferences.len(),
        "episodes_per_preference": report.episodes_per_preference,
        "hv": m.hv.value,
        "hv_exact": m.hv.is_exact(),
        "ref_point": m.ref_point,
        "eu": m.eu,
        "eu_conditioned": report.eu_conditioned,
        "sparsity_morl_baselines": m.sparsity_morl_baselines,
        "sparsity_paper_app_b": m.sparsity_paper_app_b,
        "cardinality": m.cardinality,
    });
    if !args.quiet {
        println!("{}", serde_json::to_string_pretty(&summary)?);
    }
    Ok(())
}

/// A model's name for plot titles: its run directory and file name
/// (`seed0/model.d3po`), never the whole path of this machine.
fn run_name(model: &std::path::Path) -> String {
    let file = model.file_name().map(|f| f.to_string_lossy().into_owned());
    let dir = model
        .parent()
        .and_then(|p| p.file_name())
        .map(|d| d.to_string_lossy().into_owned());
    match (dir, file) {
        (Some(d), Some(f)) => format!("{d}/{f}"),
        (None, Some(f)) => f,
        _ => "model".into(),
    }
}
