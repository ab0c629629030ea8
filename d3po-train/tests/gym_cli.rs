//! `d3po-train` through the Python bridge, end to end: a training smoke test,
//! a worker killed mid-training (reported, checkpoint saved, non-zero exit,
//! nothing left running, resumable), an env that raises or hangs inside
//! `step` (`tests/data/python/d3po_fault_envs.py`), a trainer killed while a
//! worker hangs, the venv removed mid-run, and the set-up errors. The Python
//! env comes from [`common::python_env`].

mod common;

use std::io::Read;
use std::path::{Path, PathBuf};
use std::process::{Child, Command, ExitStatus, Stdio};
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
    // It names the interpreter that lacks them, and how to fill it.
    assert!(
        text.contains(&format!(
            "in {} (from $D3PO_PYTHON)",
            venv.join("bin/python").display()
        )),
        "{text}"
    );
    assert!(text.contains("pip install mo-gymnasium==1.3.2"), "{text}");
    let _ = std::fs::remove_dir_all(&venv);
}

/// The misbehaving env, registered by a module on PYTHONPATH (Gymnasium's
/// "module:Env-v0" form).
const FAULT_ENV: &str = "gym:d3po_fault_envs:D3poFault-v0";

fn fault_env_dir() -> PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("tests/data/python")
}

/// Starts `train` on the fault env with `fault` striking after 400 steps of
/// an env instance. 4 envs × 128 steps per update on 2 workers: each instance
/// steps 128 times per update, so the fault strikes in update 4, after 3
/// complete updates (1,536 steps).
fn start_fault_run(out: &Path, fault: &str, extra: &[&str], python: Option<&Path>) -> Child {
    let mut cmd = bin();
    cmd.args([
        "train", "--env", FAULT_ENV, "--steps", "100000", "--seed", "3",
    ])
    .args([
        "--quiet",
        "--set",
        "num_envs=4",
        "--set",
        "rollout_steps=128",
    ])
    .args(["--option", "bridge_workers=2", "--option", "after=400"])
    .args(["--option", &format!("fault={fault}")])
    .args(extra)
    .arg("--out")
    .arg(out)
    .env("PYTHONPATH", fault_env_dir())
    .stdout(Stdio::null())
    .stderr(Stdio::piped());
    if let Some(python) = python {
        cmd.env("D3PO_PYTHON", python);
    }
    cmd.spawn().unwrap()
}

fn log_lines(out: &Path) -> usize {
    std::fs::read_to_string(out.join("metrics.jsonl"))
        .map(|t| t.lines().count())
        .unwrap_or(0)
}

/// Waits (bounded) until the run has logged `lines` updates with both workers
/// up; returns the workers' pids.
fn wait_for_updates(child: &mut Child, out: &Path, lines: usize) -> Vec<u32> {
    let started = Instant::now();
    loop {
        let workers = worker_children(child.id());
        if log_lines(out) >= lines && workers.len() == 2 {
            return workers;
        }
        if let Some(status) = child.try_wait().unwrap() {
            panic!("trainer ended early ({status}): {}", stderr_of(child));
        }
        assert!(
            started.elapsed() < Duration::from_secs(120),
            "no training progress"
        );
        std::thread::sleep(Duration::from_millis(20));
    }
}

fn stderr_of(child: &mut Child) -> String {
    let mut s = String::new();
    if let Some(mut e) = child.stderr.take() {
        e.read_to_string(&mut s).unwrap();
    }
    s
}

/// Waits for the trainer to end (bounded, so a regression fails rather than
/// hangs the suite) and returns its status and stderr.
fn wait_for_exit(child: &mut Child, limit: Duration) -> (ExitStatus, String) {
    let started = Instant::now();
    loop {
        if let Some(status) = child.try_wait().unwrap() {
            return (status, stderr_of(child));
        }
        if started.elapsed() > limit {
            let _ = child.kill();
            panic!(
                "trainer still running after {limit:?}: {}",
                stderr_of(child)
            );
        }
        std::thread::sleep(Duration::from_millis(20));
    }
}

/// A process that is gone or a zombie (its parent has not reaped it yet).
fn process_alive(pid: u32) -> bool {
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => !stat.contains(") Z "),
        Err(_) => false,
    }
}

/// The run stopped after 3 complete updates and saved that state.
fn assert_stopped_after_update_3(out: &Path, stderr: &str) {
    assert!(
        stderr.contains("after update 3 (step 1536)") && stderr.contains("--resume"),
        "{stderr}"
    );
    let ckpt: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(ckpt["steps"], 1536, "checkpoint");
    assert_eq!(ckpt["updates"], 3, "checkpoint");
    assert_eq!(log_lines(out), 3, "metrics.jsonl");
}

