//! Hyper-parameters, the two presets, and their validation.

use anyhow::{bail, ensure};
use serde::{Deserialize, Serialize};

/// Where ω first meets the clipped surrogate (paper App. F, Eq. 11–13).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Scalarization {
    /// Early Scalarization: ω·A, then one clipped surrogate.
    Es,
    /// Mid-stage Vectorial Scalarization: normalise each A_i, weight, one clipped surrogate.
    Mvs,
    /// Late-Stage Weighting: one clipped surrogate per objective, weighted by ω after clipping.
    Lsw,
}

/// How per-objective rewards are scaled before GAE.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum RewardNorm {
    /// Divide by the running std of the discounted return (Gymnasium's
    /// `NormalizeReward`, the usual PPO choice), per objective.
    Return,
    /// Centre and scale by the running mean/std of the raw step reward (the
    /// authors' code), per objective.
    Reward,
    /// Leave rewards as they are.
    None,
}

/// Whose statistics scale a per-objective signal (`reward_scope`: rewards
/// before GAE; `adv_scope`: advantages inside the LSW surrogate).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum NormScope {
    /// Each objective by its own std: every objective gets unit scale, so
    /// ω weights normalised signals (the authors' code).
    Objective,
    /// All objectives by one shared std (the root of the mean of their
    /// variances), each still centred on its own mean: the objectives keep
    /// their relative units, so ω trades raw returns as EU and HV measure
    /// them (App. F defines LSW on raw advantages; one common factor only
    /// sets the step size).
    Shared,
}

/// How a Gaussian sample becomes an env action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum ActionSquash {
    /// The sample goes to the env as is and the env clips it to its bounds
    /// (CleanRL / the authors' code). The exported model clips its mean —
    /// or, for an env that does not clip (`EnvSpec::clips_actions`, e.g.
    /// building-9d with `clip_actions=false`), passes it through, as the env
    /// did with the samples.
    Clip,
    /// `low + (tanh(u) + 1)/2 · (high − low)`: always inside the bounds, so
    /// the mean cannot drift beyond them. PPO ratios, entropy and the
    /// diversity KL are taken on the pre-squash sample u, where the tanh
    /// Jacobian cancels (ratio) or does not change the value (KL). The
    /// exported model applies the same squash to its mean.
    Tanh,
}

/// Named starting points; every field can still be overridden.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Preset {
    /// The default: App. J, with the settings it leaves open chosen per
    /// environment by measurement ([`Config::for_env`]; evidence in
    /// `docs/RESULTS.md`).
    Paper,
    /// App. J read literally for every environment: batch 512 = 4 envs ×
    /// 128 steps in 32 minibatches of 16, log-std 0 (−1 for Ant and
    /// Humanoid), rewards scaled by the running std of each objective's
    /// return, advantages normalised per objective.
    #[serde(rename = "paper-literal")]
    PaperLiteral,
    /// The authors' public code (docs/ANCHORS.md §1).
    Authors,
}

