//! Threads change no bit of a run: the same seed trained with 1, 2 and 3
//! threads (native envs stepped on worker threads, evaluation preferences
//! shared among them) gives the same metrics log, the same model file and
//! the same evaluation report. Building-9d (23 zones, the main job's env)
//! always; Hopper-2d with `--features mujoco` (MuJoCo's own state per env).

use d3po_train::algo::trainer::{RunSpec, Trainer};
use d3po_train::algo::{Config, Preset};
use d3po_train::env::EnvOptions;
use d3po_train::eval::policy_eval::Protocol;

/// Everything a run produced that must not depend on the thread count: the
/// log lines without their timings, the model file, the evaluation report.
#[derive(Debug, PartialEq)]
struct Outcome {
    log: Vec<serde_json::Value>,
    model: Vec<u8>,
    report: String,
}

fn run(env: &str, cfg: Config, threads: usize, updates: usize, prefs: usize) -> Outcome {
    let spec = RunSpec {
        env_id: env.into(),
        env_options: EnvOptions::default(),
        total_steps: 0,
        seed: 7,
    };
    let mut t = Trainer::new(cfg, spec).unwrap();
    t.set_threads(threads).unwrap();
    assert_eq!(t.threads(), threads);
    let mut log = Vec::new();
    for _ in 0..updates {
        let mut line = serde_json::to_value(t.iterate().unwrap()).unwrap();
        let fields = line.as_object_mut().unwrap();
        for timing in [
            "seconds",
            "steps_per_second",
            "rollout_seconds",
            "update_seconds",
        ] {
            assert!(fields.remove(timing).is_some(), "{timing} missing");
        }
        log.push(line);
    }
    let report = t.evaluate(&Protocol::paper(11), prefs, 2).unwrap();
    Outcome {
        log,
        model: t.export().unwrap(),
        // float_roundtrip: the JSON text is the f64s' bits.
        report: serde_json::to_string(&report).unwrap(),
    }
}

fn check_threads_change_nothing(env: &str, mut cfg: Config, updates: usize, prefs: usize) {
    // Four envs: one group of 4, two of 2, and with 3 threads groups of 2
    // (4 / 3 rounded up) with one thread idle; 5 preferences over 2 or 3
    // evaluation threads split unevenly.
    cfg.num_envs = 4;
    cfg.rollout_steps = 256;
    cfg.minibatches = 4;
    let one = run(env, cfg.clone(), 1, updates, prefs);
    assert!(
        one.log.iter().all(|l| l["episodes"].as_u64().is_some()),
        "{env}: log lines"
    );
    for threads in [2, 3] {
        let other = run(env, cfg.clone(), threads, updates, prefs);
        assert_eq!(one.log, other.log, "{env}: metrics with {threads} threads");
        assert!(
            one.model == other.model,
            "{env}: model file with {threads} threads"
        );
        assert_eq!(
            one.report, other.report,
            "{env}: evaluation with {threads} threads"
        );
    }
}

#[test]
fn building_9d_is_the_same_bits_with_1_2_and_3_threads() {
    let env = "building-9d";
    check_threads_change_nothing(env, Config::for_env(Preset::Paper, env), 3, 5);
}

#[cfg(feature = "mujoco")]
#[test]
fn hopper_2d_is_the_same_bits_with_1_2_and_3_threads() {
    let env = "mo-hopper-2obj-v5";
    check_threads_change_nothing(env, Config::for_env(Preset::Paper, env), 3, 5);
}

#[test]
fn zero_threads_is_an_error() {
    let spec = RunSpec {
        env_id: "deep-sea-treasure-v0".into(),
        env_options: EnvOptions::default(),
        total_steps: 0,
        seed: 0,
    };
    let mut t = Trainer::new(Config::for_env(Preset::Paper, spec.env_id.as_str()), spec).unwrap();
    let err = t.set_threads(0).unwrap_err().to_string();
    assert!(err.contains("at least 1"), "{err}");
}
