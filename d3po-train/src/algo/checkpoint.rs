//! The checkpoint file (`checkpoint.json`): everything needed to continue a
//! run, how it is read, and the checks that turn a damaged or hand-edited file
//! into an error naming the field — never a panic, an abort or a silently
//! wrong run.
//!
//! Reading happens in two steps. [`Checkpoint::from_json`] parses the text
//! (after checking `format`, so a file of another layout gets a clear
//! message rather than a serde error about a missing field). Then
//! [`Trainer::resume`](super::trainer::Trainer::resume) builds a fresh trainer
//! from the checkpoint's own config — after validating the config (bounds
//! included) and the step counters, before anything is allocated — and
//! [`Checkpoint::check_against`]
//! requires every saved array to have exactly the shape that fresh trainer
//! has (layer sizes, parameter counts, log-std, optimiser moments, normaliser
//! lengths, ω = num_envs × objectives), every float to be finite, and the
//! counters to be consistent. The fresh trainer is the independent reference:
//! the checks never trust one saved length to validate another.
//!
//! # Format
//!
//! Format 2 (this build) added `best`: the best evaluation so far — its value,
//! the metric and protocol that decide "best", and the model file itself.
//! The checkpoint is the run's one commit point; `best.d3po` is a copy of
//! `best.model` that a resume restores, so the two can never disagree after a
//! crash between their writes. Format 1 checkpoints (no `best`) are refused
//! with an error saying so: resuming one would let the first evaluation after
//! the resume replace `best.d3po` whatever its value, the bug format 2 fixes.

use super::config::Config;
use super::normalize::{RewardNormalizer, RunningMeanStd};
use super::trainer::Trainer;
use super::update::Learner;
use crate::eval::policy_eval::Protocol;
use anyhow::{Context, bail, ensure};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use std::path::Path;

/// Version of [`Checkpoint`]'s layout.
pub const CHECKPOINT_FORMAT: u32 = 2;

/// Largest checkpoint file read (checked before reading). The authors'
/// preset on building-9d (256-256 networks, Adam moments) writes ≈ 10 MB.
pub const MAX_CHECKPOINT_BYTES: u64 = 1 << 30;

/// Most steps a run may have (and `--steps` may ask for): far beyond any run
/// (30 years at 10⁶ steps/s), and small enough that step arithmetic never
/// overflows.
pub const MAX_STEPS: u64 = 1_000_000_000_000_000;

/// Everything needed to continue a run: networks, optimiser moments,
/// normalisers, the random stream, each env's ω and the best evaluation.
/// Environments are not saved: a resumed run resets them (seed
/// `seed + updates · 1000`) and so continues reproducibly, but not
/// step-identical to an uninterrupted run.
#[derive(Clone, Serialize, Deserialize)]
pub struct Checkpoint {
    pub format: u32,
    pub config: Config,
    pub env_id: String,
    /// The `KEY=VALUE` env options of the run.
    pub env_options: Vec<String>,
    pub seed: u64,
    pub steps: u64,
    pub updates: u64,
    pub episodes: u64,
    pub learner: Learner,
    pub obs_rms: RunningMeanStd,
    pub rewards: RewardNormalizer,
    pub rng: ChaCha8Rng,
    pub omega: Vec<f32>,
    /// The best evaluation so far (`None` before the first one).
    pub best: Option<BestEval>,
}

/// The best evaluation of a run: what `best.d3po` holds and why.
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
pub struct BestEval {
    /// What decides "best": [`BEST_METRIC`], the hypervolume of the
    /// evaluation's front, higher is better, strictly.
    pub metric: String,
    /// The protocol of the evaluation (the run's, `Protocol::paper` with the
    /// run's seed), with its preference count and episodes per preference.
    pub protocol: Protocol,
    pub prefs: usize,
    pub episodes: usize,
    pub value: f64,
    /// The update and step count after which the evaluated model was taken.
    pub update: u64,
    pub steps: u64,
    /// The model file, byte for byte (`best.d3po`).
    pub model: Vec<u8>,
}

/// The metric that decides [`BestEval`].
pub const BEST_METRIC: &str = "hv";

impl Checkpoint {
    /// Reads `path`: refuses a file above [`MAX_CHECKPOINT_BYTES`] before
    /// reading it, then [`from_json`](Self::from_json).
    pub fn read(path: &Path) -> anyhow::Result<Self> {
        let len = std::fs::metadata(path)
            .with_context(|| format!("reading {}", path.display()))?
            .len();
        ensure!(
            len <= MAX_CHECKPOINT_BYTES,
            "{}: {len} bytes, above the {MAX_CHECKPOINT_BYTES}-byte limit of a checkpoint",
            path.display()
        );
        let bytes = std::fs::read(path).with_context(|| format!("reading {}", path.display()))?;
        Self::from_json(&bytes).with_context(|| format!("parsing {}", path.display()))
    }

    /// Parses a checkpoint of this build's [`CHECKPOINT_FORMAT`]. Only the
    /// syntax and the field types are checked here; the shapes are checked
    /// by [`check_against`](Self::check_against).
    pub fn from_json(bytes: &[u8]) -> anyhow::Result<Self> {
        #[derive(Deserialize)]
        struct Version {
            format: Option<u32>,
        }
        let version: Version =
            serde_json::from_slice(bytes).context("not a checkpoint (JSON with a `format`)")?;
        match version.format {
            Some(CHECKPOINT_FORMAT) => {}
            Some(1) => bail!(
                "checkpoint format 1 (written by an older d3po-train, without the best \
                 evaluation); this build reads format {CHECKPOINT_FORMAT}. Resume it with the \
                 build that wrote it, or start a new run"
            ),
            Some(f) => bail!("checkpoint format {f}; this build reads format {CHECKPOINT_FORMAT}"),
            None => bail!("no `format` field: not a d3po-train checkpoint"),
        }
        Ok(serde_json::from_slice(bytes)?)
    }

