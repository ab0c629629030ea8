//! The native MuJoCo envs (feature `mujoco`: `mo-hopper-v5`,
//! `mo-hopper-2obj-v5`, `mo-ant-v5`, `mo-ant-2obj-v5`, `mo-humanoid-v5`,
//! `mo-swimmer-v5`) against the Python ones: MO-Gymnasium 1.3.2 on Gymnasium 1.4.0 and MuJoCo
//! 3.17.0, recorded by `scripts/mujoco_reference.py` into `data/mujoco/`
//! (the venv of `scripts/setup-mujoco.sh`, whose MuJoCo library is the one
//! this build links). Run:
//!
//! ```sh
//! bash scripts/setup-mujoco.sh
//! cargo test -p d3po-train --features mujoco --test mujoco_envs
//! ```
//!
//! From each recorded reset state (set through MuJoCo, as Gymnasium's
//! `set_state` does) the recorded actions must give the recorded
//! observations, reward vectors (of both ids where two share the dynamics)
//! and termination / truncation flags within a relative error of 1e-6
//! (`TOLERANCE`; the same library on
//! the same machine gives bit-identical numbers, and the test prints the
//! largest error per quantity). The reset distribution must agree with the
//! Python one and with its closed form over 10,000 resets.

use std::path::{Path, PathBuf};

use d3po_train::env::mujoco::{Ant, Hopper, Humanoid, Swimmer};
use d3po_train::env::registry::{self, make, registered_limit};
use d3po_train::env::{Action, EnvError, EnvOptions, MoEnv};

const RANDOM: &str = include_str!("data/mujoco/hopper_random.csv");
const OPTIONS: &str = include_str!("data/mujoco/hopper_options.csv");
const RESETS: &str = include_str!("data/mujoco/hopper_resets.csv");
const ANT_RANDOM: &str = include_str!("data/mujoco/ant_random.csv");
const ANT_OPTIONS: &str = include_str!("data/mujoco/ant_options.csv");
const ANT_RESETS: &str = include_str!("data/mujoco/ant_resets.csv");
// 200 and 150 steps, not 1,000: a 348-d observation row is ~6.3 kB (see
// scripts/mujoco_reference.py).
const HUMANOID_RANDOM: &str = include_str!("data/mujoco/humanoid_random.csv");
const HUMANOID_OPTIONS: &str = include_str!("data/mujoco/humanoid_options.csv");
const HUMANOID_RESETS: &str = include_str!("data/mujoco/humanoid_resets.csv");
const SWIMMER_RANDOM: &str = include_str!("data/mujoco/swimmer_random.csv");
const SWIMMER_OPTIONS: &str = include_str!("data/mujoco/swimmer_options.csv");
const SWIMMER_RESETS: &str = include_str!("data/mujoco/swimmer_resets.csv");

/// What the replay needs beyond `MoEnv`: the state, and setting it.
trait Native: MoEnv {
    fn build(id: &str, cost_objective: bool, options: EnvOptions) -> Result<Self, EnvError>
    where
        Self: Sized;
    fn set_state(&mut self, qpos: &[f64], qvel: &[f64], obs: &mut [f64]) -> Result<(), EnvError>;
    fn state(&self) -> (&[f64], &[f64]);
}

impl Native for Hopper {
    fn build(id: &str, cost_objective: bool, options: EnvOptions) -> Result<Self, EnvError> {
        Hopper::from_options(id, cost_objective, options)
    }
    fn set_state(&mut self, qpos: &[f64], qvel: &[f64], obs: &mut [f64]) -> Result<(), EnvError> {
        self.reset_to_state(qpos, qvel, obs)
    }
    fn state(&self) -> (&[f64], &[f64]) {
        (self.qpos(), self.qvel())
    }
}

impl Native for Ant {
    fn build(id: &str, cost_objective: bool, options: EnvOptions) -> Result<Self, EnvError> {
        Ant::from_options(id, cost_objective, options)
    }
    fn set_state(&mut self, qpos: &[f64], qvel: &[f64], obs: &mut [f64]) -> Result<(), EnvError> {
        self.reset_to_state(qpos, qvel, obs)
    }
    fn state(&self) -> (&[f64], &[f64]) {
        (self.qpos(), self.qvel())
    }
}

