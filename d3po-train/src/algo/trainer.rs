//! A whole training run (Algorithm 1's outer loop): vector-env rollouts with
//! one ω per env, normalisation, updates, periodic evaluation of the exported
//! model, and the run directory.
//!
//! Determinism: everything random draws from one ChaCha8 stream seeded by
//! `seed` (envs are reset with `seed + i`), and the maths is single-threaded,
//! so a seed and a config reproduce the metrics log exactly on one machine.
//! [`Trainer::set_threads`] steps native envs and evaluation episodes on
//! worker threads without changing a bit: each env and each preference's
//! episodes are computed alone, and their results gathered in index order.

use super::agent::{Actor, Critic, Head};
use super::buffer::Rollout;
pub use super::checkpoint::{BestEval, CHECKPOINT_FORMAT, Checkpoint};
use super::config::{ActionSquash, Config};
use super::export;
use super::normalize::{RewardNormalizer, RunningMeanStd};
use super::rows::Rows;
use super::update::{Learner, UpdateStats};
use crate::env::{ActionSpace, BatchActions, EnvOptions, EnvSpec, VectorEnv, make};
use crate::eval::MetricError;
use crate::eval::policy_eval::{
    EvalReport, EvaluationStopped, Protocol, evaluate_threads, step_cap,
};
use crate::eval::weights::PreferenceSet;
use crate::nn::MlpCache;
use anyhow::{Context, ensure};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use rand_distr::{Distribution, Gamma};
use serde::Serialize;
use std::time::Instant;

/// What to train on, for how long.
#[derive(Clone, Debug)]
pub struct RunSpec {
    pub env_id: String,
    pub env_options: EnvOptions,
    pub total_steps: u64,
    pub seed: u64,
}

/// One line of the metrics log (JSON lines).
#[derive(Clone, Debug, Serialize)]
pub struct LogLine {
    pub update: u64,
    pub steps: u64,
    pub seconds: f64,
    pub steps_per_second: f64,
    pub rollout_seconds: f64,
    pub update_seconds: f64,
    pub episodes: u64,
    /// Mean undiscounted return per objective of the episodes finished in this rollout.
    pub episode_return: Option<Vec<f64>>,
    #[serde(flatten)]
    pub stats: UpdateStats,
    pub eval_hv: Option<f64>,
    pub eval_eu: Option<f64>,
}

/// The state of a run between updates.
pub struct Trainer {
    pub cfg: Config,
    pub run: RunSpec,
    pub spec: EnvSpec,
    pub learner: Learner,
    pub obs_rms: RunningMeanStd,
    venv: VectorEnv,
    pub(super) rewards: RewardNormalizer,
    rng: ChaCha8Rng,
    /// Current ω, one row per env.
    pub(super) omega: Rows,
    roll: Rollout,
    actor_cache: MlpCache,
    critic_cache: MlpCache,
    pub steps: u64,
    pub updates: u64,
    pub episodes: u64,
    /// The best evaluation so far, kept by the caller that evaluates (the
    /// CLI) and saved in the checkpoint.
    pub best: Option<BestEval>,
    started: Instant,
    /// Steps already done when this process started (non-zero after a resume).
    start_steps: u64,
    rollout_seconds: f64,
    update_seconds: f64,
    /// Threads for env steps and evaluation episodes.
    threads: usize,
}

