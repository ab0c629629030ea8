//! `d3po-train env list | describe | rollout`, end to end: the built binary
//! is run as a user would run it, and its stdout, stderr and exit status
//! are checked — including the error cases, which must be a non-zero exit
//! with a clear message and never a panic.

use std::path::PathBuf;
use std::process::{Command, Output};

use d3po_train::env::ids;

fn d3po(args: &[&str]) -> Output {
    Command::new(env!("CARGO_BIN_EXE_d3po-train"))
        .args(args)
        .output()
        .unwrap()
}

fn stdout(out: &Output) -> String {
    String::from_utf8(out.stdout.clone()).unwrap()
}

fn stderr(out: &Output) -> String {
    String::from_utf8(out.stderr.clone()).unwrap()
}

/// Fails with `needle` in stderr, exit code 1 (ours), not 101 (a panic).
fn assert_clean_failure(out: &Output, needle: &str) {
    let err = stderr(out);
    assert_eq!(out.status.code(), Some(1), "stderr: {err}");
    assert!(!err.contains("panicked"), "{err}");
    assert!(err.contains(needle), "expected '{needle}' in: {err}");
}

/// A file in the temp dir, unique to this process and test.
fn temp_file(name: &str, text: &str) -> PathBuf {
    let path = std::env::temp_dir().join(format!("d3po-envs-cli-{}-{name}", std::process::id()));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn list_prints_every_registered_id() {
    let out = d3po(&["env", "list"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let listed: Vec<String> = stdout(&out).lines().map(String::from).collect();
    assert_eq!(listed, ids());
    // The human table on stderr names the spaces and limits.
    let table = stderr(&out);
    assert!(
        table.contains("Discrete(4)") && table.contains("100"),
        "{table}"
    );
}

#[test]
fn describe_prints_the_spec_as_json() {
    let out = d3po(&["env", "describe", "deep-sea-treasure-v0"]);
    assert!(out.status.success(), "{}", stderr(&out));
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["id"], "deep-sea-treasure-v0");
    assert_eq!(v["observation"]["dim"], 2);
    assert_eq!(v["observation"]["low"], serde_json::json!([0.0, 0.0]));
    assert_eq!(v["observation"]["high"], serde_json::json!([11.0, 11.0]));
    assert_eq!(
        v["action"],
        serde_json::json!({ "type": "discrete", "n": 4 })
    );
    assert_eq!(
        v["objectives"],
        serde_json::json!(["treasure", "time_penalty"])
    );
    assert_eq!(v["ref_point"], serde_json::json!([0.0, -25.0]));
    assert_eq!(v["gamma"], 0.99);
    assert_eq!(v["max_episode_steps"], 100);

    // Options reach the env; the continuous env reports its bounds.
    let out = d3po(&["env", "describe", "fruit-tree-v0", "--option", "depth=5"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["observation"]["high"], serde_json::json!([31.0, 31.0]));
    assert_eq!(v["max_episode_steps"], serde_json::Value::Null);
    let out = d3po(&["env", "describe", "building-9d"]);
    let v: serde_json::Value = serde_json::from_str(&stdout(&out)).unwrap();
    assert_eq!(v["action"]["type"], "box");
    assert_eq!(v["action"]["dim"], 23);
    assert_eq!(v["objectives"].as_array().map(Vec::len), Some(9));
}

#[test]
fn rollout_from_an_actions_file_prints_the_known_rewards() {
    // Right, down, down: 8.2 on the third step; then a new episode, down: 0.7.
    let actions = temp_file("dst.txt", "# to 8.2\n3\n1\n\n1\n1\n");
    let out = d3po(&[
        "env",
        "rollout",
        "deep-sea-treasure-v0",
        "--seed",
        "0",
        "--actions",
        actions.to_str().unwrap(),
        "--steps",
        "4",
    ]);
    assert!(out.status.success(), "{}", stderr(&out));
    let text = stdout(&out);
    let rows: Vec<Vec<&str>> = text.lines().map(|l| l.split(',').collect()).collect();
    assert_eq!(
        rows[0],
        [
            "step",
            "episode",
            "action",
            "r_treasure",
            "r_time_penalty",
            "obs_0",
            "obs_1",
            "terminated",
            "truncated",
            "reset"
        ]
    );
    assert_eq!(rows.len(), 5);
    let parse = |s: &str| s.parse::<f64>().unwrap();
    let rewards: Vec<(f64, f64)> = rows[1..]
        .iter()
        .map(|r| (parse(r[3]), parse(r[4])))
        .collect();
    let (t82, t07) = (8.2f32 as f64, 0.7f32 as f64);
    assert_eq!(
        rewards,
        [(0.0, -1.0), (0.0, -1.0), (t82, -1.0), (t07, -1.0)]
    );
    assert_eq!(rows[3][5..], ["2", "1", "true", "false", "true"]);
    assert_eq!(rows[4][..3], ["3", "1", "1"], "second episode");
    std::fs::remove_file(actions).ok();
}

#[test]
fn rollout_random_is_reproducible_and_honours_options() {
    let args = [
        "env",
        "rollout",
        "mo-mountaincar-v0",
        "--seed",
        "7",
        "--random",
        "--steps",
        "30",
        "--option",
        "max_episode_steps=10",
    ];
    let a = d3po(&args);
    assert!(a.status.success(), "{}", stderr(&a));
    assert_eq!(stdout(&a), stdout(&d3po(&args)), "same seed, same CSV");
    // Three truncated episodes of 10 steps.
    let truncations = stdout(&a)
        .lines()
        .skip(1)
        .filter(|l| l.ends_with(",false,true,true"))
        .count();
    assert_eq!(truncations, 3);
}

#[test]
fn rollout_and_describe_errors_are_clear() {
    // An id no env has is unknown whatever state Python is in (no venv yet,
    // no packages, a full venv): the native registry knows it is not native,
    // and the bridge adds why it has no such env either.
    let out = d3po(&["env", "describe", "nope-v0"]);
    assert_clean_failure(&out, "unknown environment id 'nope-v0'");
    assert!(stderr(&out).contains("deep-sea-treasure-v0, "));
    assert!(stderr(&out).contains("and no Python env either: "));
    let no_python = Command::new(env!("CARGO_BIN_EXE_d3po-train"))
        .args(["env", "describe", "nope-v0"])
        .env("D3PO_PYTHON", "/nonexistent/python")
        .output()
        .unwrap();
    assert_clean_failure(
        &no_python,
        "unknown environment id 'nope-v0': no native env has it (native ids: deep-sea-treasure-v0, ",
    );
    assert!(
        stderr(&no_python).contains(
            "and no Python env either: D3PO_PYTHON=/nonexistent/python is not an executable file"
        ),
        "{}",
        stderr(&no_python)
    );

    let out = d3po(&["env", "describe", "fruit-tree-v0", "--option", "colour=red"]);
    assert_clean_failure(&out, "unknown option 'colour'");
    let out = d3po(&["env", "describe", "fruit-tree-v0", "--option", "depth"]);
    assert_clean_failure(&out, "'depth' is not key=value");
    let out = d3po(&["env", "describe", "fruit-tree-v0", "--option", "depth=9"]);
    assert_clean_failure(&out, "depth=9");

    let rollout = |file: &str, steps: &str| {
        d3po(&[
            "env",
            "rollout",
            "deep-sea-treasure-v0",
            "--seed",
            "0",
            "--actions",
            file,
            "--steps",
            steps,
        ])
    };
    let missing = std::env::temp_dir().join("d3po-envs-cli-does-not-exist.txt");
    assert_clean_failure(
        &rollout(missing.to_str().unwrap(), "1"),
        "cannot read actions file",
    );
    let words = temp_file("words.txt", "3\nleft\n");
    assert_clean_failure(
        &rollout(words.to_str().unwrap(), "2"),
        "line 2: 'left' is not a discrete action index",
    );
    let out_of_range = temp_file("range.txt", "3\n7\n");
    assert_clean_failure(
        &rollout(out_of_range.to_str().unwrap(), "2"),
        "actions line 2: deep-sea-treasure-v0: bad action: action 7 is out of range",
    );
    let short = temp_file("short.txt", "3\n");
    assert_clean_failure(&rollout(short.to_str().unwrap(), "5"), "has 1 actions");
    for f in [words, out_of_range, short] {
        std::fs::remove_file(f).ok();
    }

    // A continuous env: a line of the wrong length is refused, NaN too.
    let building = |text: &str, name: &str| {
        let file = temp_file(name, text);
        let out = d3po(&[
            "env",
            "rollout",
            "building-9d",
            "--seed",
            "0",
            "--actions",
            file.to_str().unwrap(),
            "--steps",
            "1",
        ]);
        std::fs::remove_file(file).ok();
        out
    };
    assert_clean_failure(
        &building("0.5,0.5\n", "b-short.txt"),
        "length 2, expected 23",
    );
    let nan = format!("NaN{}\n", ",0".repeat(22));
    assert_clean_failure(&building(&nan, "b-nan.txt"), "NaN");

    // Neither or both action sources: clap's usage error (exit 2).
    let out = d3po(&[
        "env",
        "rollout",
        "fruit-tree-v0",
        "--seed",
        "0",
        "--steps",
        "1",
    ]);
    assert_eq!(out.status.code(), Some(2));
}

/// Sizes are bounded before anything is allocated (issue 17: 10⁸ envs
/// aborted on allocation failure).
#[test]
fn bench_sizes_are_bounded() {
    let huge = d3po(&["env", "bench", "building-9d", "--envs", "100000000"]);
    assert_clean_failure(&huge, "--envs 100000000 is outside 1..=4096");
    assert_clean_failure(
        &d3po(&["env", "bench", "building-9d", "--envs", "0"]),
        "--envs 0",
    );
    assert_clean_failure(
        &d3po(&["env", "bench", "deep-sea-treasure-v0", "--steps", "0"]),
        "--steps 0",
    );
}

#[test]
fn eval_sizes_are_bounded() {
    let model = concat!(
        env!("CARGO_MANIFEST_DIR"),
        "/../d3po-infer/tests/data/example.d3po"
    );
    assert_clean_failure(
        &d3po(&["eval", "--model", model, "--prefs", "100000"]),
        "--prefs 100000 is outside 1..=10000",
    );
    assert_clean_failure(
        &d3po(&["eval", "--model", model, "--episodes", "0"]),
        "--episodes 0",
    );
}
