//! End-to-end preference-update latency over the iceoryx2 channel: a
//! publisher on one core writes ω, a controller on the other polls, sees it
//! and applies it (checks the dimension and stores it as the ω for the next
//! `act`). Latency = controller's clock after applying − the publisher's
//! clock before writing.
//!
//! ```sh
//! cargo run --release -p d3po-infer --features ipc --example pref_latency -- [UPDATES] [--processes]
//! ```
//!
//! Ping-pong: the next update is written only after the previous one was
//! applied, so every update is measured.
//! * default — two threads of one process, each with its own iceoryx2 node;
//! * `--processes` — the controller is a second process (this binary re-run
//!   with `--controller`), as in deployment. Both sides read
//!   `CLOCK_MONOTONIC` (one clock for the whole machine); the controller
//!   reports each applied update over a pipe, after taking its time.
//!
//! Default 100 000 updates; prints p50/p90/p99/p99.9/max. Publisher pinned to
//! core 0, controller to core 1 (core_affinity). An example rather than a
//! criterion bench: it reports a latency distribution and builds without the
//! trainer.

use std::io::{BufRead, BufReader, Write};
use std::process::{Command, Stdio};
use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use d3po_infer::Preference;
use d3po_infer::ipc::{PrefPublisher, PrefSubscriber, PrefUpdate};

const PREF_DIM: usize = 9;
/// Two-process mode: pause between a report and the next update.
const SETTLE_NS: u64 = 20_000;

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    d3po_infer::ipc::log_errors_only();
    if let Some(at) = args.iter().position(|a| a == "--controller") {
        let service = args.get(at + 1);
        let last = args.get(at + 2).and_then(|a| a.parse::<u64>().ok());
        let (Some(service), Some(last)) = (service, last) else {
            eprintln!("usage: pref_latency --controller SERVICE LAST_SEQ (started by --processes)");
            std::process::exit(2);
        };
        return controller_process(service, last);
    }
    // The first numeric argument, if any, is the number of updates.
    let updates: u64 = args
        .iter()
        .find_map(|a| a.parse().ok())
        .unwrap_or(100_000)
        .max(1);
    let service = format!("d3po-bench/latency-{}", std::process::id());
    let (mode, mut lat) = if args.iter().any(|a| a == "--processes") {
        ("two processes", two_processes(&service, updates))
    } else {
        ("two threads", two_threads(&service, updates))
    };
    lat.sort_unstable();
    let q = |p: f64| lat[((lat.len() as f64 - 1.0) * p).round() as usize];
    println!(
        "preference update latency, {mode}: {} updates (publisher core 0, controller core 1):",
        lat.len()
    );
    println!(
        "p50 {} ns  p90 {} ns  p99 {} ns  p99.9 {} ns  max {} ns",
        q(0.5),
        q(0.9),
        q(0.99),
        q(0.999),
        lat[lat.len() - 1]
    );
}

/// Publisher on this thread, controller on a second thread.
fn two_threads(service: &str, updates: u64) -> Vec<u64> {
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    let epoch = Instant::now();
    let applied = Arc::new(AtomicU64::new(0));
    let applied_at = Arc::new(AtomicU64::new(0));
    let ready = Arc::new(AtomicU64::new(0));

    let controller = {
        let (applied, applied_at, ready) = (applied.clone(), applied_at.clone(), ready.clone());
        let (service, cores) = (service.to_owned(), cores.clone());
        std::thread::spawn(move || {
            pin(&cores, 1);
            let mut sub = PrefSubscriber::open(&service).expect("open subscriber");
            let mut current = uniform();
            ready.store(1, Ordering::Release);
            let mut seen = 0;
            while seen < updates {
                if let Some(seq) = poll_and_apply(&mut sub, &mut current) {
                    applied_at.store(epoch.elapsed().as_nanos() as u64, Ordering::Relaxed);
                    applied.store(seq, Ordering::Release);
                    seen += 1;
                }
            }
            std::hint::black_box(current);
        })
    };

    pin(&cores, 0);
    while ready.load(Ordering::Acquire) == 0 {
        std::thread::yield_now();
    }
    let mut publ = PrefPublisher::open(service).expect("open publisher");
    let mut lat = Vec::with_capacity(updates as usize);
    let mut w = [0.1f32; PREF_DIM];
    for i in 0..updates {
        next_weights(&mut w, i);
        let t0 = epoch.elapsed().as_nanos() as u64;
        let seq = publ.publish(&w).expect("publish");
        let spin_start = Instant::now();
        while applied.load(Ordering::Acquire) != seq {
            std::hint::spin_loop();
            assert!(
                spin_start.elapsed() < Duration::from_secs(10),
                "update {seq} lost"
            );
        }
        lat.push(applied_at.load(Ordering::Relaxed).saturating_sub(t0));
    }
    controller.join().expect("controller thread");
    lat
}

