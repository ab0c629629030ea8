//! `d3po-train env list | describe | rollout`.
//!
//! * `list`: registered ids on stdout, one per line; a table on stderr.
//! * `describe ID [--option k=v]…`: the spec as JSON on stdout.
//! * `bench ID --envs N --steps N --seed S`: steps a vector env with random
//!   actions (no policy, no learning) and prints the rate as JSON: what the
//!   trainer's env side can deliver (for Python envs, through the bridge).
//! * `rollout ID --seed S [--option k=v]… (--actions FILE | --random) --steps N`:
//!   CSV on stdout, one row per step. When an episode ends the env is reset
//!   at once (seed `None`, continuing the seeded stream) and the row says so
//!   in its `reset` column; the next row starts the next episode.

use std::fmt::Write as _;
use std::io::{BufWriter, Write};
use std::path::{Path, PathBuf};

use crate::env::{
    Action, ActionSpace, BatchActions, EnvError, EnvOptions, EnvSpec, MoEnv, VectorEnv, ids, make,
    registry,
};
use anyhow::{Context, bail};
use clap::{ArgGroup, Args, Subcommand};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

/// Arguments of `env`.
#[derive(Args)]
pub struct EnvArgs {
    #[command(subcommand)]
    command: EnvCommand,
}

#[derive(Subcommand)]
enum EnvCommand {
    /// List the registered environment ids (ids on stdout, a table on stderr).
    List,
    /// Print an environment's spaces, objectives, reference point, γ and limit as JSON.
    Describe {
        /// Environment id (see `env list`).
        id: String,
        /// Environment option KEY=VALUE (repeatable).
        #[arg(long = "option", value_name = "KEY=VALUE")]
        options: Vec<String>,
    },
    /// Step an environment and print one CSV row per step.
    Rollout(RolloutArgs),
    /// Measure a vector env's stepping rate with random actions (JSON on stdout).
    Bench(BenchArgs),
}

#[derive(Args)]
struct BenchArgs {
    /// Environment id (see `env list`; Python ids go through the bridge).
    id: String,
    /// Envs stepped together (the trainer's num_envs).
    #[arg(long, default_value_t = 4)]
    envs: usize,
    /// Vector steps × envs to time (after a warm-up of 1% of it).
    #[arg(long, default_value_t = 100_000)]
    steps: usize,
    /// Seed of the resets and of the random actions.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Environment option KEY=VALUE (repeatable; `bridge_workers=N` for Python envs).
    #[arg(long = "option", value_name = "KEY=VALUE")]
    options: Vec<String>,
}

#[derive(Args)]
#[command(group(ArgGroup::new("source").required(true).args(["actions", "random"])))]
struct RolloutArgs {
    /// Environment id (see `env list`).
    id: String,
    /// Seed of the first reset (and of `--random`'s action sampler).
    #[arg(long)]
    seed: u64,
    /// Environment option KEY=VALUE (repeatable).
    #[arg(long = "option", value_name = "KEY=VALUE")]
    options: Vec<String>,
    /// File with one action per line: a discrete index, or comma-separated
    /// floats for a box; blank lines and lines starting with '#' are skipped.
    #[arg(long, value_name = "FILE")]
    actions: Option<PathBuf>,
    /// Uniformly random valid actions.
    #[arg(long)]
    random: bool,
    /// Number of steps.
    #[arg(long)]
    steps: usize,
}

/// Runs `env`.
pub fn run(args: EnvArgs) -> anyhow::Result<()> {
    match args.command {
        EnvCommand::List => list(),
        EnvCommand::Describe { id, options } => describe(&id, &options),
        EnvCommand::Rollout(r) => rollout(&r),
        EnvCommand::Bench(b) => bench(&b),
    }
}

fn parse_options(items: &[String]) -> anyhow::Result<EnvOptions> {
    EnvOptions::parse(items).map_err(|e| match e {
        EnvError::BadOption { message, .. } => anyhow::anyhow!("--option: {message}"),
        other => anyhow::anyhow!(other),
    })
}

fn space_text(spec: &EnvSpec) -> (String, String) {
    let obs = format!("Box({})", spec.obs_dim());
    let action = match &spec.action_space {
        ActionSpace::Discrete { n } => format!("Discrete({n})"),
        ActionSpace::Box(b) => format!("Box({})", b.dim()),
    };
    (obs, action)
}