/// Everything that determines a training run (with the seed and the env).
#[derive(Clone, Debug, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Config {
    pub preset: Preset,
    pub num_envs: usize,
    /// Steps per env per rollout; the batch is `num_envs × rollout_steps`.
    pub rollout_steps: usize,
    pub minibatches: usize,
    pub epochs: usize,
    pub lr: f64,
    pub gamma: f64,
    pub gae_lambda: f64,
    pub clip: f64,
    pub entropy_coef: f64,
    pub value_coef: f64,
    pub max_grad_norm: f64,
    pub hidden: Vec<usize>,
    /// Initial (state-independent) log-std of the Gaussian actor.
    pub log_std_init: f64,
    pub scalarization: Scalarization,
    /// λ_div of Eq. 3; 0 disables the diversity regulariser (ablation).
    pub div_lambda: f64,
    /// α of Eq. 2.
    pub div_alpha: f64,
    /// σ of the Gaussian perturbation ω' = Π_Δ(ω + N(0, σ²)).
    pub div_noise: f64,
    /// Floor on the std inside the diversity KL (blow-up guard, see nn::gaussian).
    pub div_std_floor: f64,
    pub norm_obs: bool,
    pub reward_norm: RewardNorm,
    /// Clip of normalised rewards (and of normalised observations).
    pub clip_norm: f64,
    pub norm_adv: bool,
    /// Per-objective or shared scale of the reward normalisation.
    #[serde(default = "default_scope")]
    pub reward_scope: NormScope,
    /// Per-objective or shared scale of the LSW advantage normalisation (`norm_adv`).
    #[serde(default = "default_scope")]
    pub adv_scope: NormScope,
    /// Decay the learning rate linearly to 0 over the run's `--steps`
    /// (CleanRL's `anneal_lr`; not in App. J, off in both presets).
    #[serde(default)]
    pub lr_anneal: bool,
    /// Stop an update's epochs early once the mean approximate KL of an
    /// epoch's minibatches exceeds this (CleanRL's `target_kl`; not in App.
    /// J). `None` runs every epoch.
    #[serde(default)]
    pub target_kl: Option<f64>,
    /// Floor on the Gaussian actor's log-std, applied after each Adam step
    /// (not in App. J; `None` lets it fall freely). Keeps the exploration
    /// noise the surrogate and the diversity term act through from
    /// collapsing late in a long run.
    #[serde(default)]
    pub log_std_min: Option<f64>,
    /// Continuous actions: clip (default, as the paper's code) or tanh-squash.
    #[serde(default = "default_squash")]
    pub action_squash: ActionSquash,
    /// Dirichlet concentration of the training preferences (1 = uniform on the simplex).
    pub pref_concentration: f64,
    /// Evaluate every this many env steps (0: only at the end).
    pub eval_every: u64,
    /// Preferences per evaluation (Riesz-energy equally spaced).
    pub eval_prefs: usize,
    /// Deterministic episodes per preference.
    pub eval_episodes: usize,
}

fn default_scope() -> NormScope {
    NormScope::Objective
}

fn default_squash() -> ActionSquash {
    ActionSquash::Clip
}

impl Config {
    /// The preset's values for `env_id` (a `gym:` prefix is ignored): the
    /// environment-independent ones of [`Config::preset`], then
    ///
    /// * `paper` and `paper-literal`: log-std −1 for Ant and Humanoid (App. J);
    /// * `paper`, building-9d: 2048 steps per env (the authors' code's batch:
    ///   4 × 2048 in 32 minibatches of 256), log-std −1, and rewards and LSW
    ///   advantages normalised with one scale shared by the nine objectives,
    ///   rewards centred per step. Its objectives share one unit (each is at
    ///   most the floor's zone count per step), so per-objective scaling only
    ///   distorts the trade-off ω asks for: the energy terms vary least
    ///   and would count most. Centring is safe because every episode has the
    ///   same 480 steps (in an env whose episodes end by the policy's doing it
    ///   would act as a per-step bonus); it keeps the value of a state from
    ///   depending on the unobserved time left. Each of these has its own
    ///   ablation row in `docs/RESULTS.md`.
    /// * `paper`, the five MuJoCo envs of the paper's continuous table
    ///   (Hopper-2d/3d, Ant-2d/3d, Humanoid-2d): 2048 steps per env (4 ×
    ///   2048 in 32 minibatches of 256, as for building-9d) and rewards
    ///   centred and scaled per objective by the running mean and std of the
    ///   step reward (the authors' code). App. J's literal batch (minibatches
    ///   of 16, 320 Adam steps per 512 samples) leaves PPO's trust region on
    ///   every one of them (approx KL 0.5–1, σ → 0.03) and the front
    ///   collapses to one behaviour; with minibatches of 256 the KL stays
    ///   near 0.01 on Hopper. On Ant and Humanoid (8 and 17 actions) it
    ///   still drifts to 0.05–0.08, with σ falling and the front shrinking
    ///   late in the run; they get CleanRL's KL early stop at 0.02. Each
    ///   setting has its own ablation row in `docs/RESULTS.md` ("MuJoCo").
    pub fn for_env(p: Preset, env_id: &str) -> Self {
        let mut c = Config::preset(p);
        let id = env_id.strip_prefix("gym:").unwrap_or(env_id);
        let app_j = matches!(p, Preset::Paper | Preset::PaperLiteral);
        if app_j && (id.starts_with("mo-ant") || id.starts_with("mo-humanoid")) {
            c.log_std_init = -1.0;
        }
        if p == Preset::Paper && id == "building-9d" {
            c.rollout_steps = 2048;
            c.log_std_init = -1.0;
            c.reward_norm = RewardNorm::Reward;
            c.reward_scope = NormScope::Shared;
            c.adv_scope = NormScope::Shared;
        }
        if p == Preset::Paper && PAPER_MUJOCO.contains(&id) {
            c.rollout_steps = 2048;
            c.reward_norm = RewardNorm::Reward;
            if id.starts_with("mo-ant") || id == "mo-humanoid-v5" {
                c.target_kl = Some(0.02);
            }
        }
        c
    }

