//! The MO-Gymnasium bridge against MO-Gymnasium itself: the same actions give
//! the same observations, rewards and flags as our native ports (which were
//! checked against recorded MO-Gymnasium trajectories), in single-env and
//! vector (autoreset) form; faults are reported and workers reaped.
//!
//! These tests need the Python env; they create it through
//! [`common::python_env`] rather than skip, so `cargo test --workspace` on a
//! fresh machine covers the bridge.

mod common;

use std::path::Path;
use std::time::{Duration, Instant};

use d3po_train::env::gym::GymEnv;
use d3po_train::env::{
    Action, ActionSpace, BatchActions, EnvError, EnvOptions, MoEnv, VectorEnv, make,
};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;

fn process_alive(pid: u32) -> bool {
    // A reaped process has no /proc entry; a zombie still has one (state Z).
    match std::fs::read_to_string(format!("/proc/{pid}/stat")) {
        Ok(stat) => !stat.contains(") Z "),
        Err(_) => false,
    }
}

fn process_exists(pid: u32) -> bool {
    Path::new(&format!("/proc/{pid}")).exists()
}

fn signal(pid: u32, sig: &str) {
    let ok = std::process::Command::new("kill")
        .args([sig, &pid.to_string()])
        .status()
        .expect("kill runs")
        .success();
    assert!(ok, "kill {sig} {pid}");
}

/// Steps `a` (Python) and `b` (native) with the same random actions,
/// resetting both when an episode ends, and requires identical outputs.
fn compare_single(python_id: &str, options: EnvOptions, native_id: &str, steps: usize, seed: u64) {
    common::python_env();
    let mut a = make(python_id, options).unwrap();
    let mut b = make(native_id, EnvOptions::new()).unwrap();
    // Spaces from Gymnasium, metadata from the bridge's table: all equal to ours.
    assert_eq!(a.spec(), b.spec());
    let ActionSpace::Discrete { n } = a.spec().action_space else {
        panic!("discrete env expected")
    };
    let (od, rd) = (a.spec().obs_dim(), a.spec().reward_dim());
    let (mut oa, mut ob) = (vec![0.0; od], vec![0.0; od]);
    let (mut ra, mut rb) = (vec![0.0; rd], vec![0.0; rd]);
    a.reset(Some(seed), &mut oa).unwrap();
    b.reset(Some(seed), &mut ob).unwrap();
    assert_eq!(oa, ob, "reset observation");
    let mut rng = ChaCha8Rng::seed_from_u64(seed);
    let mut episodes = 0;
    for t in 0..steps {
        let action = Action::Discrete(rng.random_range(0..n));
        let ia = a.step(action, &mut oa, &mut ra).unwrap();
        let ib = b.step(action, &mut ob, &mut rb).unwrap();
        assert_eq!(
            (oa.as_slice(), ra.as_slice(), ia),
            (ob.as_slice(), rb.as_slice(), ib),
            "step {t}"
        );
        if ia.done() {
            episodes += 1;
            a.reset(None, &mut oa).unwrap();
            b.reset(None, &mut ob).unwrap();
            assert_eq!(oa, ob);
        }
    }
    assert!(
        episodes >= 3,
        "only {episodes} episodes: the comparison saw too few resets"
    );
}

#[test]
fn deep_sea_treasure_through_the_bridge_equals_native() {
    compare_single(
        "gym:deep-sea-treasure-v0",
        EnvOptions::new(),
        "deep-sea-treasure-v0",
        600,
        7,
    );
}

#[test]
fn fruit_tree_through_the_bridge_equals_native() {
    // Blocking reads on both sides (no spinning): the other tests use the
    // spinning defaults, so both read paths are covered.
    let blocking = EnvOptions::new()
        .with("bridge_spin_us", 0)
        .with("bridge_worker_spin_us", 0);
    compare_single("gym:fruit-tree-v0", blocking, "fruit-tree-v0", 200, 3);
}

