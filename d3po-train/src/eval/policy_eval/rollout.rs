//! The evaluation loop and its report.

use std::sync::atomic::{AtomicBool, AtomicUsize, Ordering};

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
    let plan = Plan::new(env.spec(), prefs, episodes_per_pref, protocol)?;
    let mut results = Vec::with_capacity(plan.prefs.len());
    for i in 0..plan.prefs.len() {
        results.push(plan.rollout(env.as_mut(), policy, i, stop)?);
    }
    plan.report(results)
}

/// [`evaluate_until`] on `threads` threads, each with its own env (from
/// `make_env`) and its own copy of `policy`, taking preferences in turn. A
/// preference's episodes stay together on one thread and the results are
/// gathered by preference index, so the report is the same bits for any
/// thread count (and the same as [`evaluate_until`]'s).
pub fn evaluate_threads<F, P>(
    make_env: F,
    policy: &P,
    prefs: &[Vec<f64>],
    episodes_per_pref: usize,
    protocol: &Protocol,
    threads: usize,
    stop: &(dyn Fn() -> bool + Sync),
) -> anyhow::Result<EvalReport>
where
    F: Fn() -> anyhow::Result<Box<dyn MoEnv>> + Sync,
    P: PreferencePolicy + Clone + Send + Sync,
{
    let first = make_env().context("creating the environment")?;
    let plan = Plan::new(first.spec(), prefs, episodes_per_pref, protocol)?;
    let threads = threads.clamp(1, plan.prefs.len());
    let next = AtomicUsize::new(0);
    let failed = AtomicBool::new(false);
    // A worker stops taking preferences once any has failed or `stop` says so.
    let halt = || failed.load(Ordering::Relaxed) || stop();
    let work = |env: Option<Box<dyn MoEnv>>| -> Vec<(usize, anyhow::Result<Episodes>)> {
        let mut out = Vec::new();
        let mut env = match env.map(Ok).unwrap_or_else(&make_env) {
            Ok(env) => env,
            Err(e) => {
                failed.store(true, Ordering::Relaxed);
                return vec![(0, Err(e.context("creating the environment")))];
            }
        };
        let mut policy = policy.clone();
        loop {
            let i = next.fetch_add(1, Ordering::Relaxed);
            if i >= plan.prefs.len() {
                return out;
            }
            let r = plan.rollout(env.as_mut(), &mut policy, i, &halt);
            let stop_here = r.is_err();
            out.push((i, r));
            if stop_here {
                failed.store(true, Ordering::Relaxed);
                return out;
            }
        }
    };
    let mut gathered: Vec<(usize, anyhow::Result<Episodes>)> = std::thread::scope(|scope| {
        let handles: Vec<_> = (1..threads).map(|_| scope.spawn(|| work(None))).collect();
        let mut all = work(Some(first));
        for h in handles {
            match h.join() {
                Ok(part) => all.extend(part),
                Err(_) => all.push((0, Err(anyhow::anyhow!("an evaluation thread panicked")))),
            }
        }
        all
    });
    gathered.sort_by_key(|(i, _)| *i);
    // The first real failure by preference index; the other threads only
    // stopped because of it (or because `stop` asked them to).
    let mut results = Vec::with_capacity(plan.prefs.len());
    let mut stopped = None;
    for (_, r) in gathered {
        match r {
            Ok(episodes) => results.push(episodes),
            Err(e) if e.is::<EvaluationStopped>() => {
                stopped.get_or_insert(e);
            }
            Err(e) => return Err(e),
        }
    }
    if let Some(e) = stopped {
        return Err(e);
    }
    plan.report(results)
}

/// The mean return of one preference's episodes and how many of them the
/// step cap cut.
struct Episodes {
    mean: Vec<f64>,
    cut: usize,
}

/// What every episode of an evaluation shares: the checked settings.
struct Plan<'p> {
    spec: EnvSpec,
    protocol: &'p Protocol,
    prefs: Vec<Vec<f64>>,
    episodes_per_pref: usize,
    gamma: f64,
    ref_point: Vec<f64>,
    cap: usize,
}

impl<'p> Plan<'p> {
    fn new(
        spec: &EnvSpec,
        prefs: &[Vec<f64>],
        episodes_per_pref: usize,
        protocol: &'p Protocol,
    ) -> anyhow::Result<Self> {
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
        Ok(Plan {
            prefs: normalise_preferences(prefs, dim)?,
            cap: step_cap(protocol, spec),
            spec: spec.clone(),
            protocol,
            episodes_per_pref,
            gamma,
            ref_point,
        })
    }

    /// The episodes of preference `i`, in order: returns `Σₜ γᵗ rₜ / K`
    /// summed step by step.
    fn rollout<P: PreferencePolicy + ?Sized>(
        &self,
        env: &mut dyn MoEnv,
        policy: &mut P,
        i: usize,
        stop: &dyn Fn() -> bool,
    ) -> anyhow::Result<Episodes> {
        let (spec, pref, k_total) = (&self.spec, &self.prefs[i], self.episodes_per_pref);
        let dim = spec.reward_dim();
        let mut obs = vec![0.0; spec.obs_dim()];
        let mut reward = vec![0.0; dim];
        let mut action = vec![0.0; spec.action_space.len()];
        let mut mean = vec![0.0; dim];
        let mut cut = 0;
        for k in 0..k_total {
            let seed = episode_seed(self.protocol.seed, i, k, k_total);
            env.reset(Some(seed), &mut obs)
                .with_context(|| format!("reset (preference {i}, episode {k}, seed {seed})"))?;
            let mut discount = 1.0;
            let mut ended = false;
            for _ in 0..self.cap {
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
                    *m += discount * r / k_total as f64;
                }
                discount *= self.gamma;
                if info.done() {
                    ended = true;
                    break;
                }
            }
            cut += usize::from(!ended);
        }
        Ok(Episodes { mean, cut })
    }

    /// The front, its metrics and the report, from every preference's
    /// episodes in index order.
    fn report(self, results: Vec<Episodes>) -> anyhow::Result<EvalReport> {
        let cut = results.iter().map(|r| r.cut).sum();
        let returns: Vec<Vec<f64>> = results.into_iter().map(|r| r.mean).collect();
        let protocol = self.protocol;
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
        let metrics = front_metrics(&front, &self.ref_point, protocol.eu_weights, &protocol.hv)?;
        let eu_conditioned = conditioned_utility(&self.prefs, &returns)?;
        let k_total = self.episodes_per_pref;
        Ok(EvalReport {
            protocol: protocol.clone(),
            env_id: self.spec.id.clone(),
            gamma: self.gamma,
            preference_set: None,
            preferences: self.prefs,
            episodes_per_preference: k_total,
            episode_seed_rule: format!(
                "seed(i, k) = {} + i·{k_total} + k (wrapping u64)",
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