    /// The preset's environment-independent values.
    pub fn preset(p: Preset) -> Self {
        match p {
            Preset::Paper | Preset::PaperLiteral => Config {
                preset: p,
                num_envs: 4,
                rollout_steps: 128, // batch 512 = 4 × 128 (App. J)
                minibatches: 32,
                epochs: 10,
                lr: 3e-4,
                gamma: 0.995,
                gae_lambda: 0.95,
                clip: 0.2,
                entropy_coef: 0.0,
                value_coef: 0.5,
                max_grad_norm: 0.5,
                hidden: vec![64, 64],
                log_std_init: 0.0,
                scalarization: Scalarization::Lsw,
                div_lambda: 0.01,
                div_alpha: 1.0,
                div_noise: 0.1,
                div_std_floor: 0.05,
                norm_obs: true,
                reward_norm: RewardNorm::Return,
                clip_norm: 10.0,
                norm_adv: true,
                reward_scope: NormScope::Objective,
                adv_scope: NormScope::Objective,
                action_squash: ActionSquash::Clip,
                lr_anneal: false,
                target_kl: None,
                log_std_min: None,
                pref_concentration: 1.0,
                eval_every: 0,
                eval_prefs: 32,
                eval_episodes: 1,
            },
            Preset::Authors => Config {
                preset: p,
                rollout_steps: 2048,
                hidden: vec![256, 256],
                log_std_init: -1.0,
                reward_norm: RewardNorm::Reward,
                ..Config::preset(Preset::PaperLiteral)
            },
        }
    }

    pub fn batch_size(&self) -> usize {
        self.num_envs * self.rollout_steps
    }

    pub fn minibatch_size(&self) -> usize {
        self.batch_size() / self.minibatches.max(1)
    }