#[test]
fn vector_env_autoreset_and_statistics_match_native() {
    common::python_env();
    let n = 3;
    let options = EnvOptions::new().with("bridge_workers", 2);
    let mut a = VectorEnv::make("gym:deep-sea-treasure-v0", &options, n, 0.9).unwrap();
    let mut b = VectorEnv::make("deep-sea-treasure-v0", &EnvOptions::new(), n, 0.9).unwrap();
    assert_eq!(a.worker_pids().len(), 2);
    assert!(b.worker_pids().is_empty());
    assert_eq!(a.reset(Some(11)).unwrap(), b.reset(Some(11)).unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    let mut actions = vec![0usize; n];
    let mut ended = 0;
    for t in 0..400 {
        actions.iter_mut().for_each(|x| *x = rng.random_range(0..4));
        a.step(BatchActions::Discrete(&actions)).unwrap();
        b.step(BatchActions::Discrete(&actions)).unwrap();
        assert_eq!(a.obs(), b.obs(), "step {t}");
        assert_eq!(a.rewards(), b.rewards(), "step {t}");
        assert_eq!(a.terminated(), b.terminated(), "step {t}");
        assert_eq!(a.truncated(), b.truncated(), "step {t}");
        for i in 0..n {
            assert_eq!(a.final_obs(i), b.final_obs(i), "step {t} env {i}");
        }
        let (fa, fb): (Vec<_>, Vec<_>) = (a.finished().collect(), b.finished().collect());
        assert_eq!(fa, fb, "step {t}");
        ended += fa.len();
    }
    assert!(ended >= 10, "only {ended} episodes ended");
    assert_eq!(a.episodes_finished(), b.episodes_finished());
}

#[test]
fn mujoco_spaces_come_from_the_env() {
    common::python_env();
    let env = make("gym:mo-hopper-2obj-v5", EnvOptions::new()).unwrap();
    let s = env.spec();
    assert_eq!((s.obs_dim(), s.reward_dim()), (11, 2));
    assert_eq!(s.action_space.len(), 3);
    assert_eq!(s.max_episode_steps, Some(1000));
    assert_eq!(s.ref_point, vec![-100.0, -100.0]);
    let short = make(
        "gym:mo-hopper-2obj-v5",
        EnvOptions::new().with("max_episode_steps", 7),
    )
    .unwrap();
    assert_eq!(short.spec().max_episode_steps, Some(7));
}

#[test]
fn truncation_by_the_time_limit_is_reported_as_truncation() {
    common::python_env();
    let mut env = make(
        "gym:deep-sea-treasure-v0",
        EnvOptions::new().with("max_episode_steps", 5),
    )
    .unwrap();
    let (mut obs, mut r) = (vec![0.0; 2], vec![0.0; 2]);
    env.reset(Some(0), &mut obs).unwrap();
    // Action 0 is "up": against the top wall the sub never reaches a treasure.
    let mut last = None;
    for _ in 0..5 {
        last = Some(env.step(Action::Discrete(0), &mut obs, &mut r).unwrap());
    }
    let info = last.unwrap();
    assert!(info.truncated && !info.terminated, "{info:?}");
    assert!(matches!(
        env.step(Action::Discrete(0), &mut obs, &mut r),
        Err(EnvError::NeedsReset { .. })
    ));
}

#[test]
fn unknown_ids_and_bad_kwargs_are_clear_errors() {
    common::python_env();
    // With a working Python the bridge can tell: Gymnasium does not have it.
    match make("surely-not-an-env-v9", EnvOptions::new()) {
        Err(EnvError::UnknownId { id, known, bridge }) => {
            assert_eq!(id, "surely-not-an-env-v9");
            assert!(known.iter().any(|k| k == "building-9d"));
            assert_eq!(
                bridge.as_deref(),
                Some("Gymnasium / MO-Gymnasium do not register it")
            );
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("made an unknown env"),
    }
    // Forced to Python, the same id is the bridge's error alone.
    match make("gym:surely-not-an-env-v9", EnvOptions::new()) {
        Err(EnvError::NoPythonEnv { id, reason }) => {
            assert_eq!(id, "surely-not-an-env-v9");
            assert!(reason.contains("do not register it"), "{reason}");
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("made an unknown env"),
    }
    // Gymnasium's "module:Env-v0": a module that is not importable is named,
    // with where Python looks for it (not the set-up hint: the venv is fine).
    match make("gym:surely_no_such_module:Env-v0", EnvOptions::new()) {
        Err(EnvError::NoPythonEnv { reason, .. }) => {
            assert!(
                reason.contains("surely_no_such_module") && reason.contains("PYTHONPATH"),
                "{reason}"
            );
            assert!(!reason.contains("setup-python.sh"), "{reason}");
        }
        Err(e) => panic!("wrong error: {e}"),
        Ok(_) => panic!("made an env from a missing module"),
    }
    let err = make(
        "gym:deep-sea-treasure-v0",
        EnvOptions::new().with("not_a_kwarg", 3),
    )
    .err()
    .expect("gym.make rejects the keyword")
    .to_string();
    assert!(
        err.contains("not_a_kwarg") && err.contains("Traceback"),
        "{err}"
    );
}

#[test]
fn a_killed_worker_is_reported_and_every_worker_reaped() {
    common::python_env();
    let options = EnvOptions::new().with("bridge_workers", 2);
    let mut venv = VectorEnv::make("gym:deep-sea-treasure-v0", &options, 2, 1.0).unwrap();
    venv.reset(Some(0)).unwrap();
    let pids = venv.worker_pids();
    venv.step(BatchActions::Discrete(&[1, 1])).unwrap();
    signal(pids[1], "-KILL");
    let started = Instant::now();
    let err = loop {
        // The kill is asynchronous: a step may still squeeze through.
        match venv.step(BatchActions::Discrete(&[1, 1])) {
            Err(e) => break e.to_string(),
            Ok(()) => assert!(
                started.elapsed() < Duration::from_secs(30),
                "kill unnoticed"
            ),
        }
    };
    assert!(err.contains("worker 1 died"), "{err}");
    drop(venv);
    for pid in pids {
        assert!(!process_exists(pid), "worker {pid} left behind");
    }
}

#[test]
fn a_hung_worker_times_out_and_is_killed() {
    common::python_env();
    let options = EnvOptions::new().with("bridge_timeout", 1);
    let mut env = GymEnv::new("deep-sea-treasure-v0", options).unwrap();
    let mut obs = vec![0.0; 2];
    env.reset(Some(0), &mut obs).unwrap();
    let pid = env.worker_pid();
    signal(pid, "-STOP");
    let err = env
        .step(Action::Discrete(1), &mut obs, &mut [0.0; 2])
        .expect_err("a stopped worker cannot answer")
        .to_string();
    assert!(err.contains("did not answer step within 1.0 s"), "{err}");
    drop(env);
    assert!(!process_alive(pid), "worker {pid} survived");
}
