//! `d3po-train train`: a D3PO run with a run directory.
//!
//! Hyper-parameters: `--preset` gives the starting values, `--config FILE.toml`
//! overrides any of them (same keys as `config.json`), and `--set KEY=VALUE`
//! (repeatable) overrides again. Unknown keys, bad values and sizes above
//! their limits (`algo::config::limits`) are errors.
//!
//! The run directory gets `config.json` (resolved, with the seed and env),
//! `metrics.jsonl` (one line per update; the evaluated ones, the last
//! included, carry `eval_hv`/`eval_eu`), `model.d3po` (final), `best.d3po`
//! (the model of the strictly best finite evaluation HV so far, final
//! evaluation included; [`crate::algo::run`]), `eval.json`, `front.csv` and
//! `front.svg` (final evaluation), `checkpoint.json` (at the start, at every
//! evaluation, at the end, on Ctrl-C/SIGTERM and when an update or
//! evaluation fails; `--resume DIR` continues from it), and with
//! `eval_every > 0` also `eval_initial.json` and `model_initial.d3po` (the
//! untrained policy).
//!
//! Resume is exact about these files: the checkpoint is the commit point and
//! holds the best evaluation (value, metric, protocol, model). On `--resume`
//! the log is cut back to the checkpoint's last update (the lines after it
//! are of updates the resumed run redoes; a partial line is dropped; a
//! checkpoint without a best whose log has a committed evaluation is refused
//! first), `best.d3po` is restored from the checkpoint, stale `*.tmp` files
//! are removed, and afterwards `best.d3po` is replaced only by a strictly
//! better evaluation. Every file is written through a temporary and a
//! rename. Why this order and not marked lines: [`super::run_dir`].
//!
//! A new run refuses a directory that holds one (`run_dir::RUN_MARKERS`:
//! `checkpoint.json` or `model.d3po`) unless `--overwrite` says to replace
//! it: with the default `runs/ENV-sSEED`, a loop over settings would
//! otherwise keep only its last run. `--overwrite` removes the old run's
//! files first (`run_dir::RUN_FILES`, nothing else).
//!
//! Ctrl-C (or SIGTERM) lets the update under way finish, commits it and
//! exits with 130, so nothing logged is lost; during an evaluation it cuts
//! the evaluation short and commits the update before (the resumed run
//! redoes the evaluated one). A second Ctrl-C exits at once (the last
//! committed checkpoint stays valid).

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};

use crate::algo::checkpoint::{BestEval, Checkpoint, MAX_STEPS};
use crate::algo::run::{End, Evaluation, PolicyEvaluator, RunLoop, RunOutput};
use crate::algo::trainer::{LogLine, RunSpec, Trainer};
use crate::algo::{Config, Preset};
use crate::env::EnvOptions;
use crate::eval::policy_eval::{EvalReport, EvaluationStopped, Protocol};
use anyhow::{Context, bail, ensure};
use clap::{Args, ValueEnum};
use serde_json::Value;

use super::human::{self, Num};
use super::run_dir::{self, MetricsLog, write_atomic};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// `--preset`: the command line's names for [`Preset`] (the library's
/// config types know nothing of clap).
#[derive(Clone, Copy, ValueEnum)]
enum PresetArg {
    /// App. J, with the settings it leaves open chosen per env by measurement (the default).
    Paper,
    /// App. J read literally for every env.
    #[value(name = "paper-literal")]
    PaperLiteral,
    /// The authors' public code (docs/ANCHORS.md §1).
    Authors,
}

impl From<PresetArg> for Preset {
    fn from(p: PresetArg) -> Self {
        match p {
            PresetArg::Paper => Preset::Paper,
            PresetArg::PaperLiteral => Preset::PaperLiteral,
            PresetArg::Authors => Preset::Authors,
        }
    }
}