    /// Rejects values the learner cannot use, naming the field and, for a
    /// size, its limit ([`limits`]). Every size a user sets is bounded, so a
    /// typo such as `num_envs=1000000000` is an error before anything is
    /// allocated; the memory the sizes imply together is checked by
    /// [`check_memory`](Self::check_memory) once the env's dimensions are known.
    pub fn validate(&self) -> anyhow::Result<()> {
        use limits::*;
        let sizes = [
            ("num_envs", self.num_envs, MAX_NUM_ENVS),
            ("rollout_steps", self.rollout_steps, MAX_ROLLOUT_STEPS),
            ("epochs", self.epochs, MAX_EPOCHS),
            ("eval_prefs", self.eval_prefs, MAX_EVAL_PREFS),
            ("eval_episodes", self.eval_episodes, MAX_EVAL_EPISODES),
        ];
        for (name, v, max) in sizes {
            ensure!(
                (1..=max).contains(&v),
                "{name} = {v} is outside 1..={max} (the limit of {name})"
            );
        }
        ensure!(
            self.batch_size() <= MAX_BATCH,
            "the batch num_envs × rollout_steps = {} × {} = {} is above the limit of {MAX_BATCH} samples",
            self.num_envs,
            self.rollout_steps,
            self.batch_size()
        );
        ensure!(
            self.eval_every <= crate::algo::checkpoint::MAX_STEPS,
            "eval_every = {} is above the limit of {} steps",
            self.eval_every,
            crate::algo::checkpoint::MAX_STEPS
        );
        ensure!(
            self.minibatches >= 1 && self.minibatches <= self.batch_size(),
            "minibatches ({}) must be in 1..=batch size ({})",
            self.minibatches,
            self.batch_size()
        );
        let positive = [
            ("lr", self.lr),
            ("clip", self.clip),
            ("max_grad_norm", self.max_grad_norm),
            ("clip_norm", self.clip_norm),
            ("pref_concentration", self.pref_concentration),
            ("div_std_floor", self.div_std_floor),
        ];
        for (name, v) in positive {
            ensure!(
                v.is_finite() && v > 0.0,
                "{name} must be positive and finite, got {v}"
            );
        }
        // ω ~ Dirichlet(c) from Gamma(c) samples, which underflow to 0 below
        // c ≈ 0.01 (p ≈ 6e-4 there, ≈ 0.5 at 0.001; at 1e-300 always).
        ensure!(
            (0.01..=1000.0).contains(&self.pref_concentration),
            "pref_concentration = {:?} is outside [0.01, 1000]",
            self.pref_concentration
        );
        for (name, v) in [("gamma", self.gamma), ("gae_lambda", self.gae_lambda)] {
            ensure!(
                (0.0..=1.0).contains(&v),
                "{name} must be in [0, 1], got {v}"
            );
        }
        let non_negative = [
            ("entropy_coef", self.entropy_coef),
            ("value_coef", self.value_coef),
            ("div_lambda", self.div_lambda),
            ("div_alpha", self.div_alpha),
            ("div_noise", self.div_noise),
        ];
        for (name, v) in non_negative {
            ensure!(
                v.is_finite() && v >= 0.0,
                "{name} must be ≥ 0 and finite, got {v}"
            );
        }
        ensure!(self.log_std_init.is_finite(), "log_std_init must be finite");
        if let Some(kl) = self.target_kl {
            ensure!(
                kl.is_finite() && kl > 0.0,
                "target_kl must be positive and finite (or null for no early stop), got {kl}"
            );
        }
        if let Some(floor) = self.log_std_min {
            ensure!(
                floor.is_finite() && floor.abs() <= f32::MAX as f64,
                "log_std_min must be finite (or null for no floor), got {floor}"
            );
            ensure!(
                self.log_std_init >= floor,
                "log_std_init = {} is below log_std_min = {floor}: the actor would start under its own floor",
                self.log_std_init
            );
        }
        // The model file stores these as f32: 1e-320 would be a clip of 0
        // and 1e39 an infinity, both refused at the first export.
        let f32_range = f32::MIN_POSITIVE as f64..=f32::MAX as f64;
        ensure!(
            f32_range.contains(&self.clip_norm),
            "clip_norm = {:?} is outside [{:e}, {:e}]: the model file stores it as an f32",
            self.clip_norm,
            f32_range.start(),
            f32_range.end()
        );
        ensure!(
            self.log_std_init.abs() <= f32::MAX as f64,
            "log_std_init = {:?} is beyond the f32 the model file stores it as",
            self.log_std_init
        );
        if self.hidden.is_empty() || self.hidden.len() > d3po_infer::limits::MAX_HIDDEN_LAYERS {
            bail!(
                "hidden must list 1..={} layer widths, got {:?}",
                d3po_infer::limits::MAX_HIDDEN_LAYERS,
                self.hidden
            );
        }
        if let Some(&w) = self
            .hidden
            .iter()
            .find(|&&w| w == 0 || w > d3po_infer::limits::MAX_HIDDEN_WIDTH)
        {
            bail!(
                "hidden width {w} is outside 1..={} (the inference limit)",
                d3po_infer::limits::MAX_HIDDEN_WIDTH
            );
        }
        Ok(())
    }