fn list() -> anyhow::Result<()> {
    let mut table = String::new();
    let _ = writeln!(
        table,
        "{:<30} {:<9} {:<13} {:<6} {:<6} objectives",
        "id", "obs", "action", "limit", "gamma"
    );
    let mut out = std::io::stdout().lock();
    for id in ids() {
        writeln!(out, "{id}")?;
        match make(id, EnvOptions::new()) {
            Ok(env) => {
                let s = env.spec();
                let (obs, action) = space_text(s);
                let limit = s
                    .max_episode_steps
                    .map_or("-".to_string(), |n| n.to_string());
                let _ = writeln!(
                    table,
                    "{id:<30} {obs:<9} {action:<13} {limit:<6} {:<6} {}",
                    s.gamma,
                    s.objectives.join(", ")
                );
            }
            Err(e) => {
                let _ = writeln!(table, "{id:<30} (unavailable: {e})");
            }
        }
    }
    out.flush()?;
    eprint!("{table}");
    Ok(())
}

fn spec_json(spec: &EnvSpec, python: bool) -> serde_json::Value {
    let note = if python {
        "actions go to the Python env as given (MuJoCo clamps controls itself)"
    } else {
        "actions are clipped to [low, high]"
    };
    let action = match &spec.action_space {
        ActionSpace::Discrete { n } => serde_json::json!({ "type": "discrete", "n": n }),
        ActionSpace::Box(b) => serde_json::json!({
            "type": "box", "dim": b.dim(), "low": b.low, "high": b.high,
            "clipped_by_env": spec.clips_actions, "note": note
        }),
    };
    serde_json::json!({
        "id": spec.id,
        "observation": { "dim": spec.obs_dim(), "low": spec.obs_space.low, "high": spec.obs_space.high },
        "action": action,
        "objectives": spec.objectives,
        "ref_point": spec.ref_point,
        "gamma": spec.gamma,
        "max_episode_steps": spec.max_episode_steps,
    })
}

fn describe(id: &str, options: &[String]) -> anyhow::Result<()> {
    let env = make(id, parse_options(options)?)?;
    let text =
        serde_json::to_string_pretty(&spec_json(env.spec(), registry::python_id(id).is_some()))?;
    println!("{text}");
    Ok(())
}

/// An action read from a file or drawn at random.
enum OwnedAction {
    Discrete(usize),
    Continuous(Vec<f64>),
}

impl OwnedAction {
    fn as_action(&self) -> Action<'_> {
        match self {
            OwnedAction::Discrete(i) => Action::Discrete(*i),
            OwnedAction::Continuous(v) => Action::Continuous(v),
        }
    }
}

/// Reads an actions file: `(line number, action)` per non-blank line.
fn read_actions(path: &Path, space: &ActionSpace) -> anyhow::Result<Vec<(usize, OwnedAction)>> {
    let text = std::fs::read_to_string(path)
        .with_context(|| format!("cannot read actions file {}", path.display()))?;
    let mut actions = Vec::new();
    for (k, line) in text.lines().enumerate() {
        let line_no = k + 1;
        let line = line.trim();
        if line.is_empty() || line.starts_with('#') {
            continue;
        }
        let where_ = || format!("{} line {line_no}", path.display());
        let action = match space {
            ActionSpace::Discrete { n } => match line.parse::<usize>() {
                Ok(i) => OwnedAction::Discrete(i),
                Err(_) => bail!(
                    "{}: '{line}' is not a discrete action index (expected 0..{n})",
                    where_()
                ),
            },
            ActionSpace::Box(b) => {
                let values = line
                    .split(',')
                    .map(|v| v.trim().parse::<f64>())
                    .collect::<Result<Vec<_>, _>>()
                    .map_err(|_| {
                        anyhow::anyhow!(
                            "{}: '{line}' is not {} comma-separated numbers",
                            where_(),
                            b.dim()
                        )
                    })?;
                OwnedAction::Continuous(values)
            }
        };
        actions.push((line_no, action));
    }
    Ok(actions)
}

fn random_action(rng: &mut ChaCha8Rng, space: &ActionSpace) -> anyhow::Result<OwnedAction> {
    Ok(match space {
        ActionSpace::Discrete { n } => OwnedAction::Discrete(rng.random_range(0..*n)),
        ActionSpace::Box(b) => {
            let mut v = Vec::with_capacity(b.dim());
            for (&lo, &hi) in b.low.iter().zip(&b.high) {
                if !(lo.is_finite() && hi.is_finite()) {
                    bail!("--random needs a bounded action box, this one is [{lo}, {hi}]");
                }
                v.push(lo + (hi - lo) * rng.random::<f64>());
            }
            OwnedAction::Continuous(v)
        }
    })
}

fn csv_header(spec: &EnvSpec) -> String {
    let mut cols = vec!["step".to_string(), "episode".to_string()];
    match &spec.action_space {
        ActionSpace::Discrete { .. } => cols.push("action".into()),
        ActionSpace::Box(b) => cols.extend((0..b.dim()).map(|k| format!("action_{k}"))),
    }
    cols.extend(spec.objectives.iter().map(|o| format!("r_{o}")));
    cols.extend((0..spec.obs_dim()).map(|k| format!("obs_{k}")));
    cols.extend(["terminated", "truncated", "reset"].map(String::from));
    cols.join(",")
}