/// Arguments of `train`.
#[derive(Args)]
pub struct TrainArgs {
    /// Environment id (see `env list`).
    #[arg(long)]
    env: String,
    /// Total environment steps (rounded up to whole rollouts).
    #[arg(long)]
    steps: u64,
    /// Seed of everything random in the run.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Run directory (default: runs/ENV-sSEED).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Starting hyper-parameters: the paper (App. J, with per-env settings
    /// chosen by measurement), App. J read literally, or the authors' code.
    #[arg(long, value_enum, default_value_t = PresetArg::Paper)]
    preset: PresetArg,
    /// TOML file overriding preset values (keys as in config.json).
    #[arg(long)]
    config: Option<PathBuf>,
    /// Override one hyper-parameter, e.g. `--set scalarization=es --set div_lambda=0`.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    overrides: Vec<String>,
    /// Environment option KEY=VALUE (repeatable), as in `env rollout`.
    #[arg(long = "option", value_name = "KEY=VALUE")]
    options: Vec<String>,
    /// No progress lines and no closing summary on stderr (errors still go there).
    #[arg(long)]
    quiet: bool,
    /// Continue the run saved in DIR/checkpoint.json up to `--steps` in total
    /// (hyper-parameters, seed and env options come from the checkpoint).
    #[arg(long, value_name = "DIR", conflicts_with_all = ["preset", "config", "overrides", "options"])]
    resume: Option<PathBuf>,
    /// Train into a run directory that holds a run (its checkpoint.json or
    /// model.d3po), replacing that run's files; without it such a directory
    /// is refused.
    #[arg(long, conflicts_with = "resume")]
    overwrite: bool,
    /// Threads that step native envs and run the evaluations' episodes
    /// (default: one per core). The run's results do not depend on it.
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
}

/// `--threads`, or one per core when it is not given.
pub(crate) fn threads_or_cores(threads: Option<u32>) -> usize {
    threads.map_or_else(
        || std::thread::available_parallelism().map_or(1, |n| n.get()),
        |t| t as usize,
    )
}

/// Preset (its values for the env) → TOML file → `--set` overrides → validated [`Config`]. A key the
/// config does not have, or a value of the wrong type, is an error naming it.
pub fn resolve_config(
    preset: Preset,
    env_id: &str,
    file: Option<&Path>,
    overrides: &[String],
) -> anyhow::Result<Config> {
    let base = serde_json::to_value(Config::for_env(preset, env_id))?;
    let Value::Object(mut map) = base.clone() else {
        bail!("config is not an object")
    };
    let mut set = |key: String, value: Value, origin: &str| -> anyhow::Result<()> {
        let Some(default) = base.get(&key) else {
            let known: Vec<&String> = base
                .as_object()
                .map(|m| m.keys().collect())
                .unwrap_or_default();
            bail!("{origin}: unknown hyper-parameter `{key}` (known: {known:?})");
        };
        // Check the value alone against the field's type, for a precise message.
        let mut probe = base.clone();
        probe[&key] = value.clone();
        if let Err(e) = serde_json::from_value::<Config>(probe) {
            bail!("{origin}: `{key}` = {value} does not fit (default {default}): {e}");
        }
        map.insert(key, value);
        Ok(())
    };
    if let Some(path) = file {
        let text =
            std::fs::read_to_string(path).with_context(|| format!("reading {}", path.display()))?;
        let table: toml::Table =
            toml::from_str(&text).with_context(|| format!("parsing {}", path.display()))?;
        for (k, v) in table {
            set(k, serde_json::to_value(v)?, &path.display().to_string())?;
        }
    }
    for o in overrides {
        let Some((k, v)) = o.split_once('=') else {
            bail!("--set {o}: expected KEY=VALUE")
        };
        // A JSON literal (number, bool, list) if it parses, else a string (enum names).
        let parsed = serde_json::from_str(v).unwrap_or_else(|_| Value::String(v.to_string()));
        set(k.trim().to_string(), parsed, &format!("--set {o}"))?;
    }
    let cfg: Config = serde_json::from_value(Value::Object(map)).context("hyper-parameters")?;
    cfg.validate()?;
    Ok(cfg)
}

/// `train` stopped on Ctrl-C or SIGTERM after committing its last update
/// (`main` exits with 130, the shell's code for an interrupted command).
#[derive(Debug)]
pub struct Interrupted;

impl std::fmt::Display for Interrupted {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("interrupted")
    }
}

impl std::error::Error for Interrupted {}

/// Ctrl-C and SIGTERM set the flag while this lives (the loop stops at the
/// next update boundary and commits); a second one ends the process at once.
/// Dropping it removes the handlers: `train` also runs inside a Python
/// process (`d3po.train`), which must get its own Ctrl-C back afterwards.
struct StopOnSignals {
    flag: Arc<AtomicBool>,
    ids: Vec<signal_hook::SigId>,
}

impl StopOnSignals {
    fn install() -> anyhow::Result<Self> {
        use signal_hook::consts::{SIGINT, SIGTERM};
        let mut guard = StopOnSignals {
            flag: Arc::new(AtomicBool::new(false)),
            ids: Vec::new(),
        };
        for sig in [SIGINT, SIGTERM] {
            // Registered first, so it sees the flag before the second handler
            // sets it: only a repeated signal exits.
            let exit =
                signal_hook::flag::register_conditional_shutdown(sig, 130, Arc::clone(&guard.flag));
            guard
                .ids
                .push(exit.context("installing the Ctrl-C handler")?);
            let set = signal_hook::flag::register(sig, Arc::clone(&guard.flag));
            guard
                .ids
                .push(set.context("installing the Ctrl-C handler")?);
        }
        Ok(guard)
    }