impl Trainer {
    pub fn new(cfg: Config, run: RunSpec) -> anyhow::Result<Self> {
        cfg.validate()?;
        let mut venv = VectorEnv::make(&run.env_id, &run.env_options, cfg.num_envs, cfg.gamma)?;
        let spec = venv.spec().clone();
        let (obs_dim, d) = (spec.obs_dim(), spec.reward_dim());
        ensure!(d >= 1, "{} has no objectives", spec.id);
        let head = match &spec.action_space {
            ActionSpace::Box(b) => Head::Gaussian { dim: b.dim() },
            ActionSpace::Discrete { n } => Head::Categorical { n: *n },
        };
        let mut rng = ChaCha8Rng::seed_from_u64(run.seed);
        let input = obs_dim + d;
        let action_width = match head {
            Head::Gaussian { dim } => dim,
            Head::Categorical { .. } => 1,
        };
        cfg.check_memory(obs_dim, d, action_width)?;
        check_eval_work(&cfg, &spec)?;
        let actor = Actor::new(input, &cfg.hidden, head, cfg.log_std_init as f32, &mut rng)?;
        let critic = Critic::new(input, &cfg.hidden, d, &mut rng)?;
        let roll = Rollout::new(
            cfg.rollout_steps,
            cfg.num_envs,
            d,
            input,
            actor.action_width(),
        );
        let learner = Learner::new(actor, critic, cfg.lr);
        let mut omega = Rows::zeros(cfg.num_envs, d);
        for w in omega.iter_mut() {
            sample_preference(cfg.pref_concentration, &mut rng, w)?;
        }
        venv.reset(Some(run.seed))?;
        Ok(Self {
            rewards: RewardNormalizer::new(
                cfg.reward_norm,
                cfg.reward_scope,
                d,
                cfg.num_envs,
                cfg.gamma,
                cfg.clip_norm,
            ),
            obs_rms: RunningMeanStd::new(obs_dim),
            cfg,
            run,
            spec,
            learner,
            venv,
            rng,
            omega,
            roll,
            actor_cache: MlpCache::default(),
            critic_cache: MlpCache::default(),
            steps: 0,
            updates: 0,
            episodes: 0,
            best: None,
            started: Instant::now(),
            start_steps: 0,
            rollout_seconds: 0.0,
            update_seconds: 0.0,
            threads: 1,
        })
    }

    /// Steps the native envs and runs evaluation episodes on `threads`
    /// threads (1, the default: this thread only). Results do not depend on
    /// it; see the module docs.
    pub fn set_threads(&mut self, threads: usize) -> anyhow::Result<()> {
        ensure!(threads >= 1, "threads must be at least 1");
        self.venv.set_threads(threads)?;
        self.threads = threads;
        Ok(())
    }

    /// Threads for env steps and evaluation episodes.
    pub fn threads(&self) -> usize {
        self.threads
    }

    /// The network inputs, one row `[normalised obs, ω]` per row of raw
    /// observations `obs` (`rows × obs_dim`) and of `omega` (`rows × d`).
    fn inputs(&self, obs: &[f64], omega: &[f32]) -> Vec<f32> {
        let (od, d) = (self.spec.obs_dim(), self.spec.reward_dim());
        let mut norm = obs.to_vec();
        if self.cfg.norm_obs {
            self.obs_rms.normalize(&mut norm, self.cfg.clip_norm);
        }
        let mut x = Vec::with_capacity(obs.len() / od.max(1) * (od + d));
        for (o, w) in norm.chunks_exact(od).zip(omega.chunks_exact(d)) {
            x.extend(o.iter().map(|&v| v as f32));
            x.extend_from_slice(w);
        }
        x
    }