fn rollout(args: &RolloutArgs) -> anyhow::Result<()> {
    let mut env: Box<dyn MoEnv> = make(&args.id, parse_options(&args.options)?)?;
    let spec = env.spec().clone();
    let from_file = match &args.actions {
        Some(path) => {
            let actions = read_actions(path, &spec.action_space)?;
            if actions.len() < args.steps {
                bail!(
                    "actions file {} has {} actions, --steps asks for {}",
                    path.display(),
                    actions.len(),
                    args.steps
                );
            }
            Some(actions)
        }
        None => None,
    };
    // The sampler has its own stream so the env's stream is the same with
    // or without --random.
    let mut sampler = ChaCha8Rng::seed_from_u64(args.seed ^ 0x5eed_ac71_0000_0001);
    let mut obs = vec![0.0; spec.obs_dim()];
    let mut reward = vec![0.0; spec.reward_dim()];
    env.reset(Some(args.seed), &mut obs)?;

    let mut out = BufWriter::new(std::io::stdout().lock());
    writeln!(out, "{}", csv_header(&spec))?;
    let mut episode = 0usize;
    let mut row = String::new();
    for step in 0..args.steps {
        let drawn;
        let (action, source) = match &from_file {
            Some(actions) => (
                &actions[step].1,
                format!("actions line {}", actions[step].0),
            ),
            None => {
                drawn = random_action(&mut sampler, &spec.action_space)?;
                (&drawn, format!("step {step}"))
            }
        };
        let info = env
            .step(action.as_action(), &mut obs, &mut reward)
            .with_context(|| source)?;
        row.clear();
        let _ = write!(row, "{step},{episode}");
        match action {
            OwnedAction::Discrete(i) => {
                let _ = write!(row, ",{i}");
            }
            OwnedAction::Continuous(v) => v.iter().for_each(|x| {
                let _ = write!(row, ",{x}");
            }),
        }
        for x in reward.iter().chain(&obs) {
            let _ = write!(row, ",{x}");
        }
        let _ = write!(
            row,
            ",{},{},{}",
            info.terminated,
            info.truncated,
            info.done()
        );
        writeln!(out, "{row}")?;
        if info.done() {
            env.reset(None, &mut obs)?;
            episode += 1;
        }
    }
    out.flush()?;
    Ok(())
}

fn bench(args: &BenchArgs) -> anyhow::Result<()> {
    use crate::algo::config::limits::MAX_NUM_ENVS;
    const MAX_BENCH_STEPS: usize = 1 << 40;
    if !(1..=MAX_NUM_ENVS).contains(&args.envs) {
        bail!(
            "--envs {} is outside 1..={MAX_NUM_ENVS} (the limit of the trainer's num_envs)",
            args.envs
        );
    }
    if !(1..=MAX_BENCH_STEPS).contains(&args.steps) {
        bail!("--steps {} is outside 1..={MAX_BENCH_STEPS}", args.steps);
    }
    let options = parse_options(&args.options)?;
    let mut venv = VectorEnv::make(&args.id, &options, args.envs, 1.0)?;
    let spec = venv.spec().clone();
    let mut rng = ChaCha8Rng::seed_from_u64(args.seed);
    venv.reset(Some(args.seed))?;
    let (n, width) = (args.envs, spec.action_space.len());
    let mut discrete = vec![0usize; n];
    let mut continuous = vec![0.0f64; n * width];
    let mut step = |venv: &mut VectorEnv, rng: &mut ChaCha8Rng| -> anyhow::Result<()> {
        for i in 0..n {
            match random_action(rng, &spec.action_space)? {
                OwnedAction::Discrete(a) => discrete[i] = a,
                OwnedAction::Continuous(v) => {
                    continuous[i * width..(i + 1) * width].copy_from_slice(&v)
                }
            }
        }
        let actions = match spec.action_space {
            ActionSpace::Discrete { .. } => BatchActions::Discrete(&discrete),
            ActionSpace::Box(_) => BatchActions::Continuous(&continuous),
        };
        Ok(venv.step(actions)?)
    };
    let batches = args.steps.div_ceil(n);
    for _ in 0..(batches / 100).max(1) {
        step(&mut venv, &mut rng)?;
    }
    let started = std::time::Instant::now();
    for _ in 0..batches {
        step(&mut venv, &mut rng)?;
    }
    let seconds = started.elapsed().as_secs_f64();
    let steps = batches * n;
    let report = serde_json::json!({
        "id": args.id,
        "envs": n,
        "python_workers": venv.worker_pids().len(),
        "steps": steps,
        "seconds": seconds,
        "steps_per_second": steps as f64 / seconds,
        "episodes": venv.episodes_finished(),
    });
    println!("{}", serde_json::to_string(&report)?);
    Ok(())
}