impl Native for Humanoid {
    /// One id, no `cost_objective`.
    fn build(id: &str, _: bool, options: EnvOptions) -> Result<Self, EnvError> {
        Humanoid::from_options(id, options)
    }
    fn set_state(&mut self, qpos: &[f64], qvel: &[f64], obs: &mut [f64]) -> Result<(), EnvError> {
        self.reset_to_state(qpos, qvel, obs)
    }
    fn state(&self) -> (&[f64], &[f64]) {
        (self.qpos(), self.qvel())
    }
}

impl Native for Swimmer {
    /// One id, no `cost_objective`.
    fn build(id: &str, _: bool, options: EnvOptions) -> Result<Self, EnvError> {
        Swimmer::from_options(id, options)
    }
    fn set_state(&mut self, qpos: &[f64], qvel: &[f64], obs: &mut [f64]) -> Result<(), EnvError> {
        self.reset_to_state(qpos, qvel, obs)
    }
    fn state(&self) -> (&[f64], &[f64]) {
        (self.qpos(), self.qvel())
    }
}

/// Model sizes: (nq, nv, nu).
const HOPPER: (usize, usize, usize) = (6, 6, 3);
const ANT: (usize, usize, usize) = (15, 14, 8);
const HUMANOID: (usize, usize, usize) = (24, 23, 17);
const SWIMMER: (usize, usize, usize) = (5, 5, 2);

/// Largest relative error allowed, |native − python| / max(|python|, 1e-12).
const TOLERANCE: f64 = 1e-6;

fn numbers(fields: &[&str]) -> Vec<f64> {
    fields
        .iter()
        .map(|f| {
            f.parse::<f64>()
                .unwrap_or_else(|_| panic!("not a number: {f}"))
        })
        .collect()
}

/// One recorded row.
enum Row {
    Reset {
        qpos: Vec<f64>,
        qvel: Vec<f64>,
        obs: Vec<f64>,
    },
    Step {
        action: Vec<f64>,
        obs: Vec<f64>,
        /// One reward vector per recorded id (the 3-objective one first).
        rewards: Vec<Vec<f64>>,
        terminated: bool,
        truncated: bool,
    },
}

/// The rows of `csv`; step rows hold one reward vector per entry of `reward_dims`.
fn rows(
    csv: &str,
    (nq, nv, nu): (usize, usize, usize),
    obs_dim: usize,
    reward_dims: &[usize],
) -> Vec<Row> {
    csv.lines()
        .filter(|l| !l.starts_with('#') && !l.is_empty())
        .map(|line| {
            let fields: Vec<&str> = line.split(',').collect();
            match fields[0] {
                "reset" => {
                    let v = numbers(&fields[1..]);
                    assert_eq!(v.len(), nq + nv + obs_dim, "{line}");
                    Row::Reset {
                        qpos: v[..nq].to_vec(),
                        qvel: v[nq..nq + nv].to_vec(),
                        obs: v[nq + nv..].to_vec(),
                    }
                }
                "step" => {
                    let n = fields.len();
                    let v = numbers(&fields[1..n - 2]);
                    let total: usize = reward_dims.iter().sum();
                    assert_eq!(v.len(), nu + obs_dim + total, "{line}");
                    let mut o = nu + obs_dim;
                    let rewards = reward_dims
                        .iter()
                        .map(|&d| {
                            o += d;
                            v[o - d..o].to_vec()
                        })
                        .collect();
                    Row::Step {
                        action: v[..nu].to_vec(),
                        obs: v[nu..nu + obs_dim].to_vec(),
                        rewards,
                        terminated: fields[n - 2] == "1",
                        truncated: fields[n - 1] == "1",
                    }
                }
                other => panic!("unknown row kind {other}"),
            }
        })
        .collect()
}

