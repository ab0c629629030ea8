//! The evaluation loop and its report.

use anyhow::{Context, bail, ensure};
use serde::{Deserialize, Serialize};

use super::{PreferencePolicy, Protocol};
use crate::env::{Action, ActionSpace, EnvSpec, MoEnv};
use crate::eval::crowding::crowding_cut;
use crate::eval::pareto::non_dominated_indices;
use crate::eval::summary::{FrontMetrics, front_metrics};
use crate::eval::utility::conditioned_utility;
use crate::eval::weights::PreferenceSet;

/// Step cap when neither the protocol nor the env sets one.
const FALLBACK_STEP_CAP: usize = 100_000;

/// The most steps an episode of `spec` gets under `protocol`.
pub fn step_cap(protocol: &Protocol, spec: &EnvSpec) -> usize {
    protocol
        .max_episode_steps
        .or(spec.max_episode_steps)
        .unwrap_or(FALLBACK_STEP_CAP)
}

/// [`evaluate_until`] gave up because its caller asked it to stop.
#[derive(Debug)]
pub struct EvaluationStopped;

impl std::fmt::Display for EvaluationStopped {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str("evaluation stopped on request")
    }
}

impl std::error::Error for EvaluationStopped {}

/// Everything an evaluation produced, with the settings needed to repeat it.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct EvalReport {
    /// The protocol followed (γ, ref point and EU weights as configured).
    pub protocol: Protocol,
    /// Environment id.
    pub env_id: String,
    /// Discount actually applied to the returns (1 = undiscounted).
    pub gamma: f64,
    /// The named preference set, when the protocol generated it.
    pub preference_set: Option<PreferenceSet>,
    /// The preferences evaluated (normalised to sum 1).
    pub preferences: Vec<Vec<f64>>,
    /// Episodes per preference.
    pub episodes_per_preference: usize,
    /// How the seed of episode `k` of preference `i` was derived.
    pub episode_seed_rule: String,
    /// Mean (over episodes) vector return of each preference.
    pub returns: Vec<Vec<f64>>,
    /// Indices into `preferences`/`returns` of the front's points.
    pub front_indices: Vec<usize>,
    /// The front (Pareto-filtered, then crowding-cut if the protocol says so).
    pub front: Vec<Vec<f64>>,
    /// Points the crowding-distance cut removed.
    pub removed_by_crowding_cut: usize,
    /// HV, morl-baselines EU, both sparsities, cardinality.
    pub metrics: FrontMetrics,
    /// The paper's EU (App. B): mean of ωᵢ·Gᵢ over the evaluated preferences.
    pub eu_conditioned: f64,
    /// Episodes that hit the step cap without ending.
    pub episodes_cut_by_step_cap: usize,
}

/// Seed of episode `k` of preference `i` with `k_total` episodes each:
/// `base + i·k_total + k` (wrapping), so every episode of an evaluation has
/// its own seed and a run can be repeated episode by episode.
pub fn episode_seed(base: u64, i: usize, k: usize, k_total: usize) -> u64 {
    base.wrapping_add((i as u64).wrapping_mul(k_total as u64))
        .wrapping_add(k as u64)
}

/// Evaluates with the protocol's own preference set and episode count.
pub fn evaluate_protocol<F, P>(
    make_env: F,
    policy: &mut P,
    protocol: &Protocol,
) -> anyhow::Result<EvalReport>
where
    F: FnMut() -> anyhow::Result<Box<dyn MoEnv>>,
    P: PreferencePolicy + ?Sized,
{
    let mut make_env = make_env;
    let env = make_env()?;
    let set = protocol.default_preferences();
    let prefs = set.generate(env.spec().reward_dim())?;
    drop(env);
    let mut report = evaluate(
        make_env,
        policy,
        &prefs,
        protocol.default_episodes(),
        protocol,
    )?;
    report.preference_set = Some(set);
    Ok(report)
}

/// Runs `episodes_per_pref` deterministic episodes for each preference and
/// reports the front and its metrics.
///
/// `make_env` is called once; every episode starts with
/// `reset(Some(episode_seed(protocol.seed, i, k, K)))`, so results do not
/// depend on the order of episodes. Returns are `Σₜ γᵗ rₜ` with γ from the
/// protocol (or the env), averaged over the K episodes of a preference. A
/// preference must have the env's reward dimension, finite non-negative
/// entries and a positive sum; it is normalised to sum 1.
pub fn evaluate<F, P>(
    make_env: F,
    policy: &mut P,
    prefs: &[Vec<f64>],
    episodes_per_pref: usize,
    protocol: &Protocol,
) -> anyhow::Result<EvalReport>
where
    F: FnMut() -> anyhow::Result<Box<dyn MoEnv>>,
    P: PreferencePolicy + ?Sized,
{
    evaluate_until(
        make_env,
        policy,
        prefs,
        episodes_per_pref,
        protocol,
        &|| false,
    )
}