    fn stop_requested(&self) -> bool {
        self.flag.load(Ordering::Relaxed)
    }
}

impl Drop for StopOnSignals {
    fn drop(&mut self) {
        for id in self.ids.drain(..) {
            signal_hook::low_level::unregister(id);
        }
    }
}

/// Runs `train`.
pub fn run(args: TrainArgs) -> anyhow::Result<()> {
    ensure!(
        args.steps <= MAX_STEPS,
        "--steps {} is above the limit of {MAX_STEPS}",
        args.steps
    );
    let (mut trainer, out, env_options) = match &args.resume {
        Some(dir) => {
            let ckpt = Checkpoint::read(&dir.join("checkpoint.json"))?;
            if ckpt.env_id != args.env {
                bail!(
                    "{} is a run on {}, not {}",
                    dir.display(),
                    ckpt.env_id,
                    args.env
                );
            }
            let options = ckpt.env_options.clone();
            let mut t = Trainer::resume(ckpt)?;
            t.run.total_steps = args.steps; // annealing follows the new total
            let out = args.out.clone().unwrap_or_else(|| dir.clone());
            // A committed evaluation always commits a best with it (the
            // first finite HV is better than none): a checkpoint without one
            // after it is damaged, and resuming it would drop best.d3po and
            // let the next evaluation, however bad, replace it.
            if t.best.is_none()
                && let Some(u) = run_dir::first_evaluation(&out.join("metrics.jsonl"), t.updates)?
            {
                bail!(
                    "{}: the checkpoint (update {}) has no best evaluation, but metrics.jsonl \
                     shows the evaluation of update {u} committed: the checkpoint was damaged \
                     or edited; nothing was changed",
                    dir.join("checkpoint.json").display(),
                    t.updates
                );
            }
            if !args.quiet {
                eprintln!(
                    "resuming {} at step {} (update {})",
                    dir.display(),
                    t.steps,
                    t.updates
                );
            }
            (t, out, options)
        }
        None => {
            let cfg = resolve_config(
                args.preset.into(),
                &args.env,
                args.config.as_deref(),
                &args.overrides,
            )?;
            let options = EnvOptions::parse(&args.options)?;
            let out = args
                .out
                .clone()
                .unwrap_or_else(|| PathBuf::from(format!("runs/{}-s{}", args.env, args.seed)));
            if let Some(marker) = run_dir::run_in(&out)
                && !args.overwrite
            {
                bail!(
                    "{} holds a run ({marker}): continue it with --resume {}, or pass \
                     --overwrite to replace it with a new one",
                    out.display(),
                    out.display()
                );
            }
            let run = RunSpec {
                env_id: args.env.clone(),
                env_options: options,
                total_steps: args.steps,
                seed: args.seed,
            };
            (Trainer::new(cfg, run)?, out, args.options.clone())
        }
    };
    trainer.set_threads(threads_or_cores(args.threads))?;
    let cfg = trainer.cfg.clone();
    let seed = trainer.run.seed;
    let protocol = Protocol::paper(seed.wrapping_add(1_000_003));
    std::fs::create_dir_all(&out)
        .with_context(|| format!("cannot create run directory {}", out.display()))?;
    // The first files written: where an existing but unwritable directory shows.
    let unwritable = || format!("cannot write to run directory {}", out.display());
    let stale = run_dir::remove_stale_tmp(&out).with_context(unwritable)?;
    if args.overwrite {
        // Nothing of the replaced run may pass for the new one's.
        run_dir::remove_run(&out).with_context(unwritable)?;
    }
    let resolved = serde_json::json!({ "env": args.env, "options": env_options, "seed": seed, "steps": args.steps, "config": cfg });
    write_atomic(
        &out.join("config.json"),
        serde_json::to_string_pretty(&resolved)?.as_bytes(),
    )
    .with_context(unwritable)?;
    let log_path = out.join("metrics.jsonl");
    let best_path = out.join("best.d3po");
    if args.resume.is_some() {
        // The checkpoint is the commit point: the log goes back to its last
        // update and best.d3po to its best evaluation (see run_dir).
        if let Some(best) = &trainer.best {
            ensure!(
                best.protocol == protocol
                    && (best.prefs, best.episodes) == (cfg.eval_prefs, cfg.eval_episodes),
                "the checkpoint's best evaluation used another protocol ({:?}, {} prefs × {} \
                 episodes) than this build evaluates with ({protocol:?}, {} × {}): its value \
                 cannot be compared",
                best.protocol,
                best.prefs,
                best.episodes,
                cfg.eval_prefs,
                cfg.eval_episodes
            );
        }
        let cut = run_dir::cut_log(&log_path, trainer.updates)?;
        let best = restore_best(&best_path, trainer.best.as_ref())?;
        if !args.quiet
            && (cut.dropped_lines > 0 || cut.partial_bytes > 0 || stale > 0 || best.is_some())
        {
            eprintln!(
                "run directory brought back to the checkpoint: {} log lines after update {} \
                 dropped ({} bytes of a partial line), {stale} stale .tmp files removed{}",
                cut.dropped_lines,
                trainer.updates,
                cut.partial_bytes,
                best.map_or(String::new(), |b| format!(", {b}"))
            );
        }
    } else {
        // A new run owns the directory: no best from an earlier run survives.
        restore_best(&best_path, None)?;
    }
    let log = MetricsLog::open(&log_path, args.resume.is_none()).with_context(unwritable)?;
    if !args.quiet {
        eprintln!(
            "training {} for {} steps (seed {}, {:?} preset, {:?}, batch {}), run dir {}",
            args.env,
            args.steps,
            seed,
            cfg.preset,
            cfg.scalarization,
            cfg.batch_size(),
            out.display()
        );
    }
    let output = RunDir {
        out: out.clone(),
        log,
        quiet: args.quiet,
        total_steps: args.steps,
        last_print: Instant::now(),
    };
    let mut run = RunLoop::new(
        trainer,
        args.steps,
        protocol,
        env_options,
        PolicyEvaluator,
        output,
    );
    let interrupted = StopOnSignals::install()?;
    let stop = || interrupted.stop_requested();
    let final_eval = match run.run(args.resume.is_none(), &stop)? {
        End::Finished(eval) => eval,
        End::Interrupted {
            updates,
            steps,
            abandoned,
        } => {
            let cut = abandoned.map_or(String::new(), |u| {
                format!(" (the evaluation after update {u} was cut short: that update is redone)")
            });
            eprintln!(
                "interrupted at step {steps} (update {updates}){cut}: {} saved; continue with --resume {}",
                out.join("checkpoint.json").display(),
                out.display()
            );
            return Err(Interrupted.into());
        }
    };
    let model = run.trainer().export()?;
    write_atomic(&out.join("model.d3po"), &model)?;
    // A resumed run that had nothing left to do: its last update was
    // evaluated before; report that model again.
    let report = match final_eval {
        Some(eval) => eval.report,
        None => match run.evaluate_now(&stop) {
            Err(e) if e.is::<EvaluationStopped>() => {
                eprintln!("interrupted during the final evaluation; the run is complete");
                return Err(Interrupted.into());
            }
            r => r?.report,
        },
    };
    let trainer = run.trainer();
    write_report(
        &out,
        &report,
        &trainer.spec.objectives,
        &trainer.run.env_options,
    )?;
    let m = &report.metrics;
    let seconds = trainer.elapsed_seconds().max(1e-9);
    let (rollout_s, update_s) = trainer.split_seconds();
    let done_here = trainer.steps_this_run();
    if args.quiet {
        return Ok(());
    }
    eprintln!(
        "done: {} steps in {:.1} s ({:.0} steps/s; rollout {:.1} s, update {:.1} s). final HV {} ({}), EU {}, SP {}, {} front points → {}",
        trainer.steps,
        seconds,
        done_here as f64 / seconds,
        rollout_s,
        update_s,
        Num(m.hv.value),
        if m.hv.is_exact() {
            "exact"
        } else {
            "Monte-Carlo"
        },
        Num(m.eu),
        Num(m.sparsity_morl_baselines),
        m.cardinality,
        out.display()
    );
    Ok(())
}