    /// Estimated bytes of the rollout and update buffers for an env with
    /// `obs_dim` observations, `objectives` objectives and actions of
    /// `action_width` numbers per step: per sample, the rollout's f32 rows
    /// (inputs, action, log-prob, ω, rewards, values, targets, advantages,
    /// returns), the update's copies of advantages and returns, a minibatch
    /// (at most the whole batch) with both diversity branches' inputs, and
    /// the networks' activations on it.
    pub fn estimated_bytes(&self, obs_dim: usize, objectives: usize, action_width: usize) -> u128 {
        let (input, d) = (obs_dim as u128 + objectives as u128, objectives as u128);
        let hidden: u128 = self.hidden.iter().map(|&w| w as u128).sum();
        let rollout = input + action_width as u128 + 1 + 7 * d;
        let update = 2 * d + (input + action_width as u128 + 1 + 3 * d) + 2 * input + 3 * hidden;
        self.batch_size() as u128 * (rollout + update) * 4
    }

    /// Refuses a config whose [`estimated_bytes`](Self::estimated_bytes)
    /// exceed [`limits::MAX_TRAINING_BYTES`].
    pub fn check_memory(
        &self,
        obs_dim: usize,
        objectives: usize,
        action_width: usize,
    ) -> anyhow::Result<()> {
        let bytes = self.estimated_bytes(obs_dim, objectives, action_width);
        ensure!(
            bytes <= limits::MAX_TRAINING_BYTES as u128,
            "num_envs × rollout_steps = {} samples of {obs_dim} observations, {objectives} \
             objectives and {action_width} action values need ≈ {:.1} GiB of rollout and \
             update buffers, above the limit of {} GiB; lower num_envs or rollout_steps",
            self.batch_size(),
            bytes as f64 / (1u64 << 30) as f64,
            limits::MAX_TRAINING_BYTES >> 30
        );
        Ok(())
    }
}

/// The MuJoCo envs of the paper's continuous table, whose `paper` defaults
/// [`Config::for_env`] sets by measurement (mo-swimmer-v5, outside the
/// table, keeps App. J's values).
pub const PAPER_MUJOCO: [&str; 5] = [
    "mo-hopper-2obj-v5",
    "mo-hopper-v5",
    "mo-ant-2obj-v5",
    "mo-ant-v5",
    "mo-humanoid-v5",
];

