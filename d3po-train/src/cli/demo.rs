//! `d3po-train demo --model FILE [--env ID] [--port P]`: the live web demo,
//! and `demo-policy` (hidden), the policy process it starts and supervises.
//! See `crate::demo` for the design.

use std::net::IpAddr;
use std::path::PathBuf;

use crate::demo::ipc::ServiceNames;
use crate::demo::policy::{self, PolicyOptions};
use crate::demo::server::{self, ServerOptions};
use crate::env::EnvOptions;
use clap::Args;

/// Arguments of `demo`.
#[derive(Args)]
#[command(after_help = "\
Open the URL printed on stdout, e.g. http://127.0.0.1:8787/?token=3f9c…: the token is \
made afresh each run and the page sends it on every API call; API requests without it, \
with a Host other than this server's or an Origin other than the page's, and POSTs that \
are not application/json get 403. Scripts: send the token as the X-D3PO-Token header or \
the token query parameter (curl 'http://127.0.0.1:8787/api/state?token=…').")]
pub struct DemoArgs {
    /// Model file written by `train` (e.g. runs/building-9d-s0/model.d3po).
    #[arg(long)]
    model: PathBuf,
    /// Environment id; must match the model (default: the id stored in the model, unless it
    /// is a Python env: a model file never starts Python on its own).
    #[arg(long)]
    env: Option<String>,
    /// Port of the web page (0 picks a free one; the URL is printed on stdout).
    #[arg(long, default_value_t = 8787)]
    port: u16,
    /// Address to listen on. The URL's token is the only access control and the
    /// traffic is plain HTTP: keep it local.
    #[arg(long, default_value = "127.0.0.1")]
    bind: IpAddr,
    /// Instance name in the iceoryx2 service names d3po/demo/<NAME>/{pref,telemetry,control}
    /// (default: p<port>).
    #[arg(long, value_name = "NAME")]
    service: Option<String>,
    /// Episode k of the policy process is reset with seed SEED + k.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Initial speed in environment steps per second.
    #[arg(long, default_value_t = 20.0)]
    speed: f32,
    /// Environment option KEY=VALUE (repeatable).
    #[arg(long = "option", value_name = "KEY=VALUE")]
    options: Vec<String>,
}

/// Runs `demo`.
pub fn run(args: DemoArgs) -> anyhow::Result<()> {
    server::run(ServerOptions {
        model: args.model,
        env: args.env,
        env_options: args.options,
        bind: args.bind,
        port: args.port,
        instance: args.service,
        seed: args.seed,
        steps_per_second: args.speed,
    })
}

/// Arguments of `demo-policy` (started by `demo`).
#[derive(Args)]
pub struct DemoPolicyArgs {
    /// Model file.
    #[arg(long)]
    model: PathBuf,
    /// Environment id (default: the model's).
    #[arg(long)]
    env: Option<String>,
    /// Instance name of the services (as given to or chosen by `demo`).
    #[arg(long, value_name = "NAME")]
    service: String,
    /// Episode k is reset with seed SEED + k.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Steps per second until the server's control state arrives.
    #[arg(long, default_value_t = 20.0)]
    speed: f32,
    /// Environment option KEY=VALUE (repeatable).
    #[arg(long = "option", value_name = "KEY=VALUE")]
    options: Vec<String>,
    /// Exit as soon as the parent process is not this pid (the server).
    #[arg(long)]
    parent_pid: Option<u32>,
}

/// Runs `demo-policy`.
pub fn run_policy(args: DemoPolicyArgs) -> anyhow::Result<()> {
    anyhow::ensure!(
        crate::demo::wire::SPEED_RANGE.contains(&args.speed),
        "--speed out of range"
    );
    policy::run(PolicyOptions {
        model: args.model,
        env: args.env,
        env_options: EnvOptions::parse(&args.options)?,
        services: ServiceNames::new(&args.service),
        seed: args.seed,
        steps_per_second: args.speed,
        parent_pid: args.parent_pid,
    })
}