/// The run directory as the run loop's output ([`RunOutput`]): the files of
/// the module doc, and the progress lines on stderr.
struct RunDir {
    out: PathBuf,
    log: MetricsLog,
    quiet: bool,
    total_steps: u64,
    last_print: Instant,
}

impl RunOutput<EvalReport> for RunDir {
    fn initial(&mut self, eval: &Evaluation<EvalReport>, model: &[u8]) -> anyhow::Result<()> {
        write_atomic(
            &self.out.join("eval_initial.json"),
            serde_json::to_string_pretty(&eval.report)?.as_bytes(),
        )?;
        write_atomic(&self.out.join("model_initial.d3po"), model)?;
        if !self.quiet {
            eprintln!("initial policy: HV {}, EU {}", Num(eval.hv), Num(eval.eu));
        }
        Ok(())
    }

    fn append_log(&mut self, line: &LogLine) -> anyhow::Result<()> {
        self.log.append(line)
    }

    fn write_best(&mut self, model: &[u8]) -> anyhow::Result<()> {
        write_atomic(&self.out.join("best.d3po"), model)
    }

    fn save_checkpoint(&mut self, checkpoint: &Checkpoint) -> anyhow::Result<()> {
        save_checkpoint(&self.out, checkpoint)
    }

    /// Where the run stopped and how to continue from the last good state.
    fn stopped(
        &mut self,
        e: anyhow::Error,
        steps: u64,
        last_good: &Checkpoint,
        saved: anyhow::Result<()>,
    ) -> anyhow::Error {
        if let Err(save) = saved {
            return e.context(format!(
                "training stopped at step {steps}; saving the checkpoint failed too: {save:#}"
            ));
        }
        e.context(format!(
            "training stopped at step {steps}; {} holds the state after update {} (step {}): \
             continue with --resume {}",
            self.out.join("checkpoint.json").display(),
            last_good.updates,
            last_good.steps,
            self.out.display()
        ))
    }

