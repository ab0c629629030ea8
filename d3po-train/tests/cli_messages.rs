//! Issue 17, part 6: what the binary says when a file or an argument is
//! wrong. Each message must name what is wrong (the path, the limit), and
//! nothing may be read whole before it is judged.

use std::path::PathBuf;
use std::process::{Command, Output};

use d3po_infer::limits::{MAX_FILE_LEN, MAX_PREF_DIM};

const BIN: &str = env!("CARGO_BIN_EXE_d3po-train");

fn scratch(name: &str) -> PathBuf {
    let dir = PathBuf::from(env!("CARGO_TARGET_TMPDIR")).join("cli_messages");
    std::fs::create_dir_all(&dir).unwrap();
    let path = dir.join(name);
    let _ = std::fs::remove_dir_all(&path);
    let _ = std::fs::remove_file(&path);
    path
}

fn run(args: &[&str]) -> Output {
    Command::new(BIN).args(args).output().unwrap()
}

/// Exit status 1 (an error, not a panic) and every needle in the message.
fn fails_with(args: &[&str], needles: &[&str]) -> String {
    let out = run(args);
    let stderr = String::from_utf8_lossy(&out.stderr).into_owned();
    assert_eq!(out.status.code(), Some(1), "{args:?}: {stderr}");
    for needle in needles {
        assert!(
            stderr.contains(needle),
            "{args:?}: expected '{needle}' in: {stderr}"
        );
    }
    stderr
}

/// Issue 17: a 1 GiB file cost 1 GiB and `/dev/zero` ran out of memory.
/// A sparse file one byte over the format's limit is refused by its size;
/// `/dev/zero` (no size) after one byte past the limit. Either way the
/// error names the path and the limit, which it could not if the loader had
/// read the file first (it would fail on the magic, or never return).
#[test]
fn model_files_over_the_format_limit_are_refused_unread() {
    let limit = MAX_FILE_LEN.to_string();
    let over = scratch("over.d3po");
    std::fs::File::create(&over)
        .unwrap()
        .set_len(MAX_FILE_LEN as u64 + 1)
        .unwrap();
    let p = over.to_str().unwrap();
    let size = (MAX_FILE_LEN + 1).to_string();
    fails_with(&["eval", "--model", p], &[p, &size, &limit]);
    fails_with(&["demo", "--model", p, "--port", "0"], &[p, &size, &limit]);
    fails_with(&["eval", "--model", "/dev/zero"], &["/dev/zero", &limit]);
    // At the limit the file is read, and judged by its contents.
    std::fs::File::create(&over)
        .unwrap()
        .set_len(MAX_FILE_LEN as u64)
        .unwrap();
    let at = fails_with(&["eval", "--model", p], &["not a usable d3po model"]);
    assert!(!at.contains("larger than"), "{at}");
    std::fs::remove_file(over).unwrap();
}

/// A tiny training run into `out` (it fails before training starts).
fn train(out: &str) -> Vec<&str> {
    let run = [
        "train",
        "--env",
        "deep-sea-treasure-v0",
        "--steps",
        "64",
        "--quiet",
    ];
    run.into_iter().chain(["--out", out]).collect()
}

/// Issue 17: `--out` in an unwritable directory said only `Permission
/// denied (os error 13)`. A run directory whose `config.json` is a
/// directory fails the same way for any user (root included); a parent that
/// is a file makes creating the directory fail.
#[test]
fn an_unusable_run_directory_is_named() {
    let dir = scratch("blocked-run");
    std::fs::create_dir_all(dir.join("config.json")).unwrap();
    let d = dir.to_str().unwrap();
    fails_with(&train(d), &["cannot write to run directory", d]);

    let file = scratch("a-file");
    std::fs::write(&file, "").unwrap();
    let nested = file.join("run");
    let n = nested.to_str().unwrap();
    fails_with(&train(n), &["cannot create run directory", n]);

    // A read-only directory, when this user is bound by permissions (not root).
    use std::os::unix::fs::PermissionsExt as _;
    let ro = scratch("read-only-run");
    std::fs::create_dir_all(&ro).unwrap();
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o555)).unwrap();
    if std::fs::write(ro.join("probe"), "").is_err() {
        let r = ro.to_str().unwrap();
        fails_with(
            &train(r),
            &["cannot write to run directory", r, "ermission denied"],
        );
    }
    std::fs::set_permissions(&ro, std::fs::Permissions::from_mode(0o755)).unwrap();
}

/// Issue 17: `pref set` with 17 values said "the model expects 16", though
/// no model is involved: the limit is the channel's.
#[test]
fn pref_set_names_the_channels_limit() {
    let weights = vec!["1"; MAX_PREF_DIM + 1].join(",");
    let err = fails_with(
        &[
            "pref",
            "set",
            "--service",
            "d3po-test/cli-messages/pref",
            &weights,
        ],
        &["17 entries", "16 objectives", "MAX_PREF_DIM"],
    );
    assert!(!err.contains("model expects"), "{err}");
}

/// Issue 17: a UTF-8 byte-order mark gave `'\u{feff}1' is not a number`.
#[test]
fn a_front_csv_with_a_byte_order_mark_is_read() {
    let path = scratch("bom.csv");
    std::fs::write(&path, "\u{feff}1,2\n2,1\n").unwrap();
    let out = run(&["metrics", "--front", path.to_str().unwrap(), "--ref", "0,0"]);
    let stderr = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{stderr}");
    let v: serde_json::Value = serde_json::from_slice(&out.stdout).unwrap();
    // Two points (1,2) and (2,1) against (0,0): 2 + 2 − 1 overlap = 3.
    assert_eq!(v["hv"]["value"].as_f64(), Some(3.0), "{v}");
}
