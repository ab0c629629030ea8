//! The files of a run directory, written so that a kill at any moment (kill
//! -9, a crash, a full disk) leaves them consistent.
//!
//! * Whole files (checkpoint, models, config, reports) are written to
//!   `NAME.tmp` and renamed over `NAME`: a reader sees the old file or the new
//!   one, never a mix. A kill between the two leaves a `*.tmp`;
//!   [`remove_stale_tmp`] deletes them when a run starts or resumes. (The
//!   rename protects against the process dying, not against power loss: no
//!   fsync.)
//! * `metrics.jsonl` grows by one `write` of a whole line per update
//!   ([`MetricsLog`]), so a kill leaves no partial line in practice; should one
//!   exist anyway, [`cut_log`] drops it.
//! * The checkpoint is the commit point. A log line is written before the
//!   checkpoint that includes its update, so the log may run ahead of the
//!   checkpoint, never behind it; on resume [`cut_log`] cuts the log back to
//!   the checkpoint's last update — every line after it describes updates the
//!   resumed run will redo — so the log never has a malformed line or an
//!   update number twice. (The alternative, marking resumed lines and leaving
//!   readers to drop the killed tail, would push that logic into every
//!   reader.)

use anyhow::Context;
use std::io::Write;
use std::path::{Path, PathBuf};

/// The files that make a directory hold a run: `checkpoint.json` (a run to
/// continue) or `model.d3po` (a finished run's result). A new `train`
/// refuses such a directory unless told to replace it (`--overwrite`); a
/// missing or empty directory, or one with other files only, is free.
pub const RUN_MARKERS: [&str; 2] = ["checkpoint.json", "model.d3po"];

/// Every file a run writes, which replacing a run removes first: a file the
/// new run does not write (`eval_initial.json` without `eval_every`) would
/// otherwise pass for its own (and be drawn into its `front.svg`).
pub const RUN_FILES: [&str; 10] = [
    "config.json",
    "metrics.jsonl",
    "checkpoint.json",
    "model.d3po",
    "best.d3po",
    "eval.json",
    "front.csv",
    "front.svg",
    "eval_initial.json",
    "model_initial.d3po",
];

/// The first of [`RUN_MARKERS`] in `dir`, if it holds a run.
pub fn run_in(dir: &Path) -> Option<&'static str> {
    RUN_MARKERS.into_iter().find(|f| dir.join(f).is_file())
}

/// Removes the [`RUN_FILES`] of `dir` (and nothing else); returns how many.
pub fn remove_run(dir: &Path) -> anyhow::Result<usize> {
    let mut removed = 0;
    for f in RUN_FILES {
        let path = dir.join(f);
        match std::fs::remove_file(&path) {
            Ok(()) => removed += 1,
            Err(e) if e.kind() == std::io::ErrorKind::NotFound => {}
            Err(e) => return Err(e).with_context(|| format!("removing {}", path.display())),
        }
    }
    Ok(removed)
}

/// The temporary name of `path` while it is written.
fn tmp_path(path: &Path) -> PathBuf {
    let mut name = path.file_name().unwrap_or_default().to_os_string();
    name.push(".tmp");
    path.with_file_name(name)
}

/// Writes `bytes` to `path` through `path.tmp` and a rename.
pub fn write_atomic(path: &Path, bytes: &[u8]) -> anyhow::Result<()> {
    let tmp = tmp_path(path);
    std::fs::write(&tmp, bytes).with_context(|| format!("writing {}", tmp.display()))?;
    std::fs::rename(&tmp, path)
        .with_context(|| format!("renaming {} to {}", tmp.display(), path.display()))
}

/// Deletes the `*.tmp` files directly in `dir` (left by a kill mid-write);
/// returns how many.
pub fn remove_stale_tmp(dir: &Path) -> anyhow::Result<usize> {
    let mut removed = 0;
    let entries = std::fs::read_dir(dir).with_context(|| format!("listing {}", dir.display()))?;
    for entry in entries {
        let entry = entry.with_context(|| format!("listing {}", dir.display()))?;
        let path = entry.path();
        if path.extension().is_some_and(|e| e == "tmp") && path.is_file() {
            std::fs::remove_file(&path)
                .with_context(|| format!("removing the stale {}", path.display()))?;
            removed += 1;
        }
    }
    Ok(removed)
}

