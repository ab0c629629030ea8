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
        "checkpoint.json",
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

/// building-9d's hypervolume (9 objectives) is ~10³¹: the summary line shows
/// it in scientific notation, eval.json keeps the full number.
#[test]
fn large_numbers_read_as_scientific_in_the_summary_line() {
    let out = tmp_dir("sci");
    let run = bin()
        .args([
            "train",
            "--env",
            "building-9d",
            "--steps",
            "512",
            "--set",
            "eval_prefs=2",
            "--set",
            "eval_episodes=1",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    let stderr = String::from_utf8_lossy(&run.stderr);
    assert!(run.status.success(), "{stderr}");
    let report: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("eval.json")).unwrap()).unwrap();
    let hv = report["metrics"]["hv"]["value"].as_f64().unwrap();
    assert!(hv > 1e20, "building-9d HV {hv} (the premise of this test)");
    let done = stderr.lines().find(|l| l.starts_with("done: ")).unwrap();
    assert!(
        done.contains(&format!("final HV {hv:.3e} (")),
        "expected HV {hv:.3e} in: {done}"
    );
    let _ = std::fs::remove_dir_all(&out);
}

#[test]
fn resume_continues_a_run_from_its_checkpoint() {
    let out = tmp_dir("resume");
    let first = bin()
        .args([
            "train",
            "--env",
            "deep-sea-treasure-v0",
            "--steps",
            "1024",
            "--seed",
            "4",
            "--quiet",
            "--set",
            "eval_prefs=4",
            "--out",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(out.join("checkpoint.json").is_file());
    let resumed = bin()
        .args([
            "train",
            "--env",
            "deep-sea-treasure-v0",
            "--steps",
            "2048",
            "--quiet",
            "--resume",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    let lines: Vec<serde_json::Value> = std::fs::read_to_string(out.join("metrics.jsonl"))
        .unwrap()
        .lines()
        .map(|l| serde_json::from_str(l).unwrap())
        .collect();
    let steps: Vec<u64> = lines.iter().map(|l| l["steps"].as_u64().unwrap()).collect();
    let updates: Vec<u64> = lines
        .iter()
        .map(|l| l["update"].as_u64().unwrap())
        .collect();
    assert_eq!(steps, [512, 1024, 1536, 2048], "the log continues");
    assert_eq!(updates, [1, 2, 3, 4]);
    // The checkpoint keeps its hyper-parameters: overriding them is refused,
    // and so is another env or a missing checkpoint.
    let with_set = bin()
        .args([
            "train",
            "--env",
            "deep-sea-treasure-v0",
            "--steps",
            "4096",
            "--set",
            "lr=1",
            "--resume",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(with_set.status.code(), Some(2));
    let other_env = bin()
        .args([
            "train",
            "--env",
            "fruit-tree-v0",
            "--steps",
            "4096",
            "--resume",
        ])
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(other_env.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&other_env.stderr).contains("deep-sea-treasure-v0"));
    let missing = bin()
        .args([
            "train",
            "--env",
            "fruit-tree-v0",
            "--steps",
            "4096",
            "--resume",
        ])
        .arg(out.join("nope"))
        .output()
        .unwrap();
    assert_eq!(missing.status.code(), Some(1));
    // `export` turns the checkpoint into the same model the run wrote.
    let exported = out.join("exported.d3po");
    let export = bin()
        .args(["export", "--checkpoint"])
        .arg(&out)
        .arg("--out")
        .arg(&exported)
        .output()
        .unwrap();
    assert!(
        export.status.success(),
        "{}",
        String::from_utf8_lossy(&export.stderr)
    );
    assert_eq!(
        std::fs::read(&exported).unwrap(),
        std::fs::read(out.join("model.d3po")).unwrap()
    );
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
        // Sizes: each bounded, the error names the limit (issue 17).
        (
            "num_envs=1000000000",
            "num_envs = 1000000000 is outside 1..=4096",
        ),
        ("num_envs=0", "num_envs"),
        ("rollout_steps=100000000", "rollout_steps"),
        ("epochs=0", "epochs"),
        ("eval_prefs=100000", "eval_prefs"),
        ("eval_episodes=0", "eval_episodes"),
        ("hidden=[]", "hidden"),
        ("hidden=[8,8,8,8,8]", "hidden"),
        ("hidden=[100000]", "hidden width 100000"),
        // Issue 27: Gamma(1e-300) samples are all 0 and the Dirichlet draw
        // retried for ever (1e-10 took 16 s).
        ("pref_concentration=1e-300", "pref_concentration = 1e-300"),
        ("pref_concentration=1e-10", "pref_concentration"),
        ("pref_concentration=1e300", "pref_concentration"),
        // Positive f64s that the model file's f32 makes 0 or ∞: they
        // passed and failed at the first export.
        ("clip_norm=1e-320", "clip_norm = 1e-320"),
        ("clip_norm=1e300", "clip_norm"),
        ("log_std_init=1e39", "log_std_init"),
        ("log_std_min=1e39", "log_std_min must be finite"),
        // deep-sea-treasure is discrete, but the floor is checked anyway:
        // the default log-std 0 under a floor of 1 is a typo.
        ("log_std_min=1", "below log_std_min"),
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
    // Each size within its limit, their product's buffers above 4 GiB:
    // refused before they are allocated.
    let huge = bin()
        .args(["train", "--env", "building-9d", "--steps", "10", "--quiet"])
        .args([
            "--set",
            "num_envs=4096",
            "--set",
            "rollout_steps=1024",
            "--out",
        ])
        .arg(tmp_dir("mem"))
        .output()
        .unwrap();
    assert_eq!(huge.status.code(), Some(1));
    let err = String::from_utf8_lossy(&huge.stderr);
    assert!(err.contains("limit of 4 GiB"), "{err}");
    let too_long = bin()
        .args([
            "train",
            "--env",
            "deep-sea-treasure-v0",
            "--steps",
            "1000000000000000000",
        ])
        .output()
        .unwrap();
    assert_eq!(too_long.status.code(), Some(1));
    assert!(String::from_utf8_lossy(&too_long.stderr).contains("--steps"));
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

/// A tiny DST run evaluated twice (untrained and final), for `plot`.
fn tiny_dst_run(name: &str, seed: u64) -> PathBuf {
    let out = tmp_dir(name);
    let run = bin()
        .args(["train", "--env", "deep-sea-treasure-v0", "--steps", "1024"])
        .args(["--seed", &seed.to_string(), "--quiet"])
        .args(["--set", "eval_every=512", "--set", "eval_prefs=4", "--out"])
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        run.status.success(),
        "{}",
        String::from_utf8_lossy(&run.stderr)
    );
    out
}

#[test]
fn plot_draws_curves_across_seeds_and_the_fronts_with_the_known_one() {
    let (a, b) = (tiny_dst_run("plot-a", 1), tiny_dst_run("plot-b", 2));
    // Several runs need a destination.
    let no_out = bin().args(["plot"]).arg(&a).arg(&b).output().unwrap();
    assert!(!no_out.status.success());
    assert!(String::from_utf8_lossy(&no_out.stderr).contains("--out DIR"));
    let out = tmp_dir("plot-out");
    let ok = bin()
        .args(["plot"])
        .arg(&a)
        .arg(&b)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(
        ok.status.success(),
        "{}",
        String::from_utf8_lossy(&ok.stderr)
    );
    let curves = std::fs::read_to_string(out.join("curves.svg")).unwrap();
    // Two seeds of one configuration: one group, with its band.
    assert!(curves.contains("mean ± 1 std of 2 seeds"), "{curves}");
    assert!(curves.contains("evaluation HV") && curves.contains("training return: treasure"));
    let front = std::fs::read_to_string(out.join("front.svg")).unwrap();
    // The titles name the env and the runs' directory, never a full path.
    assert!(front.contains("deep-sea-treasure-v0 — "));
    assert!(!front.contains(&std::env::temp_dir().display().to_string()));
    // DST's known front (γ-discounted, 10 treasures), drawn as 10 crosses.
    let known = front
        .split(r##"<g stroke="#222" stroke-width="2">"##)
        .nth(1)
        .and_then(|g| g.split("</g>").next())
        .expect("known front group");
    assert_eq!(known.matches("<path").count(), 10);
    for legend in ["untrained policy", "known front", "reference point"] {
        assert!(front.contains(legend), "{legend}");
    }

    // Runs of different envs do not mix.
    let other = tmp_dir("plot-other");
    std::fs::create_dir_all(&other).unwrap();
    std::fs::write(
        other.join("config.json"),
        r#"{"env": "minecart-v0", "options": []}"#,
    )
    .unwrap();
    std::fs::write(other.join("metrics.jsonl"), "").unwrap();
    let mixed = bin()
        .args(["plot"])
        .arg(&a)
        .arg(&other)
        .arg("--out")
        .arg(&out)
        .output()
        .unwrap();
    assert!(!mixed.status.success());
    assert!(
        String::from_utf8_lossy(&mixed.stderr).contains("plot runs of one env together"),
        "{}",
        String::from_utf8_lossy(&mixed.stderr)
    );
    for d in [a, b, out, other] {
        let _ = std::fs::remove_dir_all(d);
    }
}

#[test]
fn ctrl_c_commits_the_last_update_and_the_run_resumes() {
    let out = tmp_dir("sigint");
    let mut child = bin()
        .args([
            "train",
            "--env",
            "deep-sea-treasure-v0",
            "--steps",
            "100000000",
        ])
        .args(["--seed", "4", "--quiet", "--out"])
        .arg(&out)
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let lines = || {
        std::fs::read_to_string(out.join("metrics.jsonl"))
            .map(|t| t.lines().count())
            .unwrap_or(0)
    };
    let started = std::time::Instant::now();
    while lines() < 3 {
        assert!(started.elapsed().as_secs() < 120, "no training progress");
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    let sent = Command::new("kill")
        .args(["-INT", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let status = child.wait().unwrap();
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(130), "{status}: {stderr}");
    assert!(
        stderr.contains("interrupted at step") && stderr.contains("--resume"),
        "{stderr}"
    );
    // Nothing logged is lost: the checkpoint holds the last logged update.
    let ckpt: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    let logged = lines() as u64;
    assert_eq!(ckpt["updates"].as_u64(), Some(logged), "{stderr}");
    let steps = ckpt["steps"].as_u64().unwrap();
    let resumed = bin()
        .args([
            "train",
            "--env",
            "deep-sea-treasure-v0",
            "--quiet",
            "--resume",
        ])
        .arg(&out)
        .args(["--steps", &(steps + 512).to_string()])
        .output()
        .unwrap();
    assert!(
        resumed.status.success(),
        "{}",
        String::from_utf8_lossy(&resumed.stderr)
    );
    assert_eq!(lines() as u64, logged + 1, "one more update, none redone");
    let _ = std::fs::remove_dir_all(&out);
}

/// Issue 27: SIGTERM during a long evaluation was ignored until the
/// evaluation ended (49 minutes with `eval_prefs=10000 eval_episodes=1000`).
/// The untrained policy's evaluation here is 400 × 1000 episodes of 200
/// steps (8·10⁷ steps, about a minute and a half); SIGTERM two seconds into
/// it must end the run within seconds, with the start committed.
#[test]
fn sigterm_during_a_long_evaluation_stops_the_run_at_once() {
    let out = tmp_dir("sigterm-eval");
    let mut child = bin()
        .args(["train", "--env", "mo-mountaincar-v0", "--steps", "100000"])
        .args(["--seed", "4", "--quiet", "--out"])
        .arg(&out)
        .args(["--set", "eval_every=512", "--set", "eval_prefs=400"])
        .args(["--set", "eval_episodes=1000"])
        .stderr(std::process::Stdio::piped())
        .spawn()
        .unwrap();
    let started = std::time::Instant::now();
    while !out.join("checkpoint.json").exists() {
        assert!(
            started.elapsed().as_secs() < 60,
            "no checkpoint at the start"
        );
        std::thread::sleep(std::time::Duration::from_millis(20));
    }
    std::thread::sleep(std::time::Duration::from_secs(2));
    let sent = Command::new("kill")
        .args(["-TERM", &child.id().to_string()])
        .status()
        .unwrap();
    assert!(sent.success());
    let signalled = std::time::Instant::now();
    let status = loop {
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        if signalled.elapsed().as_secs() > 15 {
            let _ = child.kill();
            panic!("still evaluating 15 s after SIGTERM");
        }
        std::thread::sleep(std::time::Duration::from_millis(20));
    };
    let mut stderr = String::new();
    std::io::Read::read_to_string(&mut child.stderr.take().unwrap(), &mut stderr).unwrap();
    assert_eq!(status.code(), Some(130), "{stderr}");
    assert!(stderr.contains("interrupted at step 0"), "{stderr}");
    let ckpt: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("checkpoint.json")).unwrap()).unwrap();
    assert_eq!(ckpt["updates"], 0);
    assert!(
        !out.join("eval_initial.json").exists(),
        "an evaluation cut short was written"
    );
    let _ = std::fs::remove_dir_all(&out);
}

/// Each factor within its limit, the evaluation they make together is not:
/// 10 000 preferences × 1000 episodes × 200 steps is refused before training.
#[test]
fn an_evaluation_of_too_many_steps_is_refused() {
    let out = bin()
        .args([
            "train",
            "--env",
            "mo-mountaincar-v0",
            "--steps",
            "512",
            "--quiet",
        ])
        .args([
            "--set",
            "eval_prefs=10000",
            "--set",
            "eval_episodes=1000",
            "--out",
        ])
        .arg(tmp_dir("eval-work"))
        .output()
        .unwrap();
    assert_eq!(out.status.code(), Some(1));
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(
        err.contains("10000 × 1000 × 200") && err.contains("limit of 100000000"),
        "{err}"
    );
}

/// Issue 27: `train` into a directory holding a finished or resumable run
/// replaced it without a word (with the default `runs/ENV-sSEED`, a loop
/// over settings kept only its last run). A directory holding
/// `checkpoint.json` or `model.d3po` is refused, naming `--resume` and
/// `--overwrite`, and left as it was; `--overwrite` replaces the run, old
/// files included; a missing or empty directory, or one with other files
/// only, is free.
#[test]
fn train_refuses_a_directory_holding_a_run_without_overwrite() {
    let out = tmp_dir("owned");
    let train = |extra: &[&str]| {
        bin()
            .args(["train", "--env", "deep-sea-treasure-v0", "--steps", "512"])
            .args(["--quiet", "--set", "eval_prefs=2", "--out"])
            .arg(&out)
            .args(extra)
            .output()
            .unwrap()
    };
    std::fs::create_dir_all(&out).unwrap();
    std::fs::write(out.join("notes.txt"), "mine").unwrap();
    let first = train(&["--set", "eval_every=512"]);
    assert!(
        first.status.success(),
        "{}",
        String::from_utf8_lossy(&first.stderr)
    );
    assert!(out.join("eval_initial.json").is_file());
    let files = |names: &[&str]| -> Vec<Vec<u8>> {
        names
            .iter()
            .map(|f| std::fs::read(out.join(f)).unwrap())
            .collect()
    };
    let all = [
        "model.d3po",
        "checkpoint.json",
        "metrics.jsonl",
        "config.json",
    ];
    let before = files(&all);
    for (what, remove) in [("finished", None), ("resumable", Some("model.d3po"))] {
        if let Some(f) = remove {
            std::fs::remove_file(out.join(f)).unwrap();
        }
        let again = train(&["--seed", "7"]);
        let err = String::from_utf8_lossy(&again.stderr);
        assert_eq!(again.status.code(), Some(1), "{what}: {err}");
        assert!(
            err.contains("holds a run")
                && err.contains(&format!("--resume {}", out.display()))
                && err.contains("--overwrite"),
            "{what}: {err}"
        );
        let kept = if remove.is_some() {
            &all[1..]
        } else {
            &all[..]
        };
        assert_eq!(
            files(kept),
            before[all.len() - kept.len()..],
            "{what}: the run changed"
        );
    }
    // Replaced: the old run's files go, eval_initial.json included (this
    // run does not evaluate its untrained policy); other files stay.
    let replaced = train(&["--seed", "7", "--overwrite"]);
    assert!(
        replaced.status.success(),
        "{}",
        String::from_utf8_lossy(&replaced.stderr)
    );
    let config: serde_json::Value =
        serde_json::from_slice(&std::fs::read(out.join("config.json")).unwrap()).unwrap();
    assert_eq!(config["seed"], 7);
    assert!(!out.join("eval_initial.json").exists() && !out.join("model_initial.d3po").exists());
    assert!(
        !std::fs::read_to_string(out.join("front.svg"))
            .unwrap()
            .contains("untrained")
    );
    assert_eq!(
        std::fs::read_to_string(out.join("notes.txt")).unwrap(),
        "mine"
    );
    // --overwrite and --resume together make no sense.
    let both = bin()
        .args([
            "train",
            "--env",
            "deep-sea-treasure-v0",
            "--steps",
            "1024",
            "--overwrite",
        ])
        .arg("--resume")
        .arg(&out)
        .output()
        .unwrap();
    assert_eq!(both.status.code(), Some(2));
    let _ = std::fs::remove_dir_all(&out);
}
