//! `d3po-train` command line. Human output goes to stderr, machine output to
//! stdout (`--json`, CSV) or files.

mod cli;

use clap::{Parser, Subcommand};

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
    Env(cli::env::EnvArgs),
    /// Metrics (HV, EU, SP, …) of a front stored as CSV.
    Metrics(cli::metrics::MetricsArgs),
    /// Train a preference-conditioned policy with D3PO.
    Train(cli::train::TrainArgs),
    /// Evaluate a saved model (HV, EU, SP, front) with the paper's or the authors' protocol.
    Eval(cli::eval::EvalArgs),
    /// Learning curves and final fronts of training runs, as SVG.
    Plot(cli::plot::PlotArgs),
    /// Export a training checkpoint's actor as a d3po-infer model file.
    Export(cli::export::ExportArgs),
    /// Publish or watch the live preference of running controllers (iceoryx2).
    Pref(cli::pref::PrefArgs),
    /// Live web demo: watch a policy, move the preference sliders (iceoryx2 under the hood).
    Demo(cli::demo::DemoArgs),
    /// The demo's policy process (started and supervised by `demo`).
    #[command(hide = true)]
    DemoPolicy(cli::demo::DemoPolicyArgs),
}

fn main() -> std::process::ExitCode {
    let cli = Cli::parse();
    let result = match cli.command {
        Command::Env(args) => cli::env::run(args),
        Command::Metrics(args) => cli::metrics::run(args),
        Command::Train(args) => cli::train::run(args),
        Command::Eval(args) => cli::eval::run(args),
        Command::Plot(args) => cli::plot::run(args),
        Command::Export(args) => cli::export::run(args),
        Command::Pref(args) => cli::pref::run(args),
        Command::Demo(args) => cli::demo::run(args),
        Command::DemoPolicy(args) => cli::demo::run_policy(args),
    };
    match result {
        Ok(()) => std::process::ExitCode::SUCCESS,
        // Said already, with what was saved.
        Err(e) if e.is::<cli::train::Interrupted>() => std::process::ExitCode::from(130),
        Err(e) => {
            eprintln!("error: {e:#}");
            std::process::ExitCode::FAILURE
        }
    }
}