/// What [`cut_log`] kept and dropped.
#[derive(Debug, PartialEq, Eq)]
pub struct LogCut {
    pub kept_lines: usize,
    pub dropped_lines: usize,
    /// Bytes of an unterminated last line, dropped too.
    pub partial_bytes: usize,
}

/// Cuts the metrics log at `path` back to `updates`: keeps the longest
/// prefix of complete, well-formed lines whose `update` numbers strictly
/// increase and are at most `updates`; drops the rest (lines of updates the
/// resumed run redoes, a malformed or partial line). Rewrites the file
/// atomically if anything is dropped; a missing file is an empty log.
pub fn cut_log(path: &Path, updates: u64) -> anyhow::Result<LogCut> {
    let text = read_log(path)?;
    let committed = Committed::of(&text, updates);
    let rest = &text[committed.bytes..];
    let partial_bytes = rest.len() - rest.iter().rposition(|&b| b == b'\n').map_or(0, |i| i + 1);
    let cut = LogCut {
        kept_lines: committed.lines,
        dropped_lines: rest.iter().filter(|&&b| b == b'\n').count(),
        partial_bytes,
    };
    if committed.bytes < text.len() {
        write_atomic(path, &text[..committed.bytes])?;
    }
    Ok(cut)
}

/// The first update in the part of the log at `path` that [`cut_log`]
/// keeps for `updates` whose line carries a finite `eval_hv` (a NaN or
/// infinite HV is logged as `null`): an evaluation the checkpoint of
/// `updates` has committed, so it must hold a best.
pub fn first_evaluation(path: &Path, updates: u64) -> anyhow::Result<Option<u64>> {
    Ok(Committed::of(&read_log(path)?, updates).first_evaluation)
}

fn read_log(path: &Path) -> anyhow::Result<Vec<u8>> {
    match std::fs::read(path) {
        Ok(t) => Ok(t),
        Err(e) if e.kind() == std::io::ErrorKind::NotFound => Ok(Vec::new()),
        Err(e) => Err(e).with_context(|| format!("reading {}", path.display())),
    }
}

/// The committed prefix of a log (see [`cut_log`]).
struct Committed {
    bytes: usize,
    lines: usize,
    first_evaluation: Option<u64>,
}

impl Committed {
    fn of(text: &[u8], updates: u64) -> Self {
        let mut c = Committed {
            bytes: 0,
            lines: 0,
            first_evaluation: None,
        };
        let mut last = 0u64;
        for line in text.split_inclusive(|&b| b == b'\n') {
            if !line.ends_with(b"\n") {
                break; // unterminated: a write cut short
            }
            let Ok(v) = serde_json::from_slice::<serde_json::Value>(line) else {
                break;
            };
            match v.get("update").and_then(|u| u.as_u64()) {
                Some(u) if u > last && u <= updates => {
                    (c.bytes, c.lines, last) = (c.bytes + line.len(), c.lines + 1, u);
                    let evaluated = v.get("eval_hv").and_then(|h| h.as_f64()).is_some();
                    if evaluated && c.first_evaluation.is_none() {
                        c.first_evaluation = Some(u);
                    }
                }
                _ => break,
            }
        }
        c
    }
}

/// `metrics.jsonl`, opened for appending; one `write` per line.
pub struct MetricsLog {
    file: std::fs::File,
    path: PathBuf,
}

impl MetricsLog {
    /// Opens `path` for appending (`fresh`: emptied first).
    pub fn open(path: &Path, fresh: bool) -> anyhow::Result<Self> {
        if fresh {
            write_atomic(path, b"")?;
        }
        let file = std::fs::OpenOptions::new()
            .create(true)
            .append(true)
            .open(path)
            .with_context(|| format!("opening {}", path.display()))?;
        Ok(Self {
            file,
            path: path.to_path_buf(),
        })
    }