/// Bounds on the sizes a user sets. Far above any run in the paper or the
/// presets (4 envs, 2048 steps per env, 32 minibatches, 10 epochs, 100
/// preferences), and low enough that a typo is an error, not an allocation
/// failure or hours of work.
pub mod limits {
    /// Parallel envs (the presets use 4).
    pub const MAX_NUM_ENVS: usize = 4096;
    /// Steps per env per rollout (the presets use 128 or 2048).
    pub const MAX_ROLLOUT_STEPS: usize = 1 << 20;
    /// Samples per rollout, num_envs × rollout_steps (the presets: ≤ 8192).
    pub const MAX_BATCH: usize = 1 << 22;
    /// Passes over each rollout (the presets use 10).
    pub const MAX_EPOCHS: usize = 1000;
    /// Preferences per evaluation (the protocols use 100 and 1024).
    pub const MAX_EVAL_PREFS: usize = 10_000;
    /// Episodes per preference per evaluation (the protocols use 1 and 5).
    pub const MAX_EVAL_EPISODES: usize = 1000;
    /// Env steps one evaluation may take at most, preferences × episodes ×
    /// the episode limit (the paper's protocol: 100 × 5 × 1000 = 5·10⁵):
    /// each factor within its limit could otherwise ask for hours.
    pub const MAX_EVAL_STEPS: u128 = 100_000_000;
    /// Estimated memory of the rollout and update buffers: 4 GiB.
    pub const MAX_TRAINING_BYTES: u64 = 4 << 30;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn paper_preset_is_app_j() {
        let c = Config::preset(Preset::Paper);
        assert_eq!(
            (
                c.num_envs,
                c.batch_size(),
                c.minibatches,
                c.minibatch_size()
            ),
            (4, 512, 32, 16)
        );
        assert_eq!(
            (c.lr, c.gamma, c.gae_lambda, c.clip),
            (3e-4, 0.995, 0.95, 0.2)
        );
        assert_eq!(
            (c.div_lambda, c.div_alpha, c.hidden.clone()),
            (0.01, 1.0, vec![64, 64])
        );
        assert_eq!(c.scalarization, Scalarization::Lsw);
        c.validate().unwrap();
        let a = Config::preset(Preset::Authors);
        assert_eq!(
            (a.batch_size(), a.hidden.clone(), a.log_std_init),
            (8192, vec![256, 256], -1.0)
        );
        a.validate().unwrap();
    }

    #[test]
    fn paper_preset_settings_per_env() {
        let literal = Config::for_env(Preset::PaperLiteral, "building-9d");
        assert_eq!(literal, Config::preset(Preset::PaperLiteral));
        let b = Config::for_env(Preset::Paper, "building-9d");
        assert_eq!(
            (b.batch_size(), b.minibatch_size(), b.log_std_init),
            (8192, 256, -1.0)
        );
        assert_eq!(
            (b.reward_norm, b.reward_scope, b.adv_scope),
            (RewardNorm::Reward, NormScope::Shared, NormScope::Shared)
        );
        // Everything else is App. J.
        let base = Config::preset(Preset::Paper);
        assert_eq!(
            Config {
                rollout_steps: 128,
                log_std_init: 0.0,
                reward_norm: RewardNorm::Return,
                reward_scope: NormScope::Objective,
                adv_scope: NormScope::Objective,
                ..b
            },
            base
        );
        assert_eq!(Config::for_env(Preset::Paper, "minecart-v0"), base);
        for id in ["mo-ant-2obj-v5", "gym:mo-humanoid-v5"] {
            for p in [Preset::Paper, Preset::PaperLiteral] {
                assert_eq!(Config::for_env(p, id).log_std_init, -1.0, "{id}");
            }
        }
        assert_eq!(
            Config::for_env(Preset::Paper, "mo-hopper-2obj-v5").log_std_init,
            0.0
        );
        // The paper's MuJoCo envs (native or through the bridge): App. J but
        // for the batch of 4 × 2048 in minibatches of 256 and the per-step
        // reward normalisation; paper-literal is App. J.
        for id in PAPER_MUJOCO
            .iter()
            .flat_map(|id| [id.to_string(), format!("gym:{id}")])
        {
            let m = Config::for_env(Preset::Paper, &id);
            let literal = Config::for_env(Preset::PaperLiteral, &id);
            assert_eq!((m.batch_size(), m.minibatch_size()), (8192, 256), "{id}");
            let kl = (id.contains("mo-ant") || id.ends_with("mo-humanoid-v5")).then_some(0.02);
            assert_eq!(m.target_kl, kl, "{id}");
            assert_eq!(
                Config {
                    preset: Preset::PaperLiteral,
                    rollout_steps: 128,
                    reward_norm: RewardNorm::Return,
                    target_kl: None,
                    ..m
                },
                literal,
                "{id}"
            );
            assert_eq!((literal.batch_size(), literal.minibatch_size()), (512, 16));
        }
        assert_eq!(Config::for_env(Preset::Paper, "mo-swimmer-v5"), base);
    }

