//! `d3po-train` through the Python bridge, end to end: a training smoke test,
//! a worker killed mid-training (reported, checkpoint saved, non-zero exit,
//! nothing left running, resumable), and the set-up errors. The Python env
//! comes from [`common::python_env`].

mod common;

use std::path::{Path, PathBuf};
use std::process::{Command, Stdio};
use std::time::{Duration, Instant};

fn bin() -> Command {
    Command::new(env!("CARGO_BIN_EXE_d3po-train"))
}

fn tmp_dir(name: &str) -> PathBuf {
    let d = std::env::temp_dir().join(format!("d3po-gym-cli-{name}-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&d);
    d
}

/// Children of `parent` whose command line names the bridge worker.
fn worker_children(parent: u32) -> Vec<u32> {
    let mut out = Vec::new();
    for entry in std::fs::read_dir("/proc").into_iter().flatten().flatten() {
        let Ok(pid) = entry.file_name().to_string_lossy().parse::<u32>() else {
            continue;
        };
        let Ok(stat) = std::fs::read_to_string(format!("/proc/{pid}/stat")) else {
            continue;
        };
        let ppid = stat
            .rsplit_once(") ")
            .and_then(|(_, rest)| rest.split(' ').nth(1))
            .and_then(|p| p.parse::<u32>().ok());
        let cmd = std::fs::read(format!("/proc/{pid}/cmdline")).unwrap_or_default();
        if ppid == Some(parent) && String::from_utf8_lossy(&cmd).contains("d3po bridge worker") {
            out.push(pid);
        }
    }
    out
}

#[test]
fn training_through_the_bridge_writes_a_model_that_evaluates() {
    common::python_env();
    let out = tmp_dir("smoke");
    let run = bin()
        .args([
            "train",
            "--env",
            "gym:deep-sea-treasure-v0",
            "--steps",
            "2048",
        ])
        .args(["--seed", "1", "--quiet", "--set", "eval_prefs=4", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    let log = std::fs::read_to_string(out.join("metrics.jsonl")).unwrap();
    assert_eq!(log.lines().count(), 4, "2048 steps = 4 updates of 512");
    let eval = bin()
        .args(["eval", "--model"])
        .arg(out.join("model.d3po"))
        .args([
            "--env",
            "gym:deep-sea-treasure-v0",
            "--prefs",
            "3",
            "--episodes",
            "1",
        ])
        .output()
        .unwrap();
    assert!(
        eval.status.success(),
        "{}",
        String::from_utf8_lossy(&eval.stderr)
    );
    let summary: serde_json::Value = serde_json::from_slice(&eval.stdout).unwrap();
    assert_eq!(summary["preferences"], 3);
    // Every DST return dominates the reference point (0, -25) or lies on its
    // boundary, so the HV is a finite non-negative number.
    let hv = summary["hv"].as_f64().unwrap();
    assert!(hv.is_finite() && hv >= 0.0, "{summary}");
}

#[test]
fn a_worker_killed_mid_training_stops_the_run_with_a_checkpoint() {
    common::python_env();
    let out = tmp_dir("crash");
    let mut child = bin()
        .args([
            "train",
            "--env",
            "gym:deep-sea-treasure-v0",
            "--steps",
            "100000000",
        ])
        .args([
            "--seed",
            "2",
            "--quiet",
            "--option",
            "bridge_workers=2",
            "--out",
        ])
        .arg(&out)
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    // Wait for a few updates, then kill one worker.
    let started = Instant::now();
    let workers = loop {
        let lines = std::fs::read_to_string(out.join("metrics.jsonl"))
            .map(|t| t.lines().count())
            .unwrap_or(0);
        let workers = worker_children(child.id());
        if lines >= 3 && workers.len() == 2 {
            break workers;
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no training progress"
        );
        std::thread::sleep(Duration::from_millis(50));
    };
    assert!(
        Command::new("kill")
            .args(["-KILL", &workers[0].to_string()])
            .status()
            .unwrap()
            .success()
    );
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(
            started.elapsed() < Duration::from_secs(180),
            "trainer did not stop"
        );
        std::thread::sleep(Duration::from_millis(20));
    };
    let stderr = {
        use std::io::Read;
        let mut s = String::new();
        child.stderr.take().unwrap().read_to_string(&mut s).unwrap();
        s
    };
    assert!(!status.success());
    assert!(stderr.contains("worker 0 died"), "{stderr}");
    assert!(stderr.contains("--resume"), "{stderr}");
    for pid in &workers {
        assert!(
            !Path::new(&format!("/proc/{pid}")).exists(),
            "worker {pid} left behind"
        );
    }
    let ckpt: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    let steps = ckpt["steps"].as_u64().unwrap();
    assert!(steps >= 3 * 512, "checkpoint at step {steps}");
    // The saved state continues.
    let resumed = bin()
        .args([
            "train",
            "--env",
            "gym:deep-sea-treasure-v0",
            "--quiet",
            "--resume",
        ])
        .arg(&out)
        .args(["--steps", &(steps + 512).to_string(), "--seed", "2"])
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
}

#[test]
fn missing_python_or_packages_say_what_to_install() {
    let nowhere = bin()
        .args(["env", "describe", "gym:mo-hopper-2obj-v5"])
        .env("D3PO_PYTHON", "/nonexistent/python")
        .output()
        .unwrap();
    assert!(!nowhere.status.success());
    let text = String::from_utf8_lossy(&nowhere.stderr);
    assert!(text.contains("D3PO_PYTHON=/nonexistent/python"), "{text}");

    // A bare venv: Python without Gymnasium.
    let venv = tmp_dir("bare-venv");
    let made = Command::new("python3")
        .args(["-m", "venv", "--without-pip"])
        .arg(&venv)
        .status()
        .unwrap();
    assert!(made.success());
    let bare = bin()
        .args(["env", "describe", "gym:mo-hopper-2obj-v5"])
        .env("D3PO_PYTHON", venv.join("bin/python"))
        .output()
        .unwrap();
    assert!(!bare.status.success());
    let text = String::from_utf8_lossy(&bare.stderr);
    assert!(
        text.contains("No module named") && text.contains("scripts/setup-python.sh"),
        "{text}"
    );
    let _ = std::fs::remove_dir_all(&venv);
}
