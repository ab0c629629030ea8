//! Issue 17, part 6: what the binary says when a file or an argument is
//! wrong. Each message must name what is wrong (the path, the limit), and
//! nothing may be read whole before it is judged.

use std::path::PathBuf;
use std::process::{Command, Output};

use d3po_infer::limits::MAX_FILE_LEN;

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
