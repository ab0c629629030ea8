//! `d3po-train pref set|watch --service NAME`: publish the preference ω that
//! running controllers apply on their next tick, or print the updates a
//! controller would see (d3po-infer's iceoryx2 preference channel).

use anyhow::{Context, bail};
use clap::{Args, Subcommand};
use d3po_infer::ipc::{PrefPublisher, PrefSubscriber, PrefUpdate};
use std::time::Duration;

/// Arguments of `pref`.
#[derive(Args)]
pub struct PrefArgs {
    #[command(subcommand)]
    command: PrefCommand,
}

#[derive(Subcommand)]
enum PrefCommand {
    /// Publish a preference (comma-separated weights, normalised to sum 1).
    Set {
        /// iceoryx2 service name the controllers subscribe to.
        #[arg(long)]
        service: String,
        /// Weights, e.g. 0.2,0.3,0.5 (finite, non-negative, not all zero).
        #[arg(allow_hyphen_values = true)]
        weights: String,
        /// Keep the service open after publishing (until killed), so that
        /// controllers starting later still find the value.
        #[arg(long)]
        hold: bool,
    },
    /// Print every preference update (one line each: sequence, weights) until killed.
    Watch {
        /// iceoryx2 service name.
        #[arg(long)]
        service: String,
        /// Polling period in milliseconds.
        #[arg(long, default_value_t = 10)]
        interval_ms: u64,
        /// Stop after this many updates.
        #[arg(long)]
        count: Option<u64>,
    },
}

/// Runs `pref`.
pub fn run(args: PrefArgs) -> anyhow::Result<()> {
    // iceoryx2's own warnings (e.g. "no config file") are noise here.
    d3po_infer::ipc::log_errors_only();
    match args.command {
        PrefCommand::Set {
            service,
            weights,
            hold,
        } => set(&service, &weights, hold),
        PrefCommand::Watch {
            service,
            interval_ms,
            count,
        } => watch(&service, Duration::from_millis(interval_ms), count),
    }
}

/// Parses `0.2,0.3,0.5`, naming the entry that is not a number.
fn parse_weights(text: &str) -> anyhow::Result<Vec<f32>> {
    text.split(',')
        .enumerate()
        .map(|(i, w)| {
            w.trim()
                .parse::<f32>()
                .with_context(|| format!("weight {i} (`{w}`) is not a number"))
        })
        .collect()
}

fn set(service: &str, weights: &str, hold: bool) -> anyhow::Result<()> {
    let weights = parse_weights(weights)?;
    // Checked before the service is opened, so a bad vector touches no shared
    // memory; no model is involved, so a wrong length is judged against the
    // channel's limit (d3po_infer::limits::MAX_PREF_DIM).
    d3po_infer::Preference::new(&weights).context("invalid weights")?;
    let mut publisher =
        PrefPublisher::open(service).with_context(|| format!("opening service `{service}`"))?;
    let seq = publisher
        .publish(&weights)
        .with_context(|| format!("publishing {weights:?}"))?;
    println!("{seq}");
    let listeners = publisher.other_nodes();
    eprintln!("published update {seq} on `{service}` ({listeners} other process(es) attached)");
    if hold {
        eprintln!("holding the service open; stop with Ctrl-C");
        loop {
            std::thread::sleep(Duration::from_secs(3600));
        }
    }
    if listeners == 0 {
        eprintln!(
            "warning: no controller holds `{service}`: the value disappears when this \
             command exits (use --hold to keep it for controllers that start later)"
        );
    }
    Ok(())
}

fn watch(service: &str, interval: Duration, count: Option<u64>) -> anyhow::Result<()> {
    if count == Some(0) {
        bail!("--count must be at least 1");
    }
    let mut subscriber =
        PrefSubscriber::open(service).with_context(|| format!("opening service `{service}`"))?;
    eprintln!("watching `{service}`");
    let mut seen = 0u64;
    loop {
        match subscriber.poll() {
            PrefUpdate::Unchanged => std::thread::sleep(interval),
            PrefUpdate::Changed { seq, pref } => {
                let values: Vec<String> = pref.as_slice().iter().map(|v| v.to_string()).collect();
                println!("{seq}\t{}", values.join(","));
                seen += 1;
            }
            PrefUpdate::Rejected { seq, error } => {
                eprintln!("update {seq} rejected: {error}");
                seen += 1;
            }
        }
        if count.is_some_and(|c| seen >= c) {
            return Ok(());
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn weights_parse_and_name_the_bad_entry() {
        assert_eq!(parse_weights("0.2, 0.3,0.5").unwrap(), vec![0.2, 0.3, 0.5]);
        let e = parse_weights("0.2,x,0.5").unwrap_err();
        assert!(format!("{e:#}").contains("weight 1 (`x`)"), "{e:#}");
    }
}