    /// Every size is bounded on both sides, and the error names the field
    /// and the limit (issue 17: `num_envs=1000000000` aborted).
    #[test]
    fn sizes_are_bounded_and_the_error_names_the_limit() {
        use super::limits::*;
        type Edit = fn(&mut Config, usize);
        let cases: [(&str, usize, Edit); 5] = [
            ("num_envs", MAX_NUM_ENVS, |c, v| c.num_envs = v),
            ("rollout_steps", MAX_ROLLOUT_STEPS, |c, v| {
                c.rollout_steps = v
            }),
            ("epochs", MAX_EPOCHS, |c, v| c.epochs = v),
            ("eval_prefs", MAX_EVAL_PREFS, |c, v| c.eval_prefs = v),
            ("eval_episodes", MAX_EVAL_EPISODES, |c, v| {
                c.eval_episodes = v
            }),
        ];
        for (name, max, edit) in cases {
            for bad in [0, max + 1, 1_000_000_000] {
                let mut c = Config::preset(Preset::Paper);
                c.num_envs = 1; // so that the batch limit is not what trips
                c.rollout_steps = 1;
                c.minibatches = 1;
                edit(&mut c, bad);
                let err = c.validate().unwrap_err().to_string();
                assert!(
                    err.contains(name) && err.contains(&max.to_string()),
                    "{name} = {bad}: {err}"
                );
            }
            let mut c = Config::preset(Preset::Paper);
            (c.num_envs, c.rollout_steps, c.minibatches) = (1, 1, 1);
            edit(&mut c, max);
            c.validate().unwrap();
        }
        // Each factor within its limit, the product above the batch limit.
        let mut c = Config::preset(Preset::Paper);
        (c.num_envs, c.rollout_steps) = (MAX_NUM_ENVS, MAX_ROLLOUT_STEPS);
        let err = c.validate().unwrap_err().to_string();
        assert!(err.contains(&MAX_BATCH.to_string()), "{err}");
        for hidden in [vec![], vec![64; 5], vec![0], vec![257]] {
            let mut c = Config::preset(Preset::Paper);
            c.hidden = hidden.clone();
            assert!(c.validate().is_err(), "hidden = {hidden:?} accepted");
        }
    }

    /// The memory estimate refuses building-9d (29 observations, 9
    /// objectives, 23 actions) at the largest batch, 2²² samples of more
    /// than 1 KiB each (its rollout rows alone are 125 f32), and accepts the
    /// authors' preset there.
    #[test]
    fn the_memory_estimate_refuses_huge_batches_before_allocating() {
        let mut c = Config::preset(Preset::Paper);
        (c.num_envs, c.rollout_steps) = (4096, 1024);
        c.validate().unwrap();
        assert!(c.estimated_bytes(29, 9, 23) >= (1u128 << 22) * 125 * 4);
        let err = c.check_memory(29, 9, 23).unwrap_err().to_string();
        assert!(
            err.contains("GiB") && err.contains("limit of 4 GiB"),
            "{err}"
        );
        Config::preset(Preset::Authors)
            .check_memory(29, 9, 23)
            .unwrap();
    }

    #[test]
    fn bad_values_name_the_field() {
        let mut c = Config::preset(Preset::Paper);
        c.gamma = 1.5;
        assert!(c.validate().unwrap_err().to_string().contains("gamma"));
        let mut c = Config::preset(Preset::Paper);
        c.minibatches = 10_000;
        assert!(
            c.validate()
                .unwrap_err()
                .to_string()
                .contains("minibatches")
        );
        let mut c = Config::preset(Preset::Paper);
        c.hidden = vec![64, 1000];
        assert!(c.validate().unwrap_err().to_string().contains("1000"));
    }
}