/// Publisher in this process, controller in a child process, ping-pong: the
/// child reports "seq ns" on its stdout after applying each update (the
/// report is taken after the clock, so its cost is not in the latency), and
/// the next update is written when that report has arrived.
fn two_processes(service: &str, updates: u64) -> Vec<u64> {
    // Spawn before pinning: the child inherits this process's affinity mask
    // and must still see both cores.
    let exe = std::env::current_exe().expect("own path");
    let mut child = Command::new(exe)
        .args(["--controller", service, &updates.to_string()])
        .stdout(Stdio::piped())
        .spawn()
        .expect("spawn controller process");
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    pin(&cores, 0);
    let from_child = child.stdout.take().expect("piped stdout");
    // Spin on the report instead of sleeping in `read`: a publisher woken
    // from sleep writes its next update from a cold core, which is not what
    // is being measured.
    rustix::io::ioctl_fionbio(&from_child, true).expect("non-blocking pipe");
    let mut from_child = BufReader::new(from_child);
    let mut line = String::new();
    spin_read_line(&mut from_child, &mut line);
    assert_eq!(line.trim(), "ready", "controller did not start");

    let mut publ = PrefPublisher::open(service).expect("open publisher");
    let mut lat = Vec::with_capacity(updates as usize);
    let mut w = [0.1f32; PREF_DIM];
    for i in 0..updates {
        next_weights(&mut w, i);
        let t0 = monotonic_ns();
        let seq = publ.publish(&w).expect("publish");
        spin_read_line(&mut from_child, &mut line);
        let mut words = line.split_whitespace().map(|w| w.parse::<u64>().ok());
        let (Some(Some(seen)), Some(Some(t))) = (words.next(), words.next()) else {
            panic!("bad controller report {line:?}")
        };
        assert_eq!(seen, seq, "controller applied another update");
        lat.push(t.saturating_sub(t0));
        // Let the controller come back from its `write` to polling, so the
        // next update does not race the report's system call.
        let settle = monotonic_ns() + SETTLE_NS;
        while monotonic_ns() < settle {
            std::hint::spin_loop();
        }
    }
    assert!(child.wait().expect("controller exit").success());
    lat
}

/// Reads one line from a non-blocking pipe, spinning while it is empty.
fn spin_read_line(from: &mut impl BufRead, line: &mut String) {
    line.clear();
    loop {
        match from.read_line(line) {
            Ok(0) => panic!("controller exited"),
            Ok(_) if line.ends_with('\n') => return,
            Ok(_) => {}
            Err(e) if e.kind() == std::io::ErrorKind::WouldBlock => std::hint::spin_loop(),
            Err(e) => panic!("controller report: {e}"),
        }
    }
}

/// The child of `--processes`: applies updates until sequence `last`,
/// reporting each one.
fn controller_process(service: &str, last: u64) {
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    pin(&cores, 1);
    let mut sub = PrefSubscriber::open(service).expect("open subscriber");
    let mut current = uniform();
    let mut out = std::io::stdout().lock();
    writeln!(out, "ready")
        .and_then(|()| out.flush())
        .expect("stdout");
    loop {
        if let Some(seq) = poll_and_apply(&mut sub, &mut current) {
            let t = monotonic_ns();
            writeln!(out, "{seq} {t}")
                .and_then(|()| out.flush())
                .expect("stdout");
            if seq >= last {
                break;
            }
        }
    }
    std::hint::black_box(current);
}

/// What a controller does per tick: poll, and on a new valid ω store it.
/// Returns the sequence number applied.
fn poll_and_apply(sub: &mut PrefSubscriber, current: &mut Preference) -> Option<u64> {
    match sub.poll() {
        PrefUpdate::Changed { seq, pref } => {
            if let Ok(p) = Preference::for_dim(pref.as_slice(), PREF_DIM) {
                *current = p;
            }
            Some(seq)
        }
        PrefUpdate::Rejected { .. } => panic!("bench publishes valid values"),
        PrefUpdate::Unchanged => {
            std::hint::spin_loop();
            None
        }
    }
}

fn uniform() -> Preference {
    Preference::new(&[1.0; PREF_DIM]).expect("uniform")
}

/// A different valid ω for every update.
fn next_weights(w: &mut [f32; PREF_DIM], i: u64) {
    w[(i % PREF_DIM as u64) as usize] = 0.1 + (i % 7) as f32 * 0.1;
}

/// CLOCK_MONOTONIC in ns: the same clock in every process of the machine
/// (`Instant` is too, but cannot be sent to another process).
fn monotonic_ns() -> u64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}

/// Pins the calling thread to the `i`-th core (wrapping), if cores are known.
fn pin(cores: &[core_affinity::CoreId], i: usize) {
    if let Some(core) = cores.get(i % cores.len().max(1)) {
        core_affinity::set_for_current(*core);
    }
}
