//! End-to-end preference-update latency over the iceoryx2 channel: a
//! publisher thread on one core writes ω, a controller thread on the other
//! polls, sees it and applies it (checks the dimension and stores it as the
//! ω for the next `act`). Latency = controller's clock after applying − the
//! publisher's clock before writing (same process, same monotonic clock);
//! each thread has its own iceoryx2 node, so the value crosses shared memory
//! exactly as between processes. Ping-pong: the next update is written only
//! after the previous one was applied, so every update is measured.
//!
//! `cargo run --release -p d3po-infer --features ipc --example pref_latency [-- UPDATES]`
//! (default 100 000); prints p50/p90/p99/p99.9/max. Threads pinned to cores 0
//! and 1 with core_affinity. (An example rather than a criterion bench: it
//! reports a latency distribution, and builds without the trainer.)

use std::sync::Arc;
use std::sync::atomic::{AtomicU64, Ordering};
use std::time::{Duration, Instant};

use d3po_infer::Preference;
use d3po_infer::ipc::{PrefPublisher, PrefSubscriber, PrefUpdate};

const PREF_DIM: usize = 9;

fn main() {
    // The first numeric argument, if any, is the number of updates.
    let updates: u64 = std::env::args()
        .skip(1)
        .find_map(|a| a.parse().ok())
        .unwrap_or(100_000)
        .max(1);
    d3po_infer::ipc::log_errors_only();
    let service = format!("d3po-bench/latency-{}", std::process::id());
    let cores = core_affinity::get_core_ids().unwrap_or_default();
    let epoch = Instant::now();
    let applied = Arc::new(AtomicU64::new(0));
    let applied_at = Arc::new(AtomicU64::new(0));
    let ready = Arc::new(AtomicU64::new(0));

    let controller = {
        let (applied, applied_at, ready, service, cores) = (
            applied.clone(),
            applied_at.clone(),
            ready.clone(),
            service.clone(),
            cores.clone(),
        );
        std::thread::spawn(move || {
            pin(&cores, 1);
            let mut sub = PrefSubscriber::open(&service).expect("open subscriber");
            let mut current = Preference::new(&[1.0; PREF_DIM]).expect("uniform");
            ready.store(1, Ordering::Release);
            let mut seen = 0;
            while seen < updates {
                match sub.poll() {
                    PrefUpdate::Changed { seq, pref } => {
                        if let Ok(p) = Preference::for_dim(pref.as_slice(), PREF_DIM) {
                            current = p;
                        }
                        let t = epoch.elapsed().as_nanos() as u64;
                        applied_at.store(t, Ordering::Relaxed);
                        applied.store(seq, Ordering::Release);
                        seen += 1;
                    }
                    PrefUpdate::Rejected { .. } => panic!("bench publishes valid values"),
                    PrefUpdate::Unchanged => std::hint::spin_loop(),
                }
            }
            std::hint::black_box(current);
        })
    };

    pin(&cores, 0);
    while ready.load(Ordering::Acquire) == 0 {
        std::thread::yield_now();
    }
    let mut publ = PrefPublisher::open(&service).expect("open publisher");
    let mut lat = Vec::with_capacity(updates as usize);
    let mut w = [0.1f32; PREF_DIM];
    for i in 0..updates {
        w[(i % PREF_DIM as u64) as usize] = 0.1 + (i % 7) as f32 * 0.1;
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
    lat.sort_unstable();
    let q = |p: f64| lat[((lat.len() as f64 - 1.0) * p).round() as usize];
    println!(
        "preference update latency over {} updates (publisher core 0, controller core 1):",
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

/// Pins the calling thread to the `i`-th core (wrapping), if cores are known.
fn pin(cores: &[core_affinity::CoreId], i: usize) {
    if let Some(core) = cores.get(i % cores.len().max(1)) {
        core_affinity::set_for_current(*core);
    }
}