    fn progress(&mut self, line: &LogLine, trainer: &Trainer) {
        let done = trainer.steps >= self.total_steps;
        if self.quiet || (self.last_print.elapsed().as_secs_f64() < 1.0 && !done) {
            return;
        }
        self.last_print = Instant::now();
        let ret = line
            .episode_return
            .as_ref()
            .map_or("-".into(), |r| human::list(r, 3));
        eprintln!(
            "{:>6.1}% {:>10} steps {:>9.0} steps/s  return {ret}  kl {:.4} clip {:.2} cancel {:.2} conflict {:.2} std {:.3}{}",
            100.0 * trainer.steps as f64 / self.total_steps as f64,
            trainer.steps,
            line.steps_per_second,
            line.stats.minibatch_mean.approx_kl,
            line.stats.minibatch_mean.clip_fraction,
            line.stats.advantage_cancellation,
            line.stats.gradient_conflict,
            line.stats.mean_std,
            line.eval_hv
                .map_or(String::new(), |hv| format!("  eval HV {:.4}", Num(hv))),
        );
    }
}

/// Makes `path` (best.d3po) hold `best`'s model, or not exist without one;
/// says what it changed, if anything.
fn restore_best(path: &Path, best: Option<&BestEval>) -> anyhow::Result<Option<&'static str>> {
    let current = match std::fs::read(path) {
        Ok(bytes) => Some(bytes),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => None,
        Err(e) => return Err(e).with_context(|| format!("reading {}", path.display())),
    };
    match (best, current) {
        (Some(b), Some(c)) if c == b.model => Ok(None),
        (Some(b), _) => write_atomic(path, &b.model).map(|()| Some("best.d3po restored")),
        (None, Some(_)) => std::fs::remove_file(path)
            .with_context(|| format!("removing {}", path.display()))
            .map(|()| Some("best.d3po of an uncommitted evaluation removed")),
        (None, None) => Ok(None),
    }
}

/// Writes `checkpoint.json` atomically ([`write_atomic`]). Only given states
/// after an update that passed the divergence check, so a diverged state is
/// never saved.
fn save_checkpoint(out: &Path, checkpoint: &Checkpoint) -> anyhow::Result<()> {
    write_atomic(
        &out.join("checkpoint.json"),
        &serde_json::to_vec(checkpoint)?,
    )
}

/// `eval.json` (the full report), `front.csv` (one point per line) and
/// `front.svg` (with the untrained policy's front when the run evaluated it).
fn write_report(
    out: &Path,
    report: &EvalReport,
    names: &[String],
    options: &EnvOptions,
) -> anyhow::Result<()> {
    write_atomic(
        &out.join("eval.json"),
        serde_json::to_string_pretty(report)?.as_bytes(),
    )?;
    let mut csv = String::new();
    for p in &report.front {
        let row: Vec<String> = p.iter().map(|v| format!("{v}")).collect();
        csv.push_str(&row.join(","));
        csv.push('\n');
    }
    write_atomic(&out.join("front.csv"), csv.as_bytes())?;
    let initial: Option<EvalReport> = std::fs::read(out.join("eval_initial.json"))
        .ok()
        .and_then(|b| serde_json::from_slice(&b).ok());
    let run = out
        .file_name()
        .map_or("run".into(), |n| n.to_string_lossy().into_owned());
    write_atomic(
        &out.join("front.svg"),
        crate::plot::report_svg(report, names, &run, options, initial.as_ref()).as_bytes(),
    )?;
    Ok(())
}
