//! How often does this machine take a core away from a busy thread? The
//! floor under every latency tail measured here (`pref_latency`, `act`):
//! one thread per core reads `CLOCK_MONOTONIC` in a tight loop and records
//! every gap between two reads longer than 20 µs — time the thread did not
//! run (preemption, interrupts, on a VM the vCPU being descheduled).
//!
//! `cargo run --release -p d3po-infer --example hiccups [-- SECONDS]`
//! (default 10); prints, per core, the number of gaps, the time lost and the
//! largest gap.

use std::time::Duration;

const GAP_NS: u64 = 20_000;

fn main() {
    let seconds: f64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(10.0);
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    let runs: Vec<_> = cores
        .into_iter()
        .map(|core| std::thread::spawn(move || (core.id, watch(core, seconds))))
        .collect();
    for run in runs {
        let (id, mut gaps) = run.join().expect("watcher thread");
        gaps.sort_unstable();
        let lost: u64 = gaps.iter().sum();
        let over_1ms = gaps.iter().filter(|&&g| g > 1_000_000).count();
        println!(
            "core {id}: {} gaps > 20 µs, {:.1} ms lost of {:.0} ms ({:.2} %), max {:.2} ms, {over_1ms} over 1 ms",
            gaps.len(),
            lost as f64 / 1e6,
            seconds * 1e3,
            lost as f64 / (seconds * 1e7),
            gaps.last().copied().unwrap_or(0) as f64 / 1e6,
        );
    }
}

/// Spins on `core` for `seconds`, returning the gaps longer than [`GAP_NS`].
fn watch(core: core_affinity::CoreId, seconds: f64) -> Vec<u64> {
    core_affinity::set_for_current(core);
    let end = monotonic_ns() + Duration::from_secs_f64(seconds).as_nanos() as u64;
    let mut gaps = Vec::with_capacity(100_000);
    let mut prev = monotonic_ns();
    while prev < end {
        let now = monotonic_ns();
        if now - prev > GAP_NS {
            gaps.push(now - prev);
        }
        prev = now;
    }
    gaps
}

fn monotonic_ns() -> u64 {
    let t = rustix::time::clock_gettime(rustix::time::ClockId::Monotonic);
    t.tv_sec as u64 * 1_000_000_000 + t.tv_nsec as u64
}
