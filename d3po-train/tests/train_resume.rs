//! Kill loop (issue 17, part 1): a real `train` run is killed with SIGKILL at
//! 24 seeded-random moments and resumed each time; after every kill the run
//! directory must be consistent:
//!
//! * `metrics.jsonl`: every line complete JSON, update numbers strictly
//!   increasing — across all resumes (no duplicated, no glued lines);
//! * `checkpoint.json`: parses and passes `export --checkpoint`'s checks;
//! * the best: the checkpoint's best value is the maximum `eval_hv` of the
//!   log up to its update, taken at the first update reaching it, and
//!   `best.d3po` is that model — or, between a best.d3po write and the
//!   checkpoint that commits it, a model of a strictly better evaluation
//!   after the checkpoint; the committed log is never rewritten, and the
//!   committed best only changes to a strictly greater value;
//! * a stale `*.tmp` planted before a resume is gone once it is training.
//!
//! At the end the run is resumed to completion and `best.d3po` is evaluated
//! by `eval` under the run's protocol: its HV is the maximum of the log.
//!
//! Tiny settings (2 envs × 32 steps, 8-wide networks, an evaluation and a
//! checkpoint every update, 2 preferences) keep it to a few seconds.
//!
//! And the fault the loop found (issue 27): a run resumed between tied
//! evaluations keeps the first of them as its best, as an uninterrupted run.

use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde_json::Value;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, Stdio};
use std::time::{Duration, Instant};

const KILLS: usize = 24;
const ENV: &str = "deep-sea-treasure-v0";
const SEED: u64 = 9;
const PREFS: usize = 2;
const SETTINGS: [&str; 7] = [
    "eval_every=64",
    "eval_prefs=2",
    "num_envs=2",
    "rollout_steps=32",
    "minibatches=2",
    "epochs=1",
    "hidden=[8]",
];

/// The binary under test; `D3PO_TRAIN_BIN` swaps in another build (how the
/// loop was shown to fail on the code before issue 17).
fn bin() -> Command {
    Command::new(
        std::env::var_os("D3PO_TRAIN_BIN")
            .unwrap_or_else(|| env!("CARGO_BIN_EXE_d3po-train").into()),
    )
}

/// Starts `train` (fresh, or `--resume`) for `steps` in total, stderr to `log`.
fn start(out: &Path, resume: bool, steps: u64, log: &Path) -> Child {
    let mut cmd = bin();
    cmd.args(["train", "--env", ENV, "--steps", &steps.to_string()]);
    if resume {
        cmd.arg("--resume").arg(out);
    } else {
        cmd.args(["--seed", &SEED.to_string(), "--out"]).arg(out);
        for s in SETTINGS {
            cmd.args(["--set", s]);
        }
    }
    let stderr = std::fs::File::create(log).unwrap();
    cmd.stdout(Stdio::null())
        .stderr(stderr)
        .spawn()
        .expect("starting d3po-train")
}

fn lines_of(out: &Path) -> usize {
    std::fs::read(out.join("metrics.jsonl"))
        .map_or(0, |t| t.iter().filter(|&&b| b == b'\n').count())
}

/// Waits for a random moment: either a random time, or until the log has
/// grown by a random number of lines and then a random time more (so that
/// kills land in training, evaluations and writes, not only in start-up).
fn wait_for_a_moment(s: &mut ChaCha8Rng, child: &mut Child, out: &Path) {
    let deadline = Instant::now() + Duration::from_secs(60);
    if s.random_range(0..2u64) == 0 {
        std::thread::sleep(Duration::from_millis(s.random_range(0..400u64)));
        return;
    }
    let target = lines_of(out) + 1 + s.random_range(0..3u64) as usize;
    while lines_of(out) < target && Instant::now() < deadline {
        if child.try_wait().unwrap().is_some() {
            return;
        }
        std::thread::sleep(Duration::from_millis(2));
    }
    std::thread::sleep(Duration::from_millis(s.random_range(0..30u64)));
}

