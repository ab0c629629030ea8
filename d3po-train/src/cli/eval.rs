//! `d3po-train eval --model FILE --env ID`: the evaluation protocol on a
//! saved model, run by d3po-infer exactly as a deployment would.

use anyhow::{Context, bail, ensure};
use clap::{Args, ValueEnum};
use d3po_train::env::{ActionSpace, EnvOptions, make};
use d3po_train::eval::policy_eval::{Protocol, evaluate, evaluate_protocol};
use d3po_train::eval::weights::PreferenceSet;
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
    /// Environment id; must match the model's dimensions (default: the id stored in the model).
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
}

/// Runs `eval`.
pub fn run(args: EvalArgs) -> anyhow::Result<()> {
    let bytes =
        std::fs::read(&args.model).with_context(|| format!("reading {}", args.model.display()))?;
    let mut storage = vec![0f32; bytes.len() / 4];
    let mut policy = d3po_infer::Policy::from_bytes_into(&bytes, &mut storage)
        .map_err(|e| anyhow::anyhow!("{}: {e}", args.model.display()))?;
    let stored_id = d3po_infer::ModelFile::parse(&bytes)
        .map_err(|e| anyhow::anyhow!("{e}"))?
        .header
        .env_id
        .to_string();
    let id = args.env.clone().unwrap_or(stored_id.clone());
    ensure!(!id.is_empty(), "the model names no environment; pass --env");
    let options = EnvOptions::parse(&args.options)?;
    let probe = make(&id, options.clone())?;
    let spec = probe.spec().clone();
    drop(probe);
    ensure!(
        spec.obs_dim() == policy.obs_dim() && spec.reward_dim() == policy.pref_dim(),
        "{}: model expects {} observations and {} objectives, {id} has {} and {}",
        args.model.display(),
        policy.obs_dim(),
        policy.pref_dim(),
        spec.obs_dim(),
        spec.reward_dim()
    );
    match (&spec.action_space, policy.layout().action()) {
        (ActionSpace::Box(b), d3po_infer::ActionSpace::Continuous { dim, .. })
            if b.dim() == dim as usize => {}
        (ActionSpace::Discrete { n }, d3po_infer::ActionSpace::Discrete { n: m })
            if *n == m as usize => {}
        _ => bail!(
            "{}: the model's action space does not match {id}'s",
            args.model.display()
        ),
    }
    if !stored_id.is_empty() && stored_id != id {
        eprintln!("note: the model was trained on {stored_id}, evaluating on {id}");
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
    let report = if args.prefs.is_none() && args.episodes.is_none() {
        evaluate_protocol(make_env, &mut policy, &protocol)?
    } else {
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
        let mut r = evaluate(
            make_env,
            &mut policy,
            &weights,
            args.episodes.unwrap_or(protocol.default_episodes()),
            &protocol,
        )?;
        r.preference_set = Some(set);
        r
    };
    if let Some(out) = &args.out {
        std::fs::write(out, serde_json::to_string_pretty(&report)?)
            .with_context(|| format!("writing {}", out.display()))?;
    }
    if let Some(plot) = &args.plot {
        std::fs::write(
            plot,
            d3po_train::plot::report_svg(&report, &spec.objectives),
        )
        .with_context(|| format!("writing {}", plot.display()))?;
    }
    let m = &report.metrics;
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
    println!("{}", serde_json::to_string_pretty(&summary)?);
    Ok(())
}