    /// Collects one rollout of `T × N` steps (Alg. 1 lines 5–14).
    fn collect(&mut self) -> anyhow::Result<Vec<Vec<f64>>> {
        let (n, d, t_max) = (
            self.cfg.num_envs,
            self.spec.reward_dim(),
            self.cfg.rollout_steps,
        );
        let aw = self.roll.actions.width();
        let mut finished = Vec::new();
        let mut actions64 = vec![0.0f64; n * aw];
        let mut actions_idx = vec![0usize; n];
        let mut logp = vec![0.0f32; n];
        for t in 0..t_max {
            // Observe (updating the running normaliser), act, evaluate.
            let obs = self.venv.obs().to_vec();
            if self.cfg.norm_obs {
                self.obs_rms.update(&obs, n);
            }
            let x = self.inputs(&obs, self.omega.as_slice());
            let out = self
                .learner
                .actor
                .forward(&x, n, &mut self.actor_cache)
                .to_vec();
            let rows = self.roll.step_rows(t);
            let actions = self.roll.actions.block_mut(rows.clone());
            self.learner
                .actor
                .sample(&out, &mut self.rng, actions, &mut logp);
            let values = self
                .learner
                .critic
                .mlp
                .forward(&x, n, &mut self.critic_cache);
            self.roll
                .values
                .block_mut(rows.clone())
                .copy_from_slice(values);
            self.roll.inputs.block_mut(rows.clone()).copy_from_slice(&x);
            self.roll
                .logp
                .block_mut(rows.clone())
                .copy_from_slice(&logp);
            self.roll
                .omega
                .block_mut(rows.clone())
                .copy_from_slice(self.omega.as_slice());

            // Step the envs: the sample as is (the env clips), or tanh-squashed
            // into the bounds; the rollout keeps the pre-squash sample.
            let actions = self.roll.actions.block(rows.clone());
            let batch = match self.learner.actor.head {
                Head::Gaussian { dim } => {
                    for (k, (a, &u)) in actions64.iter_mut().zip(actions.iter()).enumerate() {
                        *a = match (self.cfg.action_squash, &self.spec.action_space) {
                            (ActionSquash::Tanh, ActionSpace::Box(b)) => {
                                let (lo, hi) = (b.low[k % dim], b.high[k % dim]);
                                lo + 0.5 * ((u as f64).tanh() + 1.0) * (hi - lo)
                            }
                            _ => u as f64,
                        };
                    }
                    BatchActions::Continuous(&actions64)
                }
                Head::Categorical { .. } => {
                    actions_idx
                        .iter_mut()
                        .zip(actions.iter())
                        .for_each(|(a, &b)| *a = b as usize);
                    BatchActions::Discrete(&actions_idx)
                }
            };
            self.venv
                .step(batch)
                .context("stepping the training envs")?;
            self.steps += n as u64;
            let mut reward = self.venv.rewards().to_vec();
            if let Some(k) = reward.iter().position(|r| !r.is_finite()) {
                anyhow::bail!(
                    "{} returned a non-finite reward (env {}, objective {})",
                    self.spec.id,
                    k / d,
                    k % d
                );
            }
            for ep in self.venv.finished() {
                finished.push(ep.ret.to_vec());
            }
            let done: Vec<bool> = (0..n).map(|i| self.venv.done(i)).collect();
            self.rewards.apply(&mut reward, &done);
            self.roll
                .rewards
                .block_mut(rows.clone())
                .iter_mut()
                .zip(&reward)
                .for_each(|(r, &v)| *r = v as f32);

            // Bootstrap targets of envs whose episode ended now: 0 after a
            // terminal state, V(final obs, ω) after a truncation; then a new ω.
            for (i, &ended) in done.iter().enumerate() {
                let k = rows.start + i;
                self.roll.episode_end[k] = ended;
                if !ended {
                    continue;
                }
                if self.venv.terminated()[i] {
                    self.roll.next_values.row_mut(k).fill(0.0);
                } else if let Some(final_obs) = self.venv.final_obs(i) {
                    let x = self.inputs(final_obs, self.omega.row(i));
                    let v = self
                        .learner
                        .critic
                        .mlp
                        .forward(&x, 1, &mut self.critic_cache);
                    self.roll.next_values.row_mut(k).copy_from_slice(v);
                }
                sample_preference(
                    self.cfg.pref_concentration,
                    &mut self.rng,
                    self.omega.row_mut(i),
                )?;
                self.episodes += 1;
            }
        }
        // Targets of the still-running episodes: the same env's value one
        // step later, or V of the current observation after the last step.
        let obs = self.venv.obs().to_vec();
        let x = self.inputs(&obs, self.omega.as_slice());
        let last = self
            .learner
            .critic
            .mlp
            .forward(&x, n, &mut self.critic_cache)
            .to_vec();
        let last = Rows::from_flat(last, d);
        let roll = &mut self.roll;
        for k in 0..roll.len() {
            if roll.episode_end[k] {
                continue;
            }
            let target = if k + n < roll.len() {
                roll.values.row(k + n).to_vec()
            } else {
                last.row(k + n - roll.len()).to_vec()
            };
            roll.next_values.row_mut(k).copy_from_slice(&target);
        }
        Ok(finished)
    }