/// The largest relative error seen per quantity.
#[derive(Default, Debug)]
struct Worst {
    obs: f64,
    reward: f64,
}

fn relative_error(native: &[f64], python: &[f64]) -> f64 {
    assert_eq!(native.len(), python.len());
    native
        .iter()
        .zip(python)
        .map(|(&a, &b)| {
            if a == b {
                0.0
            } else {
                (a - b).abs() / b.abs().max(1e-12)
            }
        })
        .fold(0.0, f64::max)
}

/// Replays `csv` (`steps` steps) on the native `id` built with `options`,
/// the episodes truncated after `limit` steps; returns the worst errors.
fn replay<E: Native>(
    id: &str,
    sizes: (usize, usize, usize),
    options: &[(&str, &str)],
    csv: &str,
) -> Worst {
    let limit = registered_limit(id)
        .flatten()
        .expect("registered with a limit");
    assert_eq!(limit, 1000);
    replay_steps::<E>(id, sizes, options, csv, 1000, limit)
}

fn replay_steps<E: Native>(
    id: &str,
    sizes: (usize, usize, usize),
    options: &[(&str, &str)],
    csv: &str,
    expected_steps: usize,
    limit: usize,
) -> Worst {
    let cost_objective = !id.contains("2obj");
    // Hopper's and Ant's recordings carry both ids' rewards; the others their own.
    let lockstep = id.starts_with("mo-hopper") || id.starts_with("mo-ant");
    let opts = options
        .iter()
        .fold(EnvOptions::new(), |o, (k, v)| o.with(k, v));
    let mut env = E::build(id, cost_objective, opts).unwrap();
    let obs_dim = env.spec().obs_dim();
    let reward_dims: &[usize] = if lockstep {
        &[3, 2]
    } else {
        &[env.spec().reward_dim()]
    };
    let mut obs = vec![0.0; obs_dim];
    let mut reward = vec![0.0; env.spec().reward_dim()];
    let (mut worst, mut steps, mut elapsed, mut episodes) = (Worst::default(), 0, 0, 0);
    for row in rows(csv, sizes, obs_dim, reward_dims) {
        match row {
            Row::Reset {
                qpos,
                qvel,
                obs: expected,
            } => {
                env.set_state(&qpos, &qvel, &mut obs).unwrap();
                worst.obs = worst.obs.max(relative_error(&obs, &expected));
                assert!(
                    relative_error(&obs, &expected) <= TOLERANCE,
                    "{id} reset {episodes}"
                );
                (elapsed, episodes) = (0, episodes + 1);
            }
            Row::Step {
                action,
                obs: expected,
                rewards,
                terminated,
                truncated,
            } => {
                let info = env
                    .step(Action::Continuous(&action), &mut obs, &mut reward)
                    .unwrap();
                elapsed += 1;
                let expected_reward = &rewards[usize::from(lockstep && !cost_objective)];
                let (e_obs, e_reward) = (
                    relative_error(&obs, &expected),
                    relative_error(&reward, expected_reward),
                );
                worst.obs = worst.obs.max(e_obs);
                worst.reward = worst.reward.max(e_reward);
                assert!(
                    e_obs <= TOLERANCE,
                    "{id} step {steps}: obs {obs:?} vs {expected:?}"
                );
                assert!(
                    e_reward <= TOLERANCE,
                    "{id} step {steps}: reward {reward:?} vs {expected_reward:?}"
                );
                assert_eq!(info.terminated, terminated, "{id} step {steps}: terminated");
                assert_eq!(elapsed >= limit, truncated, "{id} step {steps}: truncated");
                steps += 1;
            }
        }
    }
    assert_eq!(steps, expected_steps, "{id}: the recording's steps");
    println!("{id}: {steps} steps, {episodes} episodes, largest relative error {worst:?}");
    worst
}

