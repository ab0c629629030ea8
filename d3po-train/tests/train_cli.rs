//! `d3po-train train` and `eval` end to end through the binary.

use std::path::PathBuf;
use std::process::Command;

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_d3po-train"))
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("d3po-train-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

#[test]
fn train_writes_a_run_directory_that_eval_reads() {
    let out = tmp_dir("run");
    let status = bin()
        .args([
            "train",
            "--env",
            "deep-sea-treasure-v0",
            "--steps",
            "1024",
            "--seed",
            "3",
            "--quiet",
        ])
        .args(["--set", "eval_prefs=4", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        status.status.success(),
        "{}",
        String::from_utf8_lossy(&status.stderr)
    );
    for f in [
        "config.json",
        "metrics.jsonl",
        "model.d3po",
        "best.d3po",
        "eval.json",
        "front.csv",
        "front.svg",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
    let config: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("config.json")).unwrap()).unwrap();
    assert_eq!(config["config"]["eval_prefs"], 4);
    assert_eq!(config["seed"], 3);
    let lines = std::fs::read_to_string(out.join("metrics.jsonl")).unwrap();
    assert_eq!(lines.lines().count(), 2, "1024 steps = 2 updates of 512");
    let eval = bin()
        .args(["eval", "--model"])
        .arg(out.join("model.d3po"))
        .args(["--prefs", "5", "--episodes", "1"])
        .output()
        .unwrap();
    assert!(
        eval.status.success(),
        "{}",
        String::from_utf8_lossy(&eval.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    assert_eq!(summary["env"], "deep-sea-treasure-v0");
    assert_eq!(summary["preferences"], 5);
    assert!(summary["hv"].as_f64().unwrap() >= 0.0);
    // The wrong env for the model's dimensions is refused.
    let wrong = bin()
        .args(["eval", "--env", "building-9d", "--model"])
        .arg(out.join("model.d3po"))
        .output()
        .unwrap();
    assert_eq!(wrong.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&wrong.stderr).contains("29"));
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn bad_hyper_parameters_are_named() {
    for (set, needle) in [
        ("clip=0", "clip"),
        ("lr=-1", "lr"),
        ("no_such_key=1", "no_such_key"),
        ("minibatches=100000", "minibatches"),
        ("scalarization=xyz", "scalarization"),
    ] {
        let out = bin()
            .args([
                "train",
                "--env",
                "deep-sea-treasure-v0",
                "--steps",
                "10",
                "--quiet",
                "--set",
                set,
                "--out",
            ])
            .arg(tmp_dir("bad"))
            .output()
            .unwrap();
        assert_eq!(out.status.code(), Some(1), "--set {set}");
        let err = String::from_utf8_lossy(&out.stderr);
        assert!(err.contains(needle), "--set {set}: {err}");
        assert!(!err.contains("panicked"), "{err}");
    }
    let unknown_env = bin()
        .args([
            "train", "--env", "nope-v0", "--steps", "10", "--quiet", "--out",
        ])
        .arg(tmp_dir("env"))
        .output()
        .unwrap();
    assert_eq!(unknown_env.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&unknown_env.stderr).contains("deep-sea-treasure-v0"));
}
