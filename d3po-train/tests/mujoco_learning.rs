//! Learning on the native MuJoCo envs (feature `mujoco`): the default
//! (`paper`) preset must improve on its untrained policy by a measured
//! factor and keep a front of several points at a budget that fits CI. Hopper
//! is the env of the paper's continuous table that fits that budget (Ant and
//! Humanoid step 2–4× slower and need millions of steps to separate from
//! their untrained policies). The thresholds come from seeds 101–105 of the
//! default and of App. J's literal update at the same budget
//! (docs/RESULTS.md, "MuJoCo", learning test).
//!
//! ```sh
//! bash scripts/setup-mujoco.sh
//! cargo test -p d3po-train --features mujoco --test mujoco_learning
//! ```
//!
//! Each test trains 3 seeds (≥ 100: the reported seeds 0–4 are not used for
//! anything but the reported runs) on their own threads and takes the median.

mod common;

use common::{median, per_seed};
use d3po_train::algo::trainer::{RunSpec, Trainer};
use d3po_train::algo::{Config, Preset};
use d3po_train::env::EnvOptions;
use d3po_train::eval::policy_eval::Protocol;

/// What one seed's run gave: the untrained and the trained policy's HV and
/// the trained front's size, 32 energy ω × 1 episode, paper protocol (the
/// training-time evaluation of the CLI, same episode seeds).
#[derive(Debug)]
struct Outcome {
    hv_before: f64,
    hv_after: f64,
    front_points: usize,
}

fn learn(env: &str, seed: u64, steps: u64) -> Outcome {
    let run = RunSpec {
        env_id: env.into(),
        env_options: EnvOptions::default(),
        total_steps: steps,
        seed,
    };
    let mut t = Trainer::new(Config::for_env(Preset::Paper, env), run).unwrap();
    let protocol = Protocol::paper(seed.wrapping_add(1_000_003));
    let before = t.evaluate(&protocol, 32, 1).unwrap().metrics;
    while t.steps < steps {
        t.iterate().unwrap();
    }
    let after = t.evaluate(&protocol, 32, 1).unwrap().metrics;
    Outcome {
        hv_before: before.hv.value,
        hv_after: after.hv.value,
        front_points: after.cardinality,
    }
}

/// Checks the median HV ratio (trained ÷ untrained) and the median front size.
fn check(env: &str, steps: u64, min_ratio: f64, min_points: usize) {
    let outcomes = per_seed(&[101, 102, 103], |seed| learn(env, seed, steps));
    let ratio = median(outcomes.iter().map(|o| o.hv_after / o.hv_before).collect());
    let points = median(outcomes.iter().map(|o| o.front_points as f64).collect());
    assert!(
        ratio >= min_ratio && points >= min_points as f64,
        "{env}, {steps} steps: median HV ratio {ratio:.3} (needs ≥ {min_ratio}), median front \
         points {points} (needs ≥ {min_points}); per seed: {outcomes:?}"
    );
}

/// Hopper-2d, 6 × 10⁵ steps (≈ 3 min on 2 cores). Measured with the default
/// on seeds 101–105: HV ratios 3.64, 3.96, 2.97, 5.54, 3.60 and 11, 11, 4,
/// 11, 15 front points (the median of any 3 of them: ≥ 3.60 and ≥ 11). App.
/// J's literal update (`paper-literal`) on seeds 101–103: 2.60, 2.19, 3.45
/// and 7, 1, 3 points, medians 2.60 and 3 — it fails both bounds.
#[test]
fn hopper_2d_learns_a_front() {
    check("mo-hopper-2obj-v5", 600_000, 3.0, 4);
}
