//! The `d3po-train` command line, one file per verb. It lives in the library
//! (feature `cli`) so that the binary and the Python package (`python -m
//! d3po`, `d3po.train`) run the same code: [`main`] takes the arguments
//! instead of reading the process's own. Human output goes to stderr,
//! machine output to stdout (`--json`, CSV) or files.

use std::ffi::OsString;
use std::process::ExitCode;

use clap::{Parser, Subcommand};

#[cfg(feature = "demo")]
pub mod demo;
pub mod env;
pub mod eval;
pub mod export;
pub mod human;
pub mod metrics;
pub mod plot;
#[cfg(feature = "demo")]
pub mod pref;
pub mod run_dir;
mod stderr_progress;
pub mod train;

#[derive(Parser)]
#[command(
    name = "d3po-train",
    version,
    about = "D3PO multi-objective RL: train, evaluate, inspect environments"
)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// List, describe and roll out environments.
    Env(env::EnvArgs),
    /// Metrics (HV, EU, SP, …) of a front stored as CSV.
    Metrics(metrics::MetricsArgs),
    /// Train a preference-conditioned policy with D3PO.
    Train(train::TrainArgs),
    /// Evaluate a saved model (HV, EU, SP, front) with the paper's or the authors' protocol.
    Eval(eval::EvalArgs),
    /// Learning curves and final fronts of training runs, as SVG.
    Plot(plot::PlotArgs),
    /// Export a training checkpoint's actor as a d3po-infer model file.
    Export(export::ExportArgs),
    /// Publish or watch the live preference of running controllers (iceoryx2).
    #[cfg(feature = "demo")]
    Pref(pref::PrefArgs),
    /// Live web demo: watch a policy, move the preference sliders (iceoryx2 under the hood).
    #[cfg(feature = "demo")]
    Demo(demo::DemoArgs),
    /// The demo's policy process (started and supervised by `demo`).
    #[cfg(feature = "demo")]
    #[command(hide = true)]
    DemoPolicy(demo::DemoPolicyArgs),
}

/// Runs the command line `args` (the program name first, as in
/// `std::env::args_os`) like the binary: messages on stderr, and the exit
/// code returned (see [`main_code`]).
pub fn main<I, T>(args: I) -> ExitCode
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    ExitCode::from(main_code(args))
}

/// [`main`]'s exit code as a number: 0; 1 with the error on stderr; 130
/// after an interrupted `train` (it said what it saved); 2 (clap's) for bad
/// arguments. `--help`/`--version` print to stdout and give 0.
pub fn main_code<I, T>(args: I) -> u8
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    match execute(args) {
        Ok(()) => 0,
        Err(Failure::Usage(e)) => {
            // Help and version are "errors" to clap; `print` sends them to
            // stdout and real errors to stderr, as `Cli::parse` would.
            let _ = e.print();
            u8::try_from(e.exit_code()).unwrap_or(2)
        }
        Err(Failure::Command(e)) if is_interrupted(&e) => 130,
        Err(Failure::Command(e)) => {
            eprintln!("error: {e:#}");
            1
        }
    }
}

/// Why [`execute`] did not complete.
#[derive(Debug)]
pub enum Failure {
    /// The arguments were rejected (or were `--help`/`--version`).
    Usage(clap::Error),
    /// The command ran and failed, or `train` was interrupted
    /// ([`is_interrupted`]).
    Command(anyhow::Error),
}

/// Parses `args` (the program name first) and runs the command, printing
/// nothing of its own: for callers that report errors their way (the
/// Python package raises them).
pub fn execute<I, T>(args: I) -> Result<(), Failure>
where
    I: IntoIterator<Item = T>,
    T: Into<OsString> + Clone,
{
    let cli = Cli::try_parse_from(args).map_err(Failure::Usage)?;
    run(cli.command).map_err(Failure::Command)
}

/// Whether `e` is `train` stopping on Ctrl-C/SIGTERM after committing (said
/// already, with what was saved).
pub fn is_interrupted(e: &anyhow::Error) -> bool {
    e.is::<train::Interrupted>()
}

fn run(command: Command) -> anyhow::Result<()> {
    match command {
        Command::Env(args) => env::run(args),
        Command::Metrics(args) => metrics::run(args),
        Command::Train(args) => train::run(args),
        Command::Eval(args) => eval::run(args),
        Command::Plot(args) => plot::run(args),
        Command::Export(args) => export::run(args),
        #[cfg(feature = "demo")]
        Command::Pref(args) => pref::run(args),
        #[cfg(feature = "demo")]
        Command::Demo(args) => demo::run(args),
        #[cfg(feature = "demo")]
        Command::DemoPolicy(args) => demo::run_policy(args),
    }
}