/// [`evaluate`], giving up with [`EvaluationStopped`] once `stop()` is true
/// (asked before every step: an evaluation may run for minutes, and Ctrl-C
/// during training must not wait for it).
pub fn evaluate_until<F, P>(
    mut make_env: F,
    policy: &mut P,
    prefs: &[Vec<f64>],
    episodes_per_pref: usize,
    protocol: &Protocol,
    stop: &dyn Fn() -> bool,
) -> anyhow::Result<EvalReport>
where
    F: FnMut() -> anyhow::Result<Box<dyn MoEnv>>,
    P: PreferencePolicy + ?Sized,
{
    let mut env = make_env().context("creating the environment")?;
    let spec = env.spec().clone();
    let dim = spec.reward_dim();
    ensure!(!prefs.is_empty(), "no preferences to evaluate");
    ensure!(
        episodes_per_pref > 0,
        "episodes per preference must be at least 1"
    );
    let gamma = protocol.gamma.unwrap_or(spec.gamma);
    ensure!(
        gamma.is_finite() && (0.0..=1.0).contains(&gamma),
        "discount γ = {gamma} is outside [0, 1]"
    );
    let ref_point = protocol
        .ref_point
        .clone()
        .unwrap_or_else(|| spec.ref_point.clone());
    let prefs = normalise_preferences(prefs, dim)?;
    let cap = step_cap(protocol, &spec);

    let mut obs = vec![0.0; spec.obs_dim()];
    let mut reward = vec![0.0; dim];
    let mut action = vec![0.0; spec.action_space.len()];
    let mut returns = Vec::with_capacity(prefs.len());
    let mut cut = 0;
    for (i, pref) in prefs.iter().enumerate() {
        let mut mean = vec![0.0; dim];
        for k in 0..episodes_per_pref {
            let seed = episode_seed(protocol.seed, i, k, episodes_per_pref);
            env.reset(Some(seed), &mut obs)
                .with_context(|| format!("reset (preference {i}, episode {k}, seed {seed})"))?;
            let mut discount = 1.0;
            let mut ended = false;
            for _ in 0..cap {
                if stop() {
                    return Err(EvaluationStopped.into());
                }
                policy.act(&obs, pref, &mut action)?;
                let info = match spec.action_space {
                    ActionSpace::Discrete { n } => {
                        let a = discrete_index(action[0], n)?;
                        env.step(Action::Discrete(a), &mut obs, &mut reward)?
                    }
                    ActionSpace::Box(_) => {
                        env.step(Action::Continuous(&action), &mut obs, &mut reward)?
                    }
                };
                for (m, r) in mean.iter_mut().zip(&reward) {
                    *m += discount * r / episodes_per_pref as f64;
                }
                discount *= gamma;
                if info.done() {
                    ended = true;
                    break;
                }
            }
            cut += usize::from(!ended);
        }
        returns.push(mean);
    }

    let pareto = non_dominated_indices(&returns)?;
    let kept = match protocol.max_front_points {
        Some(max) => {
            let points: Vec<&[f64]> = pareto.iter().map(|&i| returns[i].as_slice()).collect();
            crowding_cut(&points, max)?
                .into_iter()
                .map(|j| pareto[j])
                .collect()
        }
        None => pareto.clone(),
    };
    let front: Vec<Vec<f64>> = kept.iter().map(|&i| returns[i].clone()).collect();
    let metrics = front_metrics(&front, &ref_point, protocol.eu_weights, &protocol.hv)?;
    let eu_conditioned = conditioned_utility(&prefs, &returns)?;
    Ok(EvalReport {
        protocol: protocol.clone(),
        env_id: spec.id.clone(),
        gamma,
        preference_set: None,
        preferences: prefs,
        episodes_per_preference: episodes_per_pref,
        episode_seed_rule: format!(
            "seed(i, k) = {} + i·{episodes_per_pref} + k (wrapping u64)",
            protocol.seed
        ),
        returns,
        removed_by_crowding_cut: pareto.len() - kept.len(),
        front_indices: kept,
        front,
        metrics,
        eu_conditioned,
        episodes_cut_by_step_cap: cut,
    })
}

fn normalise_preferences(prefs: &[Vec<f64>], dim: usize) -> anyhow::Result<Vec<Vec<f64>>> {
    prefs
        .iter()
        .enumerate()
        .map(|(i, w)| {
            ensure!(
                w.len() == dim,
                "preference {i} has {} values, the env has {dim} objectives",
                w.len()
            );
            ensure!(
                w.iter().all(|x| x.is_finite() && *x >= 0.0),
                "preference {i} has a negative or non-finite value"
            );
            let sum: f64 = w.iter().sum();
            ensure!(sum > 0.0, "preference {i} sums to 0");
            Ok(w.iter().map(|x| x / sum).collect())
        })
        .collect()
}

/// The discrete action a policy wrote into slot 0.
fn discrete_index(value: f64, n: usize) -> anyhow::Result<usize> {
    if !(value.is_finite() && value >= 0.0 && value.fract() == 0.0 && value < n as f64) {
        bail!("policy chose discrete action {value}, expected an integer in 0..{n}");
    }
    Ok(value as usize)
}