    /// One rollout and one update; returns the log line.
    pub fn iterate(&mut self) -> anyhow::Result<LogLine> {
        if self.cfg.lr_anneal && self.run.total_steps > 0 {
            let left = 1.0 - self.steps as f64 / self.run.total_steps as f64;
            self.learner.set_lr(self.cfg.lr * left.clamp(0.0, 1.0));
        }
        let t0 = Instant::now();
        let finished = self.collect()?;
        let t1 = Instant::now();
        let stats = self
            .learner
            .update(&mut self.roll, &self.cfg, &mut self.rng);
        let t2 = Instant::now();
        ensure!(
            [
                stats.minibatch_mean.value_loss,
                stats.minibatch_mean.policy_objective,
                stats.minibatch_mean.diversity_loss
            ]
            .iter()
            .all(|v| v.is_finite()),
            "training diverged at update {} (non-finite loss: value loss {}, policy objective {}, diversity {})",
            self.updates + 1,
            stats.minibatch_mean.value_loss,
            stats.minibatch_mean.policy_objective,
            stats.minibatch_mean.diversity_loss
        );
        self.check_state().map_err(|e| {
            anyhow::anyhow!("training diverged at update {}: {e}", self.updates + 1)
        })?;
        self.rollout_seconds += (t1 - t0).as_secs_f64();
        self.update_seconds += (t2 - t1).as_secs_f64();
        self.updates += 1;
        let seconds = self.started.elapsed().as_secs_f64();
        let d = self.spec.reward_dim();
        let episode_return = (!finished.is_empty()).then(|| {
            (0..d)
                .map(|j| finished.iter().map(|r| r[j]).sum::<f64>() / finished.len() as f64)
                .collect()
        });
        Ok(LogLine {
            update: self.updates,
            steps: self.steps,
            seconds,
            steps_per_second: (self.steps - self.start_steps) as f64 / seconds.max(1e-9),
            rollout_seconds: self.rollout_seconds,
            update_seconds: self.update_seconds,
            episodes: self.episodes,
            episode_return,
            stats,
            eval_hv: None,
            eval_eu: None,
        })
    }

    /// The state is one a checkpoint can hold and a resume accepts: every
    /// parameter, Adam moment and normaliser statistic finite — the checks
    /// [`Checkpoint::check_against`] applies when reading, here against the
    /// trainer's own shapes. Finite rewards can still overflow a running
    /// variance (rewards ×1e200); JSON would store the ∞ as `null`.
    fn check_state(&self) -> anyhow::Result<()> {
        let l = &self.learner;
        l.actor
            .mlp
            .check(l.actor.mlp.sizes())
            .map_err(|e| anyhow::anyhow!("actor.mlp.{e}"))?;
        l.critic
            .mlp
            .check(l.critic.mlp.sizes())
            .map_err(|e| anyhow::anyhow!("critic.mlp.{e}"))?;
        if let Some(i) = l.actor.log_std.iter().position(|x| !x.is_finite()) {
            anyhow::bail!("actor.log_std[{i}] = {} is not finite", l.actor.log_std[i]);
        }
        for (name, opt, len) in l.optimisers() {
            opt.check(len).map_err(|e| anyhow::anyhow!("{name}.{e}"))?;
        }
        self.obs_rms
            .check(self.obs_rms.mean.len())
            .map_err(|e| anyhow::anyhow!("obs_rms.{e}"))?;
        self.rewards
            .check_values()
            .map_err(|e| anyhow::anyhow!("rewards.{e}"))
    }

