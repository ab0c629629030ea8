//! Keeps one policy process (`d3po-train demo-policy …`) running: starts it,
//! waits for it, restarts it when it exits for any reason (crash, kill,
//! error). The server itself never depends on the child being alive.

use std::path::PathBuf;
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::time::{Duration, Instant};

use super::state::Shared;

/// How to start the policy process.
pub struct ChildSpec {
    /// The executable (this binary).
    pub exe: PathBuf,
    /// Arguments after the executable (`demo-policy …`).
    pub args: Vec<String>,
}

/// A child that lived at least this long is restarted at once; one that
/// exits sooner (a persistent error) is restarted with a growing delay.
const HEALTHY: Duration = Duration::from_secs(3);
const MIN_DELAY: Duration = Duration::from_millis(100);
const MAX_DELAY: Duration = Duration::from_secs(5);

/// Runs forever on its own thread.
pub fn run(spec: ChildSpec, shared: Arc<Shared>) {
    let mut delay = MIN_DELAY;
    loop {
        let started = Instant::now();
        let child = Command::new(&spec.exe)
            .args(&spec.args)
            .stdin(Stdio::null())
            .spawn();
        let why = match child {
            Ok(mut child) => {
                shared.policy_started(child.id());
                match child.wait() {
                    Ok(status) => format!("policy process {} exited: {status}", child.id()),
                    Err(e) => format!("waiting for the policy process failed: {e}"),
                }
            }
            Err(e) => format!("cannot start the policy process: {e}"),
        };
        eprintln!("demo: {why}; restarting");
        shared.policy_exited(why);
        delay = if started.elapsed() >= HEALTHY {
            MIN_DELAY
        } else {
            (delay * 2).min(MAX_DELAY)
        };
        std::thread::sleep(delay);
    }
}