#[test]
fn random_actions_match_python_with_terminations() {
    for id in ["mo-hopper-v5", "mo-hopper-2obj-v5"] {
        replay::<Hopper>(id, HOPPER, &[], RANDOM);
    }
    for id in ["mo-ant-v5", "mo-ant-2obj-v5"] {
        replay::<Ant>(id, ANT, &[], ANT_RANDOM);
    }
    // The recordings must exercise termination, or the flags are untested.
    replay_steps::<Humanoid>("mo-humanoid-v5", HUMANOID, &[], HUMANOID_RANDOM, 200, 1000);
    for (csv, least) in [
        (RANDOM, 10),
        (ANT_RANDOM, 2),
        (ANT_OPTIONS, 10),
        (HUMANOID_RANDOM, 5),
    ] {
        let resets = csv.lines().filter(|l| l.starts_with("reset")).count();
        assert!(resets > least, "only {resets} episodes");
    }
}

#[test]
fn ant_options_match_python() {
    let options = [
        ("ctrl_cost_weight", "0.1"),
        ("contact_cost_weight", "0.001"),
        ("healthy_z_range", "0.3,0.8"),
        ("contact_force_range", "(-0.5, 0.5)"),
        ("exclude_current_positions_from_observation", "false"),
    ];
    for id in ["mo-ant-v5", "mo-ant-2obj-v5"] {
        replay::<Ant>(id, ANT, &options, ANT_OPTIONS);
    }
}

#[test]
fn options_match_python_over_a_truncated_episode() {
    let options = [
        ("terminate_when_unhealthy", "false"),
        ("ctrl_cost_weight", "0.002"),
        ("healthy_reward", "0.5"),
        ("reset_noise_scale", "0.1"),
        ("exclude_current_positions_from_observation", "false"),
    ];
    for id in ["mo-hopper-v5", "mo-hopper-2obj-v5"] {
        replay::<Hopper>(id, HOPPER, &options, OPTIONS);
    }
}

#[test]
fn swimmer_matches_python_over_truncated_episodes() {
    // The swimmer never terminates: each recording is one episode cut at 1000.
    replay::<Swimmer>("mo-swimmer-v5", SWIMMER, &[], SWIMMER_RANDOM);
    let options = [
        ("ctrl_cost_weight", "0.01"),
        ("reset_noise_scale", "0.5"),
        ("exclude_current_positions_from_observation", "false"),
        ("frame_skip", "2"),
    ];
    replay::<Swimmer>("mo-swimmer-v5", SWIMMER, &options, SWIMMER_OPTIONS);
}

#[test]
fn humanoid_options_match_python() {
    let options = [
        ("terminate_when_unhealthy", "false"),
        ("ctrl_cost_weight", "0.2"),
        ("contact_cost_weight", "1e-6"),
        ("contact_cost_range", "(0.01, 0.5)"),
        ("healthy_reward", "2.0"),
        ("healthy_z_range", "(0.9, 2.1)"),
        ("reset_noise_scale", "0.05"),
        ("exclude_current_positions_from_observation", "false"),
        ("include_cinert_in_observation", "false"),
        ("include_cvel_in_observation", "false"),
    ];
    // Recorded with max_episode_steps=100: a truncation at step 100, then a fresh episode.
    replay_steps::<Humanoid>(
        "mo-humanoid-v5",
        HUMANOID,
        &options,
        HUMANOID_OPTIONS,
        150,
        100,
    );
    let resets = HUMANOID_OPTIONS
        .lines()
        .filter(|l| l.starts_with("reset"))
        .count();
    assert_eq!(resets, 2);
    // The contact cost range must clip on both sides, or the clip is untested
    // (counted by the script from Python's `info["reward_contact"]`).
    let counts = stats_row(HUMANOID_OPTIONS, "# contact_cost");
    let count = |k: usize| counts[k].trim().parse::<usize>().unwrap();
    assert!(count(0) > 0 && count(1) > 0 && count(2) > 0, "{counts:?}");
}

fn stats_row<'a>(csv: &'a str, kind: &str) -> Vec<&'a str> {
    let line = csv
        .lines()
        .find(|l| l.split(',').next() == Some(kind))
        .unwrap_or_else(|| panic!("no {kind} row"));
    line.split(',').skip(1).collect()
}

