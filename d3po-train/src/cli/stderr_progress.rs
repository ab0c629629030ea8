//! Progress lines on stderr for the long computations of `metrics` (stdout
//! stays the JSON alone): at most one line per interval, plus the end of
//! every stage that printed anything, so short runs stay quiet.

use std::sync::Mutex;
use std::time::{Duration, Instant};

use crate::progress::Progress;

/// Prints `metrics: STAGE: DONE/TOTAL (P%), T s` on stderr.
pub struct StderrProgress {
    every: Duration,
    start: Instant,
    /// When the last line was printed, and for which stage.
    last: Mutex<(Instant, String)>,
}

impl StderrProgress {
    /// A reporter printing at most every `every` (zero: every report).
    pub fn new(every: Duration) -> Self {
        let start = Instant::now();
        StderrProgress {
            every,
            start,
            last: Mutex::new((start, String::new())),
        }
    }
}

impl Progress for StderrProgress {
    fn report(&self, stage: &str, done: u64, total: u64) {
        let now = Instant::now();
        // A poisoned lock only means another thread panicked mid-print.
        let mut last = self.last.lock().unwrap_or_else(|e| e.into_inner());
        let ends_a_printed_stage = done == total && last.1 == stage;
        if now.duration_since(last.0) < self.every && !ends_a_printed_stage {
            return;
        }
        let percent = if total == 0 {
            100.0
        } else {
            100.0 * done as f64 / total as f64
        };
        eprintln!(
            "metrics: {stage}: {done}/{total} ({percent:.0}%), {:.1} s",
            now.duration_since(self.start).as_secs_f64()
        );
        *last = (now, stage.to_string());
    }
}