/// One log line's update number and evaluation HV.
struct Line {
    update: u64,
    eval_hv: Option<f64>,
    /// Byte offset of the line's end in the file.
    end: usize,
}

/// The log, checked: complete JSON lines, strictly increasing updates.
fn read_log(out: &Path, when: &str) -> (Vec<u8>, Vec<Line>) {
    let text = std::fs::read(out.join("metrics.jsonl")).unwrap_or_default();
    assert!(
        text.is_empty() || text.ends_with(b"\n"),
        "{when}: metrics.jsonl ends in a partial line"
    );
    let (mut lines, mut end) = (Vec::new(), 0);
    for (i, raw) in text.split_inclusive(|&b| b == b'\n').enumerate() {
        end += raw.len();
        let v: Value = serde_json::from_slice(raw).unwrap_or_else(|e| {
            panic!(
                "{when}: metrics.jsonl line {} is not JSON ({e}): {}",
                i + 1,
                String::from_utf8_lossy(raw)
            )
        });
        let update = v["update"].as_u64().expect("update number");
        if let Some(prev) = lines.last().map(|l: &Line| l.update) {
            assert!(
                update > prev,
                "{when}: metrics.jsonl line {} has update {update} after {prev} (duplicate or out of order)",
                i + 1
            );
        }
        lines.push(Line {
            update,
            eval_hv: v["eval_hv"].as_f64(),
            end,
        });
    }
    (text, lines)
}

/// What the previous check saw as committed.
#[derive(Default)]
struct Committed {
    log_prefix: Vec<u8>,
    best: Option<(f64, Vec<u8>)>,
}

fn model_bytes(best: &Value) -> Vec<u8> {
    best["model"]
        .as_array()
        .expect("best.model")
        .iter()
        .map(|b| b.as_u64().expect("a byte") as u8)
        .collect()
}

/// Every invariant of the module doc on the directory as the kill left it.
fn check(out: &Path, when: &str, prev: &mut Committed) {
    let (text, lines) = read_log(out, when);
    let ckpt_path = out.join("checkpoint.json");
    let ckpt: Value = serde_json::from_slice(&std::fs::read(&ckpt_path).unwrap())
        .unwrap_or_else(|e| panic!("{when}: checkpoint.json is not JSON: {e}"));
    let exported = out.join("check.d3po.out");
    let export = bin()
        .args(["export", "--checkpoint"])
        .arg(&ckpt_path)
        .arg("--out")
        .arg(&exported)
        .output()
        .unwrap();
    assert!(
        export.status.success(),
        "{when}: checkpoint.json does not load: {}",
        String::from_utf8_lossy(&export.stderr)
    );
    let _ = std::fs::remove_file(&exported);

    let updates = ckpt["updates"].as_u64().expect("checkpoint updates");
    let committed: Vec<&Line> = lines.iter().filter(|l| l.update <= updates).collect();
    let prefix_len = committed.last().map_or(0, |l| l.end);
    let log_best = committed
        .iter()
        .filter_map(|l| l.eval_hv.map(|hv| (hv, l.update)))
        .fold(None, |acc: Option<(f64, u64)>, (hv, u)| match acc {
            Some((b, _)) if hv <= b => acc,
            _ => Some((hv, u)),
        });
    let best = &ckpt["best"];
    let ckpt_best = match log_best {
        None => {
            assert!(
                best.is_null(),
                "{when}: a best without an evaluation in the log: {best}"
            );
            None
        }
        Some((hv, u)) => {
            assert!(
                best.is_object(),
                "{when}: the log has evaluations, the checkpoint no best"
            );
            assert_eq!(
                best["value"].as_f64(),
                Some(hv),
                "{when}: best value ≠ max eval_hv of the log"
            );
            assert_eq!(
                best["update"].as_u64(),
                Some(u),
                "{when}: best not at the first update reaching it"
            );
            Some((hv, model_bytes(best)))
        }
    };
    // best.d3po: the committed best, or a strictly better one not yet committed.
    let on_disk = std::fs::read(out.join("best.d3po")).ok();
    let tail_best = lines
        .iter()
        .filter(|l| l.update > updates)
        .filter_map(|l| l.eval_hv)
        .fold(f64::NEG_INFINITY, f64::max);
    let committed_value = ckpt_best.as_ref().map_or(f64::NEG_INFINITY, |b| b.0);
    if on_disk.as_deref() != ckpt_best.as_ref().map(|b| b.1.as_slice()) {
        assert!(
            tail_best > committed_value && on_disk.is_some(),
            "{when}: best.d3po is not the checkpoint's best model, and no better evaluation follows it"
        );
    }
    // The committed past never changes; the committed best only improves.
    assert!(
        text.starts_with(&prev.log_prefix),
        "{when}: the committed part of metrics.jsonl was rewritten"
    );
    if let (Some(p), Some(c)) = (&prev.best, &ckpt_best) {
        assert!(c.0 >= p.0, "{when}: best went down from {} to {}", p.0, c.0);
        assert!(
            c.1 == p.1 || c.0 > p.0,
            "{when}: best.d3po replaced without a better value"
        );
    }
    assert!(
        prev.best.is_none() || ckpt_best.is_some(),
        "{when}: the best was lost"
    );
    *prev = Committed {
        log_prefix: text[..prefix_len].to_vec(),
        best: ckpt_best,
    };
}

