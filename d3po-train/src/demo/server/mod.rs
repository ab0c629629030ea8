//! `d3po-train demo`: the web server. It checks the model, binds the port,
//! opens the iceoryx2 services (bridge thread), starts and supervises the
//! policy process, and serves the page and its API (axum on a
//! single-threaded tokio runtime: a handful of local pages need no more).

mod bridge;
mod command;
pub mod guard;
mod meta;
pub mod routes;
mod state;
mod supervisor;

use std::io::Write as _;
use std::net::{IpAddr, TcpListener};
use std::path::PathBuf;
use std::sync::{Arc, mpsc};

use anyhow::{Context, anyhow};

use super::ipc::ServiceNames;
use super::model;
use super::wire::{ControlState, SPEED_RANGE};
use crate::env::EnvOptions;

/// Everything `demo` needs.
pub struct ServerOptions {
    /// Model file.
    pub model: PathBuf,
    /// Environment id (default: the model's).
    pub env: Option<String>,
    /// Environment options, `KEY=VALUE`.
    pub env_options: Vec<String>,
    /// Address to bind.
    pub bind: IpAddr,
    /// Port (0: any free port; the URL is printed).
    pub port: u16,
    /// Instance name in the service names (default `p<port>`).
    pub instance: Option<String>,
    /// Seed of the policy process's episodes.
    pub seed: u64,
    /// Initial step rate.
    pub steps_per_second: f32,
}

/// Runs the demo until the process is stopped.
pub fn run(opts: ServerOptions) -> anyhow::Result<()> {
    anyhow::ensure!(
        SPEED_RANGE.contains(&opts.steps_per_second),
        "--speed must be in [{}, {}] steps per second",
        SPEED_RANGE.start(),
        SPEED_RANGE.end()
    );
    let options = EnvOptions::parse(&opts.env_options)?;
    let checked = model::load(&opts.model, opts.env.as_deref(), &options)?;
    let listener = TcpListener::bind((opts.bind, opts.port)).map_err(|e| {
        if e.kind() == std::io::ErrorKind::AddrInUse {
            anyhow!(
                "port {} on {} is already in use: pick another with --port (0 picks a free one)",
                opts.port,
                opts.bind
            )
        } else {
            anyhow!("cannot listen on {}:{}: {e}", opts.bind, opts.port)
        }
    })?;
    let addr = listener.local_addr()?;
    let guard = Arc::new(guard::Guard::new(addr, guard::Guard::random_token()?));
    let instance = opts.instance.unwrap_or_else(|| format!("p{}", addr.port()));
    let services = ServiceNames::new(&instance);
    let meta = meta::meta(
        &checked.spec,
        &options,
        &services,
        &opts.model.display().to_string(),
    )?;

    let (commands, command_rx) = mpsc::channel();
    let control = ControlState {
        paused: false,
        steps_per_second: opts.steps_per_second,
        reset_gen: 0,
    };
    let shared = Arc::new(state::Shared::new(
        meta.to_string(),
        checked.spec.reward_dim(),
        control,
        commands,
    ));
    let (ready_tx, ready_rx) = mpsc::channel();
    {
        let (services, shared) = (services.clone(), shared.clone());
        std::thread::Builder::new()
            .name("iceoryx2-bridge".into())
            .spawn(move || bridge::run(services, shared, command_rx, ready_tx))?;
    }
    ready_rx
        .recv()
        .map_err(|_| anyhow!("the iceoryx2 bridge thread stopped"))??;

    // The child gets an absolute model path: its working directory is ours,
    // but an absolute path also reads better in `ps`.
    let model = std::fs::canonicalize(&opts.model).unwrap_or(opts.model.clone());
    let mut args = vec![
        "demo-policy".to_owned(),
        "--model".to_owned(),
        model.display().to_string(),
        "--env".to_owned(),
        checked.env_id.clone(),
        "--service".to_owned(),
        instance.clone(),
        "--seed".to_owned(),
        opts.seed.to_string(),
        "--speed".to_owned(),
        opts.steps_per_second.to_string(),
        "--parent-pid".to_owned(),
        std::process::id().to_string(),
    ];
    for o in &opts.env_options {
        args.extend(["--option".to_owned(), o.clone()]);
    }
    let child = supervisor::ChildSpec {
        exe: std::env::current_exe().context("locating this executable")?,
        args,
    };
    {
        let shared = shared.clone();
        std::thread::Builder::new()
            .name("policy-supervisor".into())
            .spawn(move || supervisor::run(child, shared))?;
    }

    // One line on stdout with the URL (scripts parse it when --port 0); it
    // carries the run's token, without which the API answers 403 (`guard`).
    println!(
        "d3po demo listening on http://{addr}/?{}={}",
        guard::TOKEN_PARAM,
        guard.token()
    );
    std::io::stdout().flush()?;
    eprintln!(
        "demo: {} on {}; services {}, {}, {}",
        opts.model.display(),
        checked.env_id,
        services.pref,
        services.telemetry,
        services.control
    );

    listener.set_nonblocking(true)?;
    tokio::runtime::Builder::new_current_thread()
        .enable_io()
        .enable_time()
        .build()?
        .block_on(async move {
            let listener = tokio::net::TcpListener::from_std(listener)?;
            axum::serve(listener, routes::router(shared, guard)).await
        })
        .context("the web server stopped")
}