    /// The current actor as a d3po-infer model file.
    pub fn export(&self) -> anyhow::Result<Vec<u8>> {
        let rms = self.cfg.norm_obs.then_some(&self.obs_rms);
        export::encode(
            &self.learner.actor,
            rms,
            self.cfg.clip_norm,
            self.cfg.action_squash,
            &self.spec,
        )
    }

    /// Evaluates the exported model (what ships, run by d3po-infer) with
    /// `prefs` energy weights × `episodes` deterministic episodes under `protocol`.
    pub fn evaluate(
        &self,
        protocol: &Protocol,
        prefs: usize,
        episodes: usize,
    ) -> anyhow::Result<EvalReport> {
        self.evaluate_until(protocol, prefs, episodes, &|| false)
    }

    /// [`evaluate`](Self::evaluate), giving up with [`EvaluationStopped`]
    /// once `stop()` is true (asked while the weights are computed and
    /// before every step).
    pub fn evaluate_until(
        &self,
        protocol: &Protocol,
        prefs: usize,
        episodes: usize,
        stop: &(dyn Fn() -> bool + Sync),
    ) -> anyhow::Result<EvalReport> {
        let bytes = self.export()?;
        let mut storage = vec![0f32; bytes.len() / 4];
        let policy = d3po_infer::Policy::from_bytes_into(&bytes, &mut storage)
            .map_err(|e| anyhow::anyhow!("exported model: {e}"))?;
        let set = PreferenceSet::Energy {
            count: prefs,
            seed: 42,
        };
        let weights = match set.generate_until(self.spec.reward_dim(), stop) {
            Err(MetricError::Stopped) => return Err(EvaluationStopped.into()),
            w => w?,
        };
        let (id, options) = (self.run.env_id.clone(), self.run.env_options.clone());
        let mut report = evaluate_threads(
            || Ok(make(&id, options.clone())?),
            &policy,
            &weights,
            episodes,
            protocol,
            self.threads,
            stop,
        )?;
        report.preference_set = Some(set);
        Ok(report)
    }
}

/// Refuses evaluations of more than [`MAX_EVAL_STEPS`] env steps: the
/// preferences × episodes × the episode limit of `spec` under the run's
/// protocol (`eval_prefs` 10 000 × `eval_episodes` 1000, each within its
/// limit, asked mountaincar for 2·10⁹ steps per evaluation).
///
/// [`MAX_EVAL_STEPS`]: super::config::limits::MAX_EVAL_STEPS
fn check_eval_work(cfg: &Config, spec: &EnvSpec) -> anyhow::Result<()> {
    use super::config::limits::MAX_EVAL_STEPS;
    let cap = step_cap(&Protocol::paper(0), spec);
    let steps = cfg.eval_prefs as u128 * cfg.eval_episodes as u128 * cap as u128;
    ensure!(
        steps <= MAX_EVAL_STEPS,
        "eval_prefs × eval_episodes × the episode limit of {} = {} × {} × {cap} = {steps} env \
         steps per evaluation, above the limit of {MAX_EVAL_STEPS}; lower eval_prefs or \
         eval_episodes",
        spec.id,
        cfg.eval_prefs,
        cfg.eval_episodes
    );
    Ok(())
}

/// ω ~ Dirichlet(c) (c = 1: uniform on the simplex), via normalised Gammas.
/// A draw whose Gammas all underflowed to 0 is redrawn, a bounded number of
/// times: at the smallest concentration the config allows (0.01) a draw
/// fails with p < 1e-3, so 100 failures in a row mean a broken config.
fn sample_preference(
    concentration: f64,
    rng: &mut impl Rng,
    out: &mut [f32],
) -> anyhow::Result<()> {
    const DRAWS: usize = 100;
    let gamma = Gamma::new(concentration, 1.0).context("Dirichlet concentration")?;
    for _ in 0..DRAWS {
        let g: Vec<f64> = out.iter().map(|_| gamma.sample(rng)).collect();
        let sum: f64 = g.iter().sum();
        if sum > 0.0 && sum.is_finite() {
            out.iter_mut()
                .zip(&g)
                .for_each(|(o, &x)| *o = (x / sum) as f32);
            return Ok(());
        }
    }
    anyhow::bail!(
        "no Dirichlet({concentration}) preference in {DRAWS} draws: every Gamma sample \
         underflowed to 0 (pref_concentration too small)"
    )
}