/// Mean and std over `n` resets of `env` (seeded once), per state coordinate.
fn reset_moments<E: Native>(env: &mut E, n: usize, seed: u64) -> (Vec<f64>, Vec<f64>) {
    let mut obs = vec![0.0; env.spec().obs_dim()];
    env.reset(Some(seed), &mut obs).unwrap();
    let dim = {
        let (q, v) = env.state();
        q.len() + v.len()
    };
    let (mut sum, mut sum_sq) = (vec![0.0; dim], vec![0.0; dim]);
    for _ in 0..n {
        env.reset(None, &mut obs).unwrap();
        let (q, v) = env.state();
        for (k, &x) in q.iter().chain(v).enumerate() {
            sum[k] += x;
            sum_sq[k] += x * x;
        }
    }
    let mean: Vec<f64> = sum.iter().map(|s| s / n as f64).collect();
    let std = sum_sq
        .iter()
        .zip(&mean)
        .map(|(s, m)| (s / n as f64 - m * m).sqrt())
        .collect();
    (mean, std)
}

/// Checks the native reset moments against the closed form (`init`, per-
/// coordinate σ and the std's standard error factor) and Python's sample,
/// within 5 standard errors (√2 wider for the difference of two samples).
fn check_moments(
    name: &str,
    (mean, std): (&[f64], &[f64]),
    init: &[f64],
    sigma: &[f64],
    std_se_factor: &[f64],
    csv: &str,
) {
    let n: usize = stats_row(csv, "count")[0].parse().unwrap();
    let py_mean = numbers(&stats_row(csv, "mean"));
    let py_std = numbers(&stats_row(csv, "std"));
    assert_eq!(py_mean.len(), mean.len());
    let root_n = (n as f64).sqrt();
    let sqrt2 = 2f64.sqrt();
    for k in 0..mean.len() {
        let se_mean = sigma[k] / root_n;
        let se_std = std_se_factor[k] * sigma[k] / root_n;
        let (m, s) = (mean[k], std[k]);
        assert!(
            (m - init[k]).abs() < 5.0 * se_mean,
            "{name} {k}: mean {m} vs {}",
            init[k]
        );
        assert!(
            (s - sigma[k]).abs() < 5.0 * se_std,
            "{name} {k}: std {s} vs {}",
            sigma[k]
        );
        assert!(
            (m - py_mean[k]).abs() < 5.0 * sqrt2 * se_mean,
            "{name} {k}: mean {m} vs Python {}",
            py_mean[k]
        );
        assert!(
            (s - py_std[k]).abs() < 5.0 * sqrt2 * se_std,
            "{name} {k}: std {s} vs Python {}",
            py_std[k]
        );
    }
}

// Standard error of a sample std, in units of σ/√n: √((κ − 1)/4) for
// kurtosis κ, 9/5 for a uniform (0.447), 3 for a normal (0.707).
const UNIFORM_STD_SE: f64 = 0.447;
const NORMAL_STD_SE: f64 = 0.707;