fn tmp_files(out: &Path) -> Vec<String> {
    std::fs::read_dir(out)
        .unwrap()
        .map(|e| e.unwrap().file_name().to_string_lossy().into_owned())
        .filter(|n| n.ends_with(".tmp"))
        .collect()
}

fn wait_bounded(child: &mut Child, what: &str) -> std::process::ExitStatus {
    let deadline = Instant::now() + Duration::from_secs(300);
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return status;
        }
        if Instant::now() > deadline {
            let _ = child.kill();
            panic!("{what} did not finish");
        }
        std::thread::sleep(Duration::from_millis(10));
    }
}

#[test]
fn sigkill_at_random_moments_never_damages_the_run_directory() {
    let out: PathBuf = std::env::temp_dir().join(format!("d3po-kill-loop-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    let stderr_log =
        std::env::temp_dir().join(format!("d3po-kill-loop-{}.stderr", std::process::id()));
    let mut s = ChaCha8Rng::seed_from_u64(2026);
    let mut prev = Committed::default();
    let mut killed_after_start = 0;
    for kill in 0..KILLS {
        let resume = out.join("checkpoint.json").exists();
        let marker = out.join("stale-marker.tmp");
        if resume {
            std::fs::write(&marker, "left by a kill").unwrap();
        }
        let mut child = start(&out, resume, 1 << 40, &stderr_log);
        wait_for_a_moment(&mut s, &mut child, &out);
        child.kill().unwrap(); // SIGKILL
        let status = child.wait().unwrap();
        assert!(
            status.code().is_none(),
            "kill {kill}: the run ended by itself ({status}): {}",
            std::fs::read_to_string(&stderr_log).unwrap_or_default()
        );
        if !out.join("checkpoint.json").exists() {
            continue; // killed before its first write: nothing to check yet
        }
        let when = format!("after kill {kill}");
        check(&out, &when, &mut prev);
        let stderr = std::fs::read_to_string(&stderr_log).unwrap();
        if resume && stderr.contains(&format!("training {ENV} for")) {
            killed_after_start += 1;
            assert!(
                !marker.exists(),
                "{when}: the resumed run left a stale .tmp file"
            );
        }
    }
    assert!(
        killed_after_start >= KILLS / 2,
        "only {killed_after_start} kills after start-up"
    );

    // Resume to the end: no .tmp left, and best.d3po really has the best HV.
    let ckpt: Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    let steps = ckpt["steps"].as_u64().unwrap() + 4 * 64;
    let mut last = start(&out, true, steps, &stderr_log);
    let status = wait_bounded(&mut last, "the final resume");
    assert!(
        status.success(),
        "{}",
        std::fs::read_to_string(&stderr_log).unwrap()
    );
    check(&out, "at the end", &mut prev);
    assert_eq!(
        tmp_files(&out),
        Vec::<String>::new(),
        "a .tmp file left at the end"
    );
    let (_, lines) = read_log(&out, "at the end");
    assert_eq!(
        lines.last().map(|l| l.update),
        ckpt["updates"].as_u64().map(|u| u + 4)
    );
    let max_hv = lines
        .iter()
        .filter_map(|l| l.eval_hv)
        .fold(f64::NEG_INFINITY, f64::max);
    let eval = bin()
        .args(["eval", "--model"])
        .arg(out.join("best.d3po"))
        .args(["--prefs", &PREFS.to_string(), "--episodes", "1"])
        .args(["--seed", &(SEED + 1_000_003).to_string()])
        .output()
        .unwrap();
    assert!(
        eval.status.success(),
        "{}",
        String::from_utf8_lossy(&eval.stderr)
    );
    let summary: Value = serde_json::from_slice(&eval.stdout).unwrap();
    let hv = summary["hv"].as_f64().unwrap();
    assert!(
        (hv - max_hv).abs() <= 1e-9 * max_hv.abs().max(1.0),
        "best.d3po evaluates to HV {hv}, the best in the log is {max_hv}"
    );
    let _ = std::fs::remove_dir_all(&out);
    let _ = std::fs::remove_file(&stderr_log);
}

/// Issue 27: the kill loop's "best not at the first update reaching it".
/// With lr 1e-30 the policy never changes, so every evaluation of this
/// deterministic env ties; an uninterrupted run keeps update 1 as the best.
/// A run stopped after update 1 and resumed must keep it too: the HV read
/// back from `checkpoint.json` is the one written, so the tie is no better.
#[test]
fn a_resumed_run_keeps_the_first_of_tied_evaluations_as_best() {
    let dir = |name: &str| {
        let d = std::env::temp_dir().join(format!("d3po-tie-{name}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&d);
        d
    };
    let train = |out: &Path, steps: u64, resume: bool| {
        let mut cmd = bin();
        cmd.args([
            "train",
            "--env",
            "mo-mountaincar-v0",
            "--steps",
            &steps.to_string(),
            "--quiet",
        ]);
        if resume {
            cmd.arg("--resume").arg(out);
        } else {
            cmd.args(["--seed", "23", "--out"]).arg(out);
            for s in [
                "num_envs=2",
                "rollout_steps=32",
                "minibatches=2",
                "epochs=1",
            ]
            .into_iter()
            .chain([
                "eval_every=64",
                "eval_prefs=4",
                "hidden=[8]",
                "lr=1e-30",
                "norm_obs=false",
            ]) {
                cmd.args(["--set", s]);
            }
        }
        let run = cmd.output().unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
    };
    let best = |out: &Path| {
        let ckpt: Value =
            serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
        let b = &ckpt["best"];
        (b["update"].as_u64().unwrap(), b["value"].as_f64().unwrap())
    };
    let (whole, split) = (dir("whole"), dir("split"));
    train(&whole, 192, false);
    train(&split, 64, false);
    train(&split, 192, true);
    let (w, s) = (best(&whole), best(&split));
    assert_eq!(w.0, 1, "the uninterrupted run's best: {w:?}");
    assert_eq!(
        s, w,
        "resumed run's best (update, HV) vs the uninterrupted run's"
    );
    assert_eq!(
        std::fs::read(split.join("best.d3po")).unwrap(),
        std::fs::read(whole.join("best.d3po")).unwrap()
    );
    for d in [whole, split] {
        let _ = std::fs::remove_dir_all(d);
    }
}

/// Issue 27: `"best": null` put into a run's checkpoint after its
/// evaluations was accepted; the resume deleted best.d3po (saying
/// "best.d3po restored") and the next evaluation, however bad, became the
/// best. The log's committed evaluations give it away (with `eval_every`
/// 512 and with 0, where only the last update is evaluated): refused, and
/// nothing in the directory changes.
#[test]
fn a_checkpoint_that_lost_its_best_is_refused() {
    for every in ["512", "0"] {
        let out =
            std::env::temp_dir().join(format!("d3po-lost-best-{every}-{}", std::process::id()));
        let _ = std::fs::remove_dir_all(&out);
        let run = bin()
            .args(["train", "--env", ENV, "--steps", "1024", "--quiet", "--out"])
            .arg(&out)
            .args([
                "--set",
                &format!("eval_every={every}"),
                "--set",
                "eval_prefs=2",
            ])
            .output()
            .unwrap();
        assert!(
            run.status.success(),
            "{}",
            String::from_utf8_lossy(&run.stderr)
        );
        let path = out.join("checkpoint.json");
        let mut ckpt: Value = serde_json::from_slice(&std::fs::read(&path).unwrap()).unwrap();
        assert!(ckpt["best"].is_object());
        ckpt["best"] = Value::Null;
        std::fs::write(&path, serde_json::to_vec(&ckpt).unwrap()).unwrap();
        let before: Vec<_> = [
            "best.d3po",
            "metrics.jsonl",
            "config.json",
            "checkpoint.json",
        ]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
        let resumed = bin()
            .args(["train", "--env", ENV, "--steps", "2048", "--resume"])
            .arg(&out)
            .output()
            .unwrap();
        let err = String::from_utf8_lossy(&resumed.stderr);
        assert_eq!(resumed.status.code(), Some(1), "eval_every={every}: {err}");
        assert!(
            err.contains("no best evaluation") && err.contains("update 2"),
            "{err}"
        );
        let after: Vec<_> = [
            "best.d3po",
            "metrics.jsonl",
            "config.json",
            "checkpoint.json",
        ]
        .iter()
        .map(|f| std::fs::read(out.join(f)).unwrap())
        .collect();
        assert!(
            before == after,
            "eval_every={every}: the run directory changed"
        );
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// A checkpoint that has committed no evaluation yet, and a best.d3po left
/// by an evaluation it did not commit: the resume removes the file and says
/// "removed" (it said "best.d3po restored").
#[test]
fn resume_says_when_it_removes_an_uncommitted_best() {
    use d3po_train::algo::trainer::{RunSpec, Trainer};
    use d3po_train::algo::{Config, Preset};
    let out = std::env::temp_dir().join(format!("d3po-uncommitted-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    std::fs::create_dir_all(&out).unwrap();
    let cfg = Config {
        eval_prefs: PREFS,
        ..Config::for_env(Preset::Paper, ENV)
    };
    let run = RunSpec {
        env_id: ENV.into(),
        env_options: Default::default(),
        total_steps: 1024,
        seed: SEED,
    };
    let mut t = Trainer::new(cfg, run).unwrap();
    let line = t.iterate().unwrap();
    let ckpt = serde_json::to_vec(&t.checkpoint(&[])).unwrap();
    std::fs::write(out.join("checkpoint.json"), ckpt).unwrap();
    let mut log = serde_json::to_vec(&line).unwrap();
    log.push(b'\n');
    std::fs::write(out.join("metrics.jsonl"), log).unwrap();
    std::fs::write(out.join("best.d3po"), t.export().unwrap()).unwrap();
    let resumed = bin()
        .args(["train", "--env", ENV, "--steps", "1024", "--resume"])
        .arg(&out)
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&resumed.stderr);
    assert!(resumed.status.success(), "{err}");
    assert!(
        err.contains("best.d3po of an uncommitted evaluation removed") && !err.contains("restored"),
        "{err}"
    );
    // The final evaluation of update 2 is the run's first committed one.
    let ckpt: Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(ckpt["best"]["update"], 2);
    let _ = std::fs::remove_dir_all(&out);
}