impl Trainer {
    /// Steps done by this process (excludes those before a resume).
    pub fn steps_this_run(&self) -> u64 {
        self.steps - self.start_steps
    }

    /// Wall time since the trainer was built.
    pub fn elapsed_seconds(&self) -> f64 {
        self.started.elapsed().as_secs_f64()
    }

    /// Seconds spent collecting rollouts and updating.
    pub fn split_seconds(&self) -> (f64, f64) {
        (self.rollout_seconds, self.update_seconds)
    }
}

impl Trainer {
    /// The state to save; `env_options` are the run's option strings.
    pub fn checkpoint(&self, env_options: &[String]) -> Checkpoint {
        Checkpoint {
            format: CHECKPOINT_FORMAT,
            config: self.cfg.clone(),
            env_id: self.run.env_id.clone(),
            env_options: env_options.to_vec(),
            seed: self.run.seed,
            steps: self.steps,
            updates: self.updates,
            episodes: self.episodes,
            learner: self.learner.clone(),
            obs_rms: self.obs_rms.clone(),
            rewards: self.rewards.clone(),
            rng: self.rng.clone(),
            omega: self.omega.as_slice().to_vec(),
            best: self.best.clone(),
        }
    }

    /// A trainer continuing `ckpt`. Its config is validated (bounds
    /// included) before anything is allocated, and every saved array is
    /// checked against a trainer freshly built from that config and env
    /// ([`Checkpoint::check_against`]): a damaged checkpoint is an error
    /// naming the field.
    pub fn resume(ckpt: Checkpoint) -> anyhow::Result<Self> {
        ensure!(
            ckpt.format == CHECKPOINT_FORMAT,
            "checkpoint format {} (this build reads {CHECKPOINT_FORMAT})",
            ckpt.format
        );
        let options = EnvOptions::parse(&ckpt.env_options)?;
        let run = RunSpec {
            env_id: ckpt.env_id.clone(),
            env_options: options,
            total_steps: 0,
            seed: ckpt.seed,
        };
        // The config and the counters first: cheap, and they bound what
        // building the fresh trainer allocates.
        ckpt.config.validate().context("checkpoint config")?;
        ckpt.check_counters()?;
        let mut t = Trainer::new(ckpt.config.clone(), run).context("checkpoint config")?;
        ckpt.check_against(&t)?;
        let d = t.spec.reward_dim();
        t.learner = ckpt.learner;
        t.obs_rms = ckpt.obs_rms;
        t.rewards = ckpt.rewards;
        t.rng = ckpt.rng;
        t.omega = Rows::from_flat(ckpt.omega, d);
        t.steps = ckpt.steps;
        t.start_steps = ckpt.steps;
        t.updates = ckpt.updates;
        t.episodes = ckpt.episodes;
        t.best = ckpt.best;
        t.venv.reset(Some(
            ckpt.seed.wrapping_add(ckpt.updates.wrapping_mul(1000)),
        ))?;
        Ok(t)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Issue 27: with c = 1e-300 every Gamma sample is 0 and the draw
    /// retried for ever; now it gives up. At c = 0.01 draws succeed.
    #[test]
    fn a_preference_draw_that_cannot_succeed_gives_up() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let mut w = [0f32; 2];
        let err = sample_preference(1e-300, &mut rng, &mut w).unwrap_err();
        assert!(err.to_string().contains("100 draws"), "{err}");
        for _ in 0..10_000 {
            sample_preference(0.01, &mut rng, &mut w).unwrap();
            assert!((w[0] + w[1] - 1.0).abs() < 1e-6, "{w:?}");
        }
    }
}