    /// Checks every saved shape and value against `fresh`, a trainer built
    /// from this checkpoint's config and env (see the module doc). Called
    /// before any of the checkpoint's state is used.
    pub fn check_against(&self, fresh: &Trainer) -> anyhow::Result<()> {
        let field =
            |name: &'static str| move |e: anyhow::Error| anyhow::anyhow!("checkpoint {name}: {e}");
        let learner = &self.learner;
        let want = &fresh.learner;
        ensure!(
            learner.actor.head == want.actor.head,
            "checkpoint learner.actor.head {:?} does not fit {}: its action space gives {:?}",
            learner.actor.head,
            fresh.spec.id,
            want.actor.head
        );
        learner
            .actor
            .mlp
            .check(want.actor.mlp.sizes())
            .map_err(field("learner.actor.mlp"))?;
        learner
            .critic
            .mlp
            .check(want.critic.mlp.sizes())
            .map_err(field("learner.critic.mlp"))?;
        finite_list(&learner.actor.log_std, want.actor.log_std.len())
            .map_err(field("learner.actor.log_std"))?;
        for ((name, opt, _), (_, _, len)) in learner.optimisers().iter().zip(want.optimisers()) {
            opt.check(len)
                .map_err(|e| anyhow::anyhow!("checkpoint learner.{name}.{e}"))?;
        }
        self.obs_rms
            .check(fresh.obs_rms.mean.len())
            .map_err(|e| anyhow::anyhow!("checkpoint obs_rms.{e}"))?;
        self.rewards
            .check_like(&fresh.rewards)
            .map_err(|e| anyhow::anyhow!("checkpoint rewards.{e}"))?;
        self.check_omega(fresh)?;
        if let Some(best) = &self.best {
            self.check_best(best, fresh)
                .map_err(|e| anyhow::anyhow!("checkpoint best.{e}"))?;
        }
        Ok(())
    }

    /// One ω per env, each on the simplex (entries ≥ 0 summing to 1).
    fn check_omega(&self, fresh: &Trainer) -> anyhow::Result<()> {
        let (n, d) = (fresh.cfg.num_envs, fresh.spec.reward_dim());
        ensure!(
            self.omega.len() == n * d,
            "checkpoint omega has {} entries, expected num_envs × objectives = {n} × {d}",
            self.omega.len()
        );
        for (i, w) in self.omega.chunks_exact(d).enumerate() {
            let sum: f64 = w.iter().map(|&x| x as f64).sum();
            ensure!(
                w.iter().all(|x| x.is_finite() && *x >= 0.0) && (sum - 1.0).abs() <= 1e-3,
                "checkpoint omega of env {i} ({w:?}) is not a preference (entries ≥ 0 summing to 1)"
            );
        }
        Ok(())
    }

    /// Steps are whole rollouts of the config's batch; episodes take a step
    /// each. Needs only the config, so [`Trainer::resume`] checks it before
    /// building anything.
    pub fn check_counters(&self) -> anyhow::Result<()> {
        ensure!(
            self.steps <= MAX_STEPS,
            "checkpoint steps = {} is above the limit of {MAX_STEPS}",
            self.steps
        );
        let batch = self.config.batch_size() as u64;
        ensure!(
            self.updates.checked_mul(batch) == Some(self.steps),
            "checkpoint steps = {} is not updates × batch = {} × {batch}",
            self.steps,
            self.updates
        );
        ensure!(
            self.episodes <= self.steps,
            "checkpoint episodes = {} exceeds steps = {}",
            self.episodes,
            self.steps
        );
        Ok(())
    }

    /// The best evaluation: the one metric, a finite value, taken no later
    /// than the checkpoint, and a model file for this env.
    fn check_best(&self, best: &BestEval, fresh: &Trainer) -> anyhow::Result<()> {
        ensure!(
            best.metric == BEST_METRIC,
            "metric `{}`: this build decides the best by `{BEST_METRIC}`",
            best.metric
        );
        ensure!(
            best.value.is_finite(),
            "value = {} is not finite",
            best.value
        );
        ensure!(
            best.update <= self.updates && best.steps <= self.steps,
            "update {} / steps {} are later than the checkpoint's {} / {}",
            best.update,
            best.steps,
            self.updates,
            self.steps
        );
        let file = d3po_infer::format::ModelFile::parse(&best.model)
            .map_err(|e| anyhow::anyhow!("model: {e}"))?;
        let (od, d) = (fresh.spec.obs_dim(), fresh.spec.reward_dim());
        ensure!(
            (file.header.obs_dim as usize, file.header.pref_dim as usize) == (od, d)
                && file.header.env_id == fresh.spec.id,
            "model is for {} ({} observations, {} objectives), the run for {} ({od}, {d})",
            file.header.env_id,
            file.header.obs_dim,
            file.header.pref_dim,
            fresh.spec.id
        );
        Ok(())
    }
}

/// `xs` has `len` entries, all finite.
fn finite_list(xs: &[f32], len: usize) -> anyhow::Result<()> {
    ensure!(xs.len() == len, "has {} entries, expected {len}", xs.len());
    if let Some(i) = xs.iter().position(|x| !x.is_finite()) {
        bail!("[{i}] = {} is not finite", xs[i]);
    }
    Ok(())
}