#[test]
fn reset_distribution_matches_python_and_the_closed_form() {
    // Hopper: U(init − s, init + s) for qpos and qvel, s = 5e-3, σ = s/√3;
    // init_qpos = [0, 1.25, 0, 0, 0, 0], init_qvel = 0.
    let n: usize = stats_row(RESETS, "count")[0].parse().unwrap();
    let mut hopper = Hopper::from_options("mo-hopper-v5", true, EnvOptions::new()).unwrap();
    let (mean, std) = reset_moments(&mut hopper, n, 3);
    let mut init = vec![0.0; 12];
    init[1] = 1.25;
    check_moments(
        "hopper",
        (&mean, &std),
        &init,
        &[5e-3 / 3f64.sqrt(); 12],
        &[UNIFORM_STD_SE; 12],
        RESETS,
    );

    // Ant: qpos U(init − s, init + s), s = 0.1; qvel init + s·N(0, 1).
    // init_qpos = [0, 0, 0.75, 1, 0, 0, 0, 0 × 8] (the torso's free joint).
    let n: usize = stats_row(ANT_RESETS, "count")[0].parse().unwrap();
    let mut ant = Ant::from_options("mo-ant-v5", true, EnvOptions::new()).unwrap();
    let (mean, std) = reset_moments(&mut ant, n, 6);
    let mut init = vec![0.0; 29];
    (init[2], init[3]) = (0.75, 1.0);
    let sigma: Vec<f64> = (0..29)
        .map(|k| if k < 15 { 0.1 / 3f64.sqrt() } else { 0.1 })
        .collect();
    let se: Vec<f64> = (0..29)
        .map(|k| {
            if k < 15 {
                UNIFORM_STD_SE
            } else {
                NORMAL_STD_SE
            }
        })
        .collect();
    check_moments("ant", (&mean, &std), &init, &sigma, &se, ANT_RESETS);

    // Humanoid: U(init − s, init + s) for qpos and qvel, s = 1e-2;
    // init_qpos = [0, 0, 1.4, 1, 0, 0, 0, 0 × 17] (the torso's free joint).
    let n: usize = stats_row(HUMANOID_RESETS, "count")[0].parse().unwrap();
    let mut humanoid = Humanoid::from_options("mo-humanoid-v5", EnvOptions::new()).unwrap();
    let (mean, std) = reset_moments(&mut humanoid, n, 9);
    let mut init = vec![0.0; 47];
    (init[2], init[3]) = (1.4, 1.0);
    check_moments(
        "humanoid",
        (&mean, &std),
        &init,
        &[1e-2 / 3f64.sqrt(); 47],
        &[UNIFORM_STD_SE; 47],
        HUMANOID_RESETS,
    );

    // Swimmer: U(init − s, init + s) for qpos and qvel, s = 0.1; init = 0.
    let n: usize = stats_row(SWIMMER_RESETS, "count")[0].parse().unwrap();
    let mut swimmer = Swimmer::from_options("mo-swimmer-v5", EnvOptions::new()).unwrap();
    let (mean, std) = reset_moments(&mut swimmer, n, 12);
    check_moments(
        "swimmer",
        (&mean, &std),
        &[0.0; 10],
        &[0.1 / 3f64.sqrt(); 10],
        &[UNIFORM_STD_SE; 10],
        SWIMMER_RESETS,
    );
}

#[test]
fn plain_ids_are_native_and_gym_ids_python() {
    for (id, obs_dim, actions, dim, objectives) in [
        (
            "mo-hopper-v5",
            11,
            3,
            3,
            vec!["forward", "height", "energy"],
        ),
        ("mo-hopper-2obj-v5", 11, 3, 2, vec!["forward", "height"]),
        (
            "mo-ant-v5",
            105,
            8,
            3,
            vec!["x_velocity", "y_velocity", "energy"],
        ),
        (
            "mo-ant-2obj-v5",
            105,
            8,
            2,
            vec!["x_velocity", "y_velocity"],
        ),
        ("mo-humanoid-v5", 348, 17, 2, vec!["forward", "energy"]),
    ] {
        assert_eq!(registry::python_id(id), None, "{id} is native");
        assert_eq!(
            registry::python_id(&format!("gym:{id}")),
            Some(id),
            "gym:{id} is Python"
        );
        let env = make(id, EnvOptions::new()).unwrap();
        let s = env.spec();
        assert_eq!(s.obs_dim(), obs_dim);
        assert_eq!(s.reward_dim(), dim);
        assert_eq!(s.objectives, objectives);
        assert_eq!(s.action_space.len(), actions);
        assert_eq!(s.max_episode_steps, Some(1000));
        // The bridge's metadata for these ids (the paper's App. I).
        assert_eq!(s.ref_point, vec![-100.0; dim]);
        assert_eq!(s.gamma, 0.99);
        assert!(s.clips_actions);
    }
    // Swimmer is not in the paper's table: the bridge's defaults for an
    // unlisted id with unbounded rewards (reference point 0, γ 1).
    assert_eq!(registry::python_id("mo-swimmer-v5"), None);
    let env = make("mo-swimmer-v5", EnvOptions::new()).unwrap();
    let s = env.spec();
    assert_eq!(
        (s.obs_dim(), s.reward_dim(), s.action_space.len()),
        (8, 2, 2)
    );
    assert_eq!(s.objectives, vec!["forward", "energy"]);
    assert_eq!((s.ref_point.clone(), s.gamma), (vec![0.0; 2], 1.0));
    assert_eq!(s.max_episode_steps, Some(1000));
}