    /// Appends `line` as one JSON line in a single write.
    pub fn append(&mut self, line: &impl serde::Serialize) -> anyhow::Result<()> {
        let mut bytes = serde_json::to_vec(line)?;
        bytes.push(b'\n');
        self.file
            .write_all(&bytes)
            .with_context(|| format!("appending to {}", self.path.display()))
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn dir(name: &str) -> PathBuf {
        let d = std::env::temp_dir().join(format!("d3po-run-dir-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        std::fs::create_dir_all(&d).unwrap();
        d
    }

    #[test]
    fn the_log_is_cut_back_to_the_checkpoint() {
        let d = dir("cut");
        let log = d.join("metrics.jsonl");
        // Updates 1..=5, then the killed run's partial line.
        let mut text: String = (1..=5)
            .map(|u| format!("{{\"update\":{u},\"x\":1}}\n"))
            .collect();
        let partial = "{\"update\":6,\"x";
        text.push_str(partial);
        std::fs::write(&log, &text).unwrap();
        let cut = cut_log(&log, 3).unwrap();
        assert_eq!(
            cut,
            LogCut {
                kept_lines: 3,
                dropped_lines: 2,
                partial_bytes: partial.len()
            }
        );
        let left = std::fs::read_to_string(&log).unwrap();
        assert_eq!(
            left,
            "{\"update\":1,\"x\":1}\n{\"update\":2,\"x\":1}\n{\"update\":3,\"x\":1}\n"
        );
        // Nothing to drop: the file is left as is.
        assert_eq!(cut_log(&log, 3).unwrap().dropped_lines, 0);
        assert!(!d.join("metrics.jsonl.tmp").exists());
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn a_malformed_or_repeated_line_ends_the_kept_log() {
        let d = dir("bad");
        let log = d.join("metrics.jsonl");
        std::fs::write(
            &log,
            "{\"update\":1}\n{\"update\":2}{\"update\":1}\n{\"update\":3}\n",
        )
        .unwrap();
        assert_eq!(cut_log(&log, 10).unwrap().kept_lines, 1);
        std::fs::write(&log, "{\"update\":1}\n{\"update\":2}\n{\"update\":2}\n").unwrap();
        assert_eq!(cut_log(&log, 10).unwrap().kept_lines, 2);
        assert_eq!(
            std::fs::read_to_string(&log).unwrap(),
            "{\"update\":1}\n{\"update\":2}\n"
        );
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn the_first_committed_evaluation_is_found() {
        let d = dir("evaluated");
        let log = d.join("metrics.jsonl");
        assert_eq!(first_evaluation(&log, 5).unwrap(), None, "no log");
        std::fs::write(
            &log,
            "{\"update\":1,\"eval_hv\":null}\n{\"update\":2,\"eval_hv\":3.5}\n{\"update\":3}\n",
        )
        .unwrap();
        assert_eq!(
            first_evaluation(&log, 1).unwrap(),
            None,
            "a null HV is no best"
        );
        assert_eq!(first_evaluation(&log, 3).unwrap(), Some(2));
        let _ = std::fs::remove_dir_all(&d);
    }

    #[test]
    fn stale_tmp_files_are_removed_and_nothing_else() {
        let d = dir("tmp");
        for f in [
            "checkpoint.json.tmp",
            "best.d3po.tmp",
            "model.d3po",
            "notes.txt",
        ] {
            std::fs::write(d.join(f), "x").unwrap();
        }
        assert_eq!(remove_stale_tmp(&d).unwrap(), 2);
        let mut left: Vec<String> = std::fs::read_dir(&d)
            .unwrap()
            .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
            .collect();
        left.sort();
        assert_eq!(left, ["model.d3po", "notes.txt"]);
        let _ = std::fs::remove_dir_all(&d);
    }
}
