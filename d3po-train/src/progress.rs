//! Progress of long computations (Pareto filtering, hypervolume), reported to
//! whoever asked: the library computes, the caller decides what to show.
//!
//! A computation announces a *stage* with a total number of units and
//! reports how many are done at about every percent, so a reporter is called
//! some hundred times per stage whatever its size. [`Silent`] ignores
//! everything; the CLI prints throttled lines on stderr.

use std::sync::atomic::{AtomicU64, Ordering};

/// Receives progress. Called from the computing threads, so it must be
/// `Sync` and cheap.
pub trait Progress: Sync {
    /// `done` of `total` units of `stage` are finished (`done` = 0 announces
    /// the stage, `done` = `total` ends it).
    fn report(&self, stage: &str, done: u64, total: u64);
}

/// Reports nothing.
pub struct Silent;

impl Progress for Silent {
    fn report(&self, _stage: &str, _done: u64, _total: u64) {}
}

/// Counts the units of one stage (from any thread) and forwards a report
/// each time another percent is done.
pub struct Ticker<'p> {
    progress: &'p dyn Progress,
    stage: &'static str,
    total: u64,
    step: u64,
    done: AtomicU64,
}

impl<'p> Ticker<'p> {
    /// Starts `stage` of `total` units (reported as 0 done).
    pub fn start(progress: &'p dyn Progress, stage: &'static str, total: u64) -> Self {
        progress.report(stage, 0, total);
        Ticker {
            progress,
            stage,
            total,
            step: (total / 100).max(1),
            done: AtomicU64::new(0),
        }
    }

    /// Adds `units` done; reports when a percent boundary is crossed.
    pub fn add(&self, units: u64) {
        let before = self.done.fetch_add(units, Ordering::Relaxed);
        let after = before + units;
        if after / self.step > before / self.step && after < self.total {
            self.progress.report(self.stage, after, self.total);
        }
    }

    /// Ends the stage (reported as `total` done).
    pub fn finish(self) {
        self.progress.report(self.stage, self.total, self.total);
    }
}