#[test]
fn bad_options_and_actions_are_errors_that_say_why() {
    let bad = |options: EnvOptions| match make("mo-hopper-v5", options) {
        Err(EnvError::BadOption { message, .. }) => message,
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted"),
    };
    assert!(bad(EnvOptions::new().with("xml_file", "x.xml")).contains("unknown option 'xml_file'"));
    assert!(bad(EnvOptions::new().with("healthy_z_range", "0.7")).contains("healthy_z_range"));
    assert!(bad(EnvOptions::new().with("frame_skip", "0")).contains("frame_skip"));
    // Humanoid has one id, no `cost_objective` (MO-Gymnasium's has none).
    let bad_humanoid = |options: EnvOptions| match make("mo-humanoid-v5", options) {
        Err(EnvError::BadOption { message, .. }) => message,
        Err(e) => panic!("wrong error {e}"),
        Ok(_) => panic!("accepted"),
    };
    let unknown = bad_humanoid(EnvOptions::new().with("cost_objective", "false"));
    assert!(
        unknown.contains("unknown option 'cost_objective'"),
        "{unknown}"
    );
    let range = bad_humanoid(EnvOptions::new().with("contact_cost_range", "10"));
    assert!(range.contains("contact_cost_range"), "{range}");
    let ranged = make(
        "mo-hopper-v5",
        EnvOptions::new().with("healthy_z_range", "(0.5, inf)"),
    );
    assert!(ranged.is_ok());

    let mut env = make("mo-hopper-2obj-v5", EnvOptions::new()).unwrap();
    let (mut obs, mut reward) = (vec![0.0; 11], vec![0.0; 2]);
    let before_reset = env.step(Action::Continuous(&[0.0; 3]), &mut obs, &mut reward);
    assert!(matches!(before_reset, Err(EnvError::NeedsReset { .. })));
    env.reset(Some(0), &mut obs).unwrap();
    for action in [&[0.0, 0.0][..], &[f64::NAN, 0.0, 0.0]] {
        let e = env.step(Action::Continuous(action), &mut obs, &mut reward);
        assert!(matches!(e, Err(EnvError::BadAction { .. })), "{action:?}");
    }
}

/// `.venv-mujoco/lib/python3.*/site-packages/gymnasium/envs/mujoco/assets/NAME`.
fn wheel_asset(name: &str) -> PathBuf {
    let root = Path::new(env!("CARGO_MANIFEST_DIR")).join("../.venv-mujoco/lib");
    let entries = std::fs::read_dir(&root).unwrap_or_else(|e| {
        panic!(
            "{}: {e}; run `bash scripts/setup-mujoco.sh` (this build links its MuJoCo)",
            root.display()
        )
    });
    entries
        .filter_map(Result::ok)
        .map(|d| {
            d.path()
                .join("site-packages/gymnasium/envs/mujoco/assets")
                .join(name)
        })
        .find(|p| p.is_file())
        .unwrap_or_else(|| panic!("no gymnasium {name} under {}", root.display()))
}

#[test]
fn the_models_are_the_gymnasium_wheels() {
    for name in ["hopper.xml", "ant.xml", "humanoid.xml", "swimmer.xml"] {
        let ours = Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("src/env/mujoco/assets")
            .join(name);
        let wheel = wheel_asset(name);
        assert_eq!(
            std::fs::read(&ours).unwrap(),
            std::fs::read(&wheel).unwrap(),
            "{} differs from {}",
            ours.display(),
            wheel.display()
        );
    }
}