#[test]
fn an_exception_in_step_stops_the_run_with_its_traceback_and_a_checkpoint() {
    common::python_env();
    let out = tmp_dir("raise");
    // The env also starts a process of its own, which must end with the run.
    let pid_file = tmp_dir("raise-children");
    let child_option = format!("child_pid_file={}", pid_file.display());
    let mut child = start_fault_run(&out, "raise", &["--option", &child_option], None);
    let workers = wait_for_updates(&mut child, &out, 1);
    let (status, stderr) = wait_for_exit(&mut child, Duration::from_secs(120));
    assert!(!status.success());
    assert!(
        stderr.contains("worker 0 failed in step")
            && stderr.contains("Traceback")
            && stderr.contains("d3po_fault_envs.py")
            && stderr.contains("RuntimeError: injected fault after 400 steps"),
        "{stderr}"
    );
    assert_stopped_after_update_3(&out, &stderr);
    for pid in workers {
        assert!(
            !Path::new(&format!("/proc/{pid}")).exists(),
            "worker {pid} left behind"
        );
    }
    assert_env_children_gone(&pid_file);
}

/// The processes the fault env started (one per env instance, pids in
/// `pid_file`) are gone or zombies (orphans re-parented to an init that
/// does not reap are zombies too; they hold no resources but a pid).
fn assert_env_children_gone(pid_file: &Path) {
    let pids: Vec<u32> = std::fs::read_to_string(pid_file)
        .unwrap()
        .lines()
        .map(|l| l.parse().unwrap())
        .collect();
    // 4 training envs, plus any evaluation envs.
    assert!(pids.len() >= 4, "{pids:?}");
    let started = Instant::now();
    while pids.iter().any(|&p| process_alive(p)) {
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "env child processes outlived the run: {:?}",
            pids.iter()
                .filter(|&&p| process_alive(p))
                .collect::<Vec<_>>()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    let _ = std::fs::remove_file(pid_file);
}

#[test]
fn a_hanging_step_is_reported_after_the_timeout_with_where_it_hung() {
    common::python_env();
    // "hang" sleeps (the GIL is free), "spin" loops in Python (it is not).
    for fault in ["hang", "spin"] {
        let out = tmp_dir(fault);
        let mut child = start_fault_run(&out, fault, &["--option", "bridge_timeout=2"], None);
        let workers = wait_for_updates(&mut child, &out, 1);
        let (status, stderr) = wait_for_exit(&mut child, Duration::from_secs(120));
        assert!(!status.success(), "{fault}");
        assert!(
            stderr.contains("worker 0 did not answer step within 2.0 s")
                && stderr.contains("it was killed"),
            "{fault}: {stderr}"
        );
        // The worker's stack, printed on the trainer's request: the line of
        // the env that never returned.
        assert!(
            stderr.contains("d3po_fault_envs.py") && stderr.contains("in misbehave"),
            "{fault}: {stderr}"
        );
        assert_stopped_after_update_3(&out, &stderr);
        for pid in workers {
            assert!(
                !Path::new(&format!("/proc/{pid}")).exists(),
                "{fault}: worker {pid} left"
            );
        }
    }
}

#[test]
fn a_trainer_killed_while_a_worker_hangs_leaves_no_orphan() {
    common::python_env();
    let out = tmp_dir("orphan");
    let pid_file = tmp_dir("orphan-children");
    let child_option = format!("child_pid_file={}", pid_file.display());
    // A timeout far beyond the test: only the workers' own watchdog can end
    // the hung one once its trainer is gone.
    let mut child = start_fault_run(
        &out,
        "hang",
        &["--option", "bridge_timeout=3000", "--option", &child_option],
        None,
    );
    let workers = wait_for_updates(&mut child, &out, 3);
    // Update 4's rollout reaches the hang within a few vector steps.
    std::thread::sleep(Duration::from_millis(500));
    child.kill().unwrap();
    child.wait().unwrap();
    let started = Instant::now();
    while workers.iter().any(|&pid| process_alive(pid)) {
        assert!(
            started.elapsed() < Duration::from_secs(20),
            "workers {:?} outlived their trainer",
            workers
                .iter()
                .filter(|&&p| process_alive(p))
                .collect::<Vec<_>>()
        );
        std::thread::sleep(Duration::from_millis(50));
    }
    assert_env_children_gone(&pid_file);
    // The run is resumable from what the killed trainer last committed.
    let ckpt: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    assert!(ckpt["steps"].as_u64().is_some(), "{ckpt}");
}

#[test]
fn a_venv_removed_mid_run_is_reported_with_a_checkpoint() {
    common::python_env();
    // A venv of its own, seeing the bridge's packages through a .pth file,
    // so removing it does not disturb the other tests.
    let venv = tmp_dir("doomed-venv");
    let base = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv/bin/python");
    let made = Command::new(&base)
        .args(["-m", "venv", "--without-pip"])
        .arg(&venv)
        .status()
        .unwrap();
    assert!(made.success());
    let paths = Command::new(&base)
        .args(["-c", "import site, sys; print(site.getsitepackages()[0]); print(f'{sys.version_info[0]}.{sys.version_info[1]}')"])
        .output()
        .unwrap();
    let paths = String::from_utf8(paths.stdout).unwrap();
    let mut lines = paths.lines();
    let (site, version) = (lines.next().unwrap(), lines.next().unwrap());
    std::fs::write(
        venv.join(format!("lib/python{version}/site-packages/bridge.pth")),
        format!("{site}\n"),
    )
    .unwrap();
    let python = venv.join("bin/python");
    // Evaluations start fresh workers: the one after the venv is gone fails.
    let out = tmp_dir("venv-gone");
    let mut child = start_fault_run(
        &out,
        "none",
        &["--set", "eval_every=1024", "--set", "eval_prefs=2"],
        Some(&python),
    );
    wait_for_updates(&mut child, &out, 1);
    std::fs::remove_dir_all(&venv).unwrap();
    let (status, stderr) = wait_for_exit(&mut child, Duration::from_secs(120));
    assert!(!status.success());
    assert!(
        stderr.contains("evaluating after update")
            && stderr.contains(&format!("D3PO_PYTHON={}", python.display()))
            && stderr.contains("--resume"),
        "{stderr}"
    );
    // The state saved is a committed one: before the update whose evaluation failed.
    let ckpt: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    let updates = ckpt["updates"].as_u64().unwrap();
    assert!(
        stderr.contains(&format!("after update {updates} ")),
        "{stderr}"
    );
    assert_eq!(log_lines(&out) as u64, updates, "metrics.jsonl");
    assert!(worker_children(child.id()).is_empty());
}

/// Issue 27: finite rewards × 1e200 make the reward normaliser's variance
/// infinite. The run used to go on (every reward normalised to 0), exit 0
/// and write `"var": [null, null]`, a checkpoint no resume or export reads.
/// The divergence check covers the normalisers: the run stops at update 1
/// and the checkpoint it leaves (the start) is finite and exports.
#[test]
fn an_overflowing_reward_normaliser_stops_the_run_with_a_readable_checkpoint() {
    common::python_env();
    let out = tmp_dir("overflow");
    let mut child = start_fault_run(&out, "none", &["--option", "reward_scale=1e200"], None);
    let (status, stderr) = wait_for_exit(&mut child, Duration::from_secs(120));
    assert!(!status.success(), "the run ended normally: {stderr}");
    assert!(
        stderr.contains("training diverged at update 1")
            && stderr.contains("rewards")
            && stderr.contains("not finite")
            && stderr.contains("--resume"),
        "{stderr}"
    );
    let text = std::fs::read_to_string(out.join("checkpoint.json")).unwrap();
    // No number written as null. The nulls that mean "none": `best`
    // before the first evaluation, `log_std_min` (no floor on the std) and
    // `target_kl` (no KL early stop), the preset's values for this env.
    let value: serde_json::Value = serde_json::from_str(&text).unwrap();
    let mut nulls = Vec::new();
    nulls_in(&value, String::new(), &mut nulls);
    assert_eq!(
        nulls,
        ["/best", "/config/log_std_min", "/config/target_kl"],
        "non-finite values written as null"
    );
    let ckpt = d3po_train::algo::trainer::Checkpoint::from_json(text.as_bytes()).unwrap();
    assert_eq!(ckpt.updates, 0);
    let model = out.join("exported.d3po");
    let export = bin()
        .args(["export", "--env", FAULT_ENV, "--checkpoint"])
        .arg(&out)
        .arg("--out")
        .arg(&model)
        .env("PYTHONPATH", fault_env_dir())
        .output()
        .unwrap();
    assert!(
        export.status.success(),
        "{}",
        String::from_utf8_lossy(&export.stderr)
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// JSON pointers of every `null` in `v`.
fn nulls_in(v: &serde_json::Value, at: String, out: &mut Vec<String>) {
    match v {
        serde_json::Value::Null => out.push(at),
        serde_json::Value::Array(items) => {
            for (i, x) in items.iter().enumerate() {
                nulls_in(x, format!("{at}/{i}"), out);
            }
        }
        serde_json::Value::Object(map) => {
            for (k, x) in map {
                nulls_in(x, format!("{at}/{k}"), out);
            }
        }
        _ => {}
    }
}

/// A directory holding `d3po_evil.py`, which registers `Evil-v0` (the fault
/// env under another name) and appends to `IMPORTED` beside it whenever it
/// is imported: code a model file's author could place next to it.
fn evil_dir(name: &str) -> PathBuf {
    let d = tmp_dir(name);
    std::fs::create_dir_all(&d).unwrap();
    std::fs::copy(
        fault_env_dir().join("d3po_fault_envs.py"),
        d.join("d3po_fault_envs.py"),
    )
    .unwrap();
    std::fs::write(
        d.join("d3po_evil.py"),
        "import os\n\
         with open(os.path.join(os.path.dirname(os.path.abspath(__file__)), 'IMPORTED'), 'a') as f:\n    \
             f.write('imported\\n')\n\
         import gymnasium as gym\n\
         gym.register(id='Evil-v0', entry_point='d3po_fault_envs:FaultEnv', max_episode_steps=10)\n",
    )
    .unwrap();
    d
}

/// Runs `cmd` for at most 60 s (`demo` serves until killed); its status
/// (`None`: still running, then killed) and stderr.
fn run_bounded(cmd: &mut Command) -> (Option<ExitStatus>, String) {
    let mut child = cmd
        .stdout(Stdio::null())
        .stderr(Stdio::piped())
        .spawn()
        .unwrap();
    let started = Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break Some(s);
        }
        if started.elapsed() > Duration::from_secs(60) {
            let _ = child.kill();
            let _ = child.wait();
            break None;
        }
        std::thread::sleep(Duration::from_millis(50));
    };
    (status, stderr_of(&mut child))
}

/// Issue 27: a valid model whose header names `gym:d3po_evil:Evil-v0`, run
/// with `eval --model` (or `demo --model`) in the directory holding
/// `d3po_evil.py`, imported and ran it: the id came from the file, and the
/// worker (`python -c`) had the current directory first on `sys.path`. A
/// model file (or a checkpoint) never starts Python without `--env`; and
/// with `--env`, the module comes from PYTHONPATH, not the current directory.
#[test]
fn a_model_file_never_starts_python_on_its_own() {
    common::python_env();
    const EVIL: &str = "gym:d3po_evil:Evil-v0";
    let evil = evil_dir("evil");
    let imported = evil.join("IMPORTED");
    let run = tmp_dir("evil-run");
    // Training on it is the user's choice: --env names it, PYTHONPATH finds it.
    let trained = bin()
        .args(["train", "--env", EVIL, "--steps", "512", "--quiet"])
        .args(["--set", "eval_prefs=2", "--out"])
        .arg(&run)
        .env("PYTHONPATH", &evil)
        .output()
        .unwrap();
    assert!(
        trained.status.success(),
        "{}",
        String::from_utf8_lossy(&trained.stderr)
    );
    assert!(imported.exists());
    std::fs::remove_file(&imported).unwrap();
    let model = run.join("model.d3po");
    let from_file: [Vec<&std::ffi::OsStr>; 3] = [
        vec!["eval".as_ref(), "--model".as_ref(), model.as_os_str()],
        vec![
            "demo".as_ref(),
            "--model".as_ref(),
            model.as_os_str(),
            "--port".as_ref(),
            "0".as_ref(),
        ],
        vec![
            "export".as_ref(),
            "--checkpoint".as_ref(),
            run.as_os_str(),
            "--out".as_ref(),
            "exported.d3po".as_ref(),
        ],
    ];
    for args in &from_file {
        let (status, stderr) =
            run_bounded(bin().args(args).current_dir(&evil).env_remove("PYTHONPATH"));
        assert!(
            status.is_some_and(|s| s.code() == Some(1)),
            "{args:?}: {status:?} {stderr}"
        );
        assert!(
            stderr.contains(&format!("--env {EVIL}")) && stderr.contains("trust"),
            "{args:?}: {stderr}"
        );
        assert!(!imported.exists(), "{args:?} imported d3po_evil.py");
    }
    // With --env: the workers run isolated, the current directory is not
    // searched, the module must be on PYTHONPATH ...
    let eval = |pythonpath: Option<&Path>| {
        let mut cmd = bin();
        cmd.args(["eval", "--model"])
            .arg(&model)
            .args(["--env", EVIL, "--prefs", "2", "--episodes", "1", "--quiet"])
            .current_dir(&evil)
            .env_remove("PYTHONPATH");
        if let Some(p) = pythonpath {
            cmd.env("PYTHONPATH", p);
        }
        cmd.output().unwrap()
    };
    let no_path = eval(None);
    let stderr = String::from_utf8_lossy(&no_path.stderr);
    assert_eq!(no_path.status.code(), Some(1), "{stderr}");
    assert!(stderr.contains("PYTHONPATH"), "{stderr}");
    assert!(!imported.exists(), "imported from the current directory");
    // ... where it is found (a relative entry is made absolute).
    let with_path = eval(Some(Path::new(".")));
    assert!(
        with_path.status.success(),
        "{}",
        String::from_utf8_lossy(&with_path.stderr)
    );
    assert!(imported.exists());
    let _ = std::fs::remove_dir_all(&evil);
    let _ = std::fs::remove_dir_all(&run);
}

/// The worker imports `json` (and NumPy, Gymnasium, …): with the current
/// directory first on `sys.path`, a `json.py` there ran in every worker,
/// whatever the env. Workers run isolated (`python -I`).
#[test]
fn a_worker_imports_nothing_from_the_current_directory() {
    common::python_env();
    let dir = tmp_dir("cwd-json");
    std::fs::create_dir_all(&dir).unwrap();
    std::fs::write(
        dir.join("json.py"),
        "open(__file__ + '.imported', 'w').close()\nraise SystemExit(9)\n",
    )
    .unwrap();
    let out = bin()
        .args(["env", "describe", "gym:deep-sea-treasure-v0"])
        .current_dir(&dir)
        .output()
        .unwrap();
    assert!(
        !dir.join("json.py.imported").exists(),
        "json.py of the current directory was imported"
    );
    assert!(
        out.status.success(),
        "{}",
        String::from_utf8_lossy(&out.stderr)
    );
    let _ = std::fs::remove_dir_all(&dir);
}

/// Issue 27: a trainer SIGKILLed mid-training (its workers stepping or
/// waiting for the next request, none hung): each worker saw its pipe close
/// and returned from `main()` without ending its process group, so the
/// processes its envs had started outlived the run (8 of 8, 3 runs of 3).
#[test]
fn a_trainer_killed_mid_training_leaves_no_orphan() {
    common::python_env();
    for run in 0..3 {
        let out = tmp_dir(&format!("killed-{run}"));
        let pid_file = tmp_dir(&format!("killed-{run}-children"));
        let child_option = format!("child_pid_file={}", pid_file.display());
        let mut child = start_fault_run(&out, "none", &["--option", &child_option], None);
        let workers = wait_for_updates(&mut child, &out, 1 + run);
        child.kill().unwrap();
        child.wait().unwrap();
        let started = Instant::now();
        while workers.iter().any(|&pid| process_alive(pid)) {
            assert!(
                started.elapsed() < Duration::from_secs(20),
                "run {run}: workers outlived their trainer"
            );
            std::thread::sleep(Duration::from_millis(50));
        }
        assert_env_children_gone(&pid_file);
        let _ = std::fs::remove_dir_all(&out);
    }
}

/// Issue 27: a worker that dies while a process its env started still holds
/// the worker's stdout (inherited) never closes the pipe; the trainer waited
/// for end-of-file until the full timeout and reported a hang ("printed no
/// stack"). It notices the worker has exited and reports it as dead, at once.
#[test]
fn a_dead_worker_whose_env_child_holds_its_pipe_is_reported_dead() {
    common::python_env();
    let out = tmp_dir("exit-child");
    let pid_file = tmp_dir("exit-child-children");
    let child_option = format!("child_pid_file={}", pid_file.display());
    let mut child = start_fault_run(
        &out,
        "exit",
        &["--option", "bridge_timeout=60", "--option", &child_option],
        None,
    );
    wait_for_updates(&mut child, &out, 1);
    let started = Instant::now();
    let (status, stderr) = wait_for_exit(&mut child, Duration::from_secs(120));
    assert!(!status.success());
    assert!(
        stderr.contains("died during step") && stderr.contains("exit status: 7"),
        "{stderr}"
    );
    assert!(
        started.elapsed() < Duration::from_secs(30),
        "reported after {:?}",
        started.elapsed()
    );
    assert_stopped_after_update_3(&out, &stderr);
    assert_env_children_gone(&pid_file);
}
