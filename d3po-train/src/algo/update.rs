//! The D3PO update (Algorithm 1, lines 15–27), top to bottom.

use super::agent::{Actor, Critic, Head};
use super::buffer::{Minibatch, Rollout};
use super::config::NormScope;
use super::config::{Config, Scalarization};
use super::diagnostics::{cancellation_rate, conflict_prevalence};
use super::diversity;
use super::gae::{GaeInput, gae};
use super::rows::Rows;
use super::scalarize::{
    AdvScale, Surrogate, early_scalarization, late_stage_weighting, mid_vectorial_scalarization,
};
use crate::nn::gaussian::DiagStd;
use crate::nn::{Adam, MlpCache, categorical, clip_grad_norm, gaussian};
use rand::Rng;
use rand::seq::SliceRandom;
use serde::Serialize;

/// What one update did (one line of the metrics log, with the run's figures).
#[derive(Clone, Debug, Default, Serialize)]
pub struct UpdateStats {
    /// Per-minibatch figures, averaged over all minibatches of all epochs.
    #[serde(flatten)]
    pub minibatch_mean: MinibatchStats,
    /// App. E: batch mean of 1 − |ω·A| / Σ ω_i|A_i| on the raw advantages.
    pub advantage_cancellation: f64,
    /// App. E: fraction of objective pairs with negative gradient cosine
    /// (first minibatch, before any step).
    pub gradient_conflict: f64,
    /// Mean σ of the Gaussian head; 0 for a categorical head.
    pub mean_std: f64,
    /// Epochs run: `epochs`, or fewer when `target_kl` stopped the update.
    pub epochs: usize,
    /// Per objective, 1 − Var(G − V) / Var(G) of the rollout's values
    /// against its GAE returns, before the update (CleanRL's
    /// `explained_variance`); null where Var(G) = 0.
    pub explained_variance: Vec<Option<f64>>,
}

/// The figures of one minibatch step.
#[derive(Clone, Copy, Debug, Default, Serialize)]
pub struct MinibatchStats {
    pub policy_objective: f64,
    pub value_loss: f64,
    pub entropy: f64,
    pub diversity_loss: f64,
    pub approx_kl: f64,
    /// Fraction of (sample, surrogate) terms on the clipped branch, where the
    /// sample gives no gradient (with LSW, d terms per sample).
    pub clip_fraction: f64,
    /// CleanRL's `clipfrac`: fraction of samples with |ρ − 1| > ε, whatever
    /// the advantage's sign.
    pub ratio_clip_fraction: f64,
    /// Gradient norms before clipping.
    pub actor_grad_norm: f64,
    pub critic_grad_norm: f64,
}

impl MinibatchStats {
    /// Every field once. The destructuring has no `..`, so a field added to
    /// the struct and not here does not compile — the mean cannot skip it.
    fn fields_mut(&mut self) -> [&mut f64; 9] {
        let MinibatchStats {
            policy_objective,
            value_loss,
            entropy,
            diversity_loss,
            approx_kl,
            clip_fraction,
            ratio_clip_fraction,
            actor_grad_norm,
            critic_grad_norm,
        } = self;
        [
            policy_objective,
            value_loss,
            entropy,
            diversity_loss,
            approx_kl,
            clip_fraction,
            ratio_clip_fraction,
            actor_grad_norm,
            critic_grad_norm,
        ]
    }
}

/// Sum, then divide: the mean of the minibatch figures of one update.
#[derive(Default)]
struct MeanStats {
    sum: MinibatchStats,
    count: f64,
}

impl MeanStats {
    fn add(&mut self, mut m: MinibatchStats) {
        for (s, v) in self.sum.fields_mut().into_iter().zip(m.fields_mut()) {
            *s += *v;
        }
        self.count += 1.0;
    }

    fn mean(mut self) -> MinibatchStats {
        let n = self.count;
        for s in self.sum.fields_mut() {
            *s /= n;
        }
        self.sum
    }
}

/// Actor, critic and their optimisers (separate Adams; the critic steps first
/// in each minibatch, as in Alg. 1 and the authors' code).
#[derive(Clone, serde::Serialize, serde::Deserialize)]
pub struct Learner {
    pub actor: Actor,
    pub critic: Critic,
    actor_opt: Adam,
    log_std_opt: Adam,
    critic_opt: Adam,
}

/// Minibatch working buffers, reused across the minibatches of an update.
#[derive(Default)]
struct Scratch {
    mb: Minibatch,
    /// The minibatch inputs, then the same rows with ω replaced by ω' (the
    /// diversity branch): both branches go through one forward/backward pass.
    inputs_both: Rows,
    omega_perturbed: Rows,
    actor_cache: MlpCache,
    critic_cache: MlpCache,
    actor_grads: Vec<f32>,
    critic_grads: Vec<f32>,
}

impl Learner {
    pub fn new(actor: Actor, critic: Critic, lr: f64) -> Self {
        let lr = lr as f32;
        Self {
            actor_opt: Adam::new(actor.mlp.params().len(), lr),
            log_std_opt: Adam::new(actor.log_std.len(), lr),
            critic_opt: Adam::new(critic.mlp.params().len(), lr),
            actor,
            critic,
        }
    }

    /// The three optimisers with their field names and the parameter count
    /// each must cover, for checking a deserialised learner.
    pub fn optimisers(&self) -> [(&'static str, &Adam, usize); 3] {
        [
            ("actor_opt", &self.actor_opt, self.actor.mlp.params().len()),
            ("log_std_opt", &self.log_std_opt, self.actor.log_std.len()),
            (
                "critic_opt",
                &self.critic_opt,
                self.critic.mlp.params().len(),
            ),
        ]
    }

    /// The actor's current learning rate (all three optimisers share it).
    pub fn lr(&self) -> f64 {
        self.actor_opt.lr as f64
    }

    /// Sets the learning rate of all three optimisers (annealing).
    pub fn set_lr(&mut self, lr: f64) {
        for opt in [
            &mut self.actor_opt,
            &mut self.log_std_opt,
            &mut self.critic_opt,
        ] {
            opt.lr = lr as f32;
        }
    }

    pub fn update(&mut self, roll: &mut Rollout, cfg: &Config, rng: &mut impl Rng) -> UpdateStats {
        // Per-objective GAE on the unweighted (normalised) rewards (§4.2, Alg. 1 line 15).
        let input = GaeInput {
            rewards: &roll.rewards,
            values: &roll.values,
            next_values: &roll.next_values,
            episode_end: &roll.episode_end,
            envs: roll.envs,
        };
        let (mut adv, mut ret) = (roll.adv.clone(), roll.ret.clone());
        gae(&input, cfg.gamma, cfg.gae_lambda, &mut adv, &mut ret);
        roll.adv = adv;
        roll.ret = ret;
        let mut stats = UpdateStats {
            advantage_cancellation: cancellation_rate(&roll.adv, &roll.omega),
            explained_variance: explained_variance(&roll.values, &roll.ret),
            ..UpdateStats::default()
        };

        // K epochs over shuffled minibatches: critic step, then actor step (Alg. 1 lines 16–27).
        let mut s = Scratch::default();
        let mut order: Vec<usize> = (0..roll.len()).collect();
        let mb = cfg.minibatch_size().max(1);
        let mut mean = MeanStats::default();
        for epoch in 0..cfg.epochs {
            order.shuffle(rng);
            let mut epoch_kl = MeanStats::default();
            for (m, idx) in order.chunks(mb).enumerate() {
                s.mb.gather(roll, idx);
                if epoch == 0 && m == 0 {
                    stats.gradient_conflict = self.gradient_conflict(&mut s, cfg);
                }
                let (value_loss, critic_grad_norm) = self.critic_step(&mut s, cfg);
                let actor = self.actor_step(&mut s, cfg, rng);
                let figures = MinibatchStats {
                    value_loss,
                    critic_grad_norm,
                    ..actor
                };
                mean.add(figures);
                epoch_kl.add(figures);
            }
            stats.epochs = epoch + 1;
            // KL early stop (CleanRL's target_kl): once this epoch moved the
            // policy this far from the rollout's, the next would leave the
            // trust region the clip only approximates.
            if cfg
                .target_kl
                .is_some_and(|target| epoch_kl.mean().approx_kl > target)
            {
                break;
            }
        }
        stats.minibatch_mean = mean.mean();
        let stds: Vec<f64> = self
            .actor
            .log_std
            .iter()
            .map(|l| (*l as f64).exp())
            .collect();
        stats.mean_std = if stds.is_empty() {
            0.0
        } else {
            stds.iter().sum::<f64>() / stds.len() as f64
        };
        stats
    }
}

/// Per objective: 1 − Var(G − V)/Var(G) (population variances, as NumPy).
fn explained_variance(values: &Rows, returns: &Rows) -> Vec<Option<f64>> {
    let var = |x: &[f64]| {
        let m = x.iter().sum::<f64>() / x.len().max(1) as f64;
        x.iter().map(|v| (v - m) * (v - m)).sum::<f64>() / x.len().max(1) as f64
    };
    (0..returns.width())
        .map(|i| {
            let g: Vec<f64> = returns.column(i).map(f64::from).collect();
            let resid: Vec<f64> = g
                .iter()
                .zip(values.column(i))
                .map(|(g, v)| g - v as f64)
                .collect();
            let var_g = var(&g);
            (var_g > 0.0).then(|| 1.0 - var(&resid) / var_g)
        })
        .collect()
}

/// The actor loss and its gradient (parameters, log-std).
// `loss` is what the gradient check differentiates numerically.
#[cfg_attr(not(test), allow(dead_code))]
struct ActorGradients {
    loss: f64,
    params: Vec<f32>,
    log_std: Vec<f32>,
    /// The loss terms and diagnostics (no gradient norms yet).
    figures: MinibatchStats,
}

impl Learner {
    /// Critic: L = c_v · mean_t (1/d) Σ_i (V_i(s, ω) − G_i)² on the unweighted
    /// returns (Alg. 1 lines 19–21); returns (loss, gradient norm before clipping).
    fn critic_step(&mut self, s: &mut Scratch, cfg: &Config) -> (f64, f64) {
        let (rows, d) = (s.mb.len(), s.mb.ret.width());
        let v = self
            .critic
            .mlp
            .forward(s.mb.inputs.as_slice(), rows, &mut s.critic_cache);
        let scale = cfg.value_coef / (rows * d) as f64;
        let mut loss = 0.0;
        let d_v: Vec<f32> = v
            .iter()
            .zip(s.mb.ret.as_slice())
            .map(|(&v, &g)| {
                let e = v as f64 - g as f64;
                loss += scale * e * e;
                (2.0 * scale * e) as f32
            })
            .collect();
        let grads = &mut s.critic_grads;
        grads.clear();
        grads.resize(self.critic.mlp.params().len(), 0.0);
        self.critic.mlp.backward(&mut s.critic_cache, &d_v, grads);
        let norm = clip_grad_norm(&mut [grads], cfg.max_grad_norm);
        self.critic_opt.step(self.critic.mlp.params_mut(), grads);
        (loss, norm)
    }

    /// Actor step: gradients of the actor loss, global-norm clip, Adam.
    fn actor_step(&mut self, s: &mut Scratch, cfg: &Config, rng: &mut impl Rng) -> MinibatchStats {
        let mut g = self.actor_gradients(s, cfg, rng);
        let actor_grad_norm =
            clip_grad_norm(&mut [&mut g.params, &mut g.log_std], cfg.max_grad_norm);
        self.actor_opt.step(self.actor.mlp.params_mut(), &g.params);
        self.log_std_opt.step(&mut self.actor.log_std, &g.log_std);
        if let Some(floor) = cfg.log_std_min {
            // A floor, not a reparametrisation: the gradient above it is unchanged.
            let floor = floor as f32;
            self.actor
                .log_std
                .iter_mut()
                .for_each(|l| *l = l.max(floor));
        }
        s.actor_grads = g.params; // the buffer, for the next minibatch
        MinibatchStats {
            actor_grad_norm,
            ..g.figures
        }
    }

    /// Actor loss L = −Σ_i ω_i L_clip^(i) − β H + λ_div L_div (Eq. 3, Alg. 1
    /// lines 22–26) and its gradient.
    fn actor_gradients(&self, s: &mut Scratch, cfg: &Config, rng: &mut impl Rng) -> ActorGradients {
        let rows = s.mb.len();
        let k = self.actor.mlp.output_dim();
        let diversity_on = cfg.div_lambda > 0.0;

        // Forward pass: rows 0..B on (s, ω); with the diversity term also rows
        // B..2B on (s, ω') with ω' = Π_Δ(ω + N(0, σ²)) (Eq. 2), so one forward
        // and one backward pass serve both branches.
        let all = if diversity_on {
            self.perturb_preferences(s, cfg, rng);
            let out =
                self.actor
                    .mlp
                    .forward(s.inputs_both.as_slice(), 2 * rows, &mut s.actor_cache);
            out.to_vec()
        } else {
            self.actor
                .mlp
                .forward(s.mb.inputs.as_slice(), rows, &mut s.actor_cache)
                .to_vec()
        };
        let (out, out_perturbed) = all.split_at(rows * k);
        // σ-dependent terms once per minibatch (log σ only moves at the Adam step).
        let std = DiagStd::new(&self.actor.log_std);
        let ratio = self.ratios(&std, out, &s.mb.actions, &s.mb.logp_old);
        let approx_kl = ratio.iter().map(|&r| (r - 1.0) - r.ln()).sum::<f64>() / rows as f64;
        let ratio_clip_fraction = ratio
            .iter()
            .filter(|&&r| (r - 1.0).abs() > cfg.clip)
            .count() as f64
            / rows as f64;

        // Surrogate: where ω meets the clip (ES, MVS or LSW).
        let sur = surrogate(cfg, &ratio, &s.mb.adv, &s.mb.omega);

        // ∂L/∂(network output) and ∂L/∂log σ, accumulated term by term.
        // −J: ∂(−J)/∂log π_t = −(∂J/∂ρ_t) ρ_t.
        let (mut d_out, mut d_log_std) =
            self.log_prob_output_grads(&std, out, &s.mb.actions, &sur.d_ratio, &ratio, -1.0);
        // Entropy bonus −β H.
        let entropy = match self.actor.head {
            Head::Gaussian { .. } => {
                // State-independent std: H = Σ_j log σ_j + const, ∂H/∂log σ_j = 1.
                d_log_std
                    .iter_mut()
                    .for_each(|g| *g -= cfg.entropy_coef as f32);
                gaussian::entropy(&self.actor.log_std)
            }
            Head::Categorical { n } => {
                let mut lp = vec![0.0; n];
                let mut h = 0.0;
                for (o, g) in out.chunks_exact(k).zip(d_out.chunks_exact_mut(k)) {
                    categorical::log_softmax(o, &mut lp);
                    h += categorical::entropy(&lp) / rows as f64;
                    categorical::entropy_grad(&lp, -cfg.entropy_coef / rows as f64, g);
                }
                h
            }
        };

        // Diversity (Eq. 2) between the two branches.
        let mut diversity_loss = 0.0;
        if diversity_on {
            d_out.resize(2 * rows * k, 0.0);
            let (d_out, d_out_perturbed) = d_out.split_at_mut(rows * k);
            diversity_loss =
                self.diversity(s, cfg, &std, out, out_perturbed, d_out, d_out_perturbed);
        }

        // Backward through both branches at once.
        let mut params = std::mem::take(&mut s.actor_grads);
        params.clear();
        params.resize(self.actor.mlp.params().len(), 0.0);
        self.actor
            .mlp
            .backward(&mut s.actor_cache, &d_out, &mut params);
        let loss = -sur.objective - cfg.entropy_coef * entropy + cfg.div_lambda * diversity_loss;
        ActorGradients {
            loss,
            params,
            log_std: d_log_std,
            figures: MinibatchStats {
                policy_objective: sur.objective,
                entropy,
                diversity_loss,
                approx_kl,
                clip_fraction: sur.clip_fraction,
                ratio_clip_fraction,
                ..MinibatchStats::default()
            },
        }
    }

    /// Draws ω'_t = Π_Δ(ω_t + N(0, σ²)) for every row into `s.omega_perturbed`
    /// and writes `s.inputs_both`: the minibatch inputs, then the same rows with ω'.
    fn perturb_preferences(&self, s: &mut Scratch, cfg: &Config, rng: &mut impl Rng) {
        let (rows, d) = (s.mb.len(), s.mb.omega.width());
        s.omega_perturbed.clone_from(&s.mb.omega);
        for (w, w2) in s.mb.omega.iter().zip(s.omega_perturbed.iter_mut()) {
            diversity::perturb(w, cfg.div_noise, rng, w2);
        }
        s.inputs_both.clone_from(&s.mb.inputs);
        s.inputs_both.extend(&s.mb.inputs);
        for (t, w2) in s.omega_perturbed.iter().enumerate() {
            // ω is the last d inputs of each row.
            let x = s.inputs_both.row_mut(rows + t);
            let width = x.len();
            x[width - d..].copy_from_slice(w2);
        }
    }

    /// L_div (Eq. 2) between the outputs `out` (branch ω) and `out2` (branch
    /// ω'); adds λ_div ∂L_div/∂output to `d_out` and `d_out_perturbed`.
    #[allow(clippy::too_many_arguments)]
    fn diversity(
        &self,
        s: &Scratch,
        cfg: &Config,
        std: &DiagStd,
        out: &[f32],
        out2: &[f32],
        d_out: &mut [f32],
        d_out_perturbed: &mut [f32],
    ) -> f64 {
        let k = self.actor.mlp.output_dim();
        let n_act = match self.actor.head {
            Head::Gaussian { dim } => dim,
            Head::Categorical { n } => n,
        };
        let (mut lp, mut lq) = (vec![0.0; n_act], vec![0.0; n_act]);
        let kl_inv_var = std.kl_inv_var(cfg.div_std_floor);
        let pairs = || out.chunks_exact(k).zip(out2.chunks_exact(k));
        let kl: Vec<f64> = pairs()
            .map(|(a, b)| match self.actor.head {
                Head::Gaussian { .. } => gaussian::kl_shared_std(a, b, &kl_inv_var),
                Head::Categorical { .. } => {
                    categorical::log_softmax(a, &mut lp);
                    categorical::log_softmax(b, &mut lq);
                    categorical::kl(&lp, &lq)
                }
            })
            .collect();
        let (loss, d_kl) =
            diversity::loss_and_grad(&kl, &s.mb.omega, &s.omega_perturbed, cfg.div_alpha);
        let grads = d_out
            .chunks_exact_mut(k)
            .zip(d_out_perturbed.chunks_exact_mut(k));
        for (((a, b), (ga, gb)), &d_kl) in pairs().zip(grads).zip(&d_kl) {
            let scale = cfg.div_lambda * d_kl;
            match self.actor.head {
                Head::Gaussian { .. } => {
                    gaussian::kl_shared_std_grad(a, b, &kl_inv_var, scale, ga, gb)
                }
                Head::Categorical { .. } => {
                    categorical::log_softmax(a, &mut lp);
                    categorical::log_softmax(b, &mut lq);
                    categorical::kl_grad(&lp, &lq, scale, ga, gb);
                }
            }
        }
        loss
    }

    /// log π(a_t | s_t, ω_t) for each row of network outputs.
    fn log_probs(&self, std: &DiagStd, out: &[f32], actions: &Rows) -> Vec<f64> {
        let k = self.actor.mlp.output_dim();
        match self.actor.head {
            Head::Gaussian { .. } => out
                .chunks_exact(k)
                .zip(actions.iter())
                .map(|(o, a)| gaussian::log_prob(a, o, std))
                .collect(),
            Head::Categorical { n } => {
                let mut lp = vec![0.0; n];
                out.chunks_exact(k)
                    .zip(actions.iter())
                    .map(|(o, a)| {
                        categorical::log_softmax(o, &mut lp);
                        lp[a[0] as usize]
                    })
                    .collect()
            }
        }
    }

    /// The ratios ρ_t = π(a_t|s_t,ω_t) / π_old(a_t|s_t,ω_t) for the network
    /// outputs `out` of the minibatch rows.
    fn ratios(&self, std: &DiagStd, out: &[f32], actions: &Rows, logp_old: &Rows) -> Vec<f64> {
        self.log_probs(std, out, actions)
            .iter()
            .zip(logp_old.as_slice())
            .map(|(&l, &o)| (l - o as f64).exp())
            .collect()
    }

    /// Gradients with respect to the network outputs and the log-std of
    /// `sign · Σ_t J(ρ_t)` for a surrogate with ∂J/∂ρ_t = `d_ratio[t]`:
    /// through ρ = exp(log π − log π_old), ∂/∂log π_t = d_ratio[t] · ρ_t.
    fn log_prob_output_grads(
        &self,
        std: &DiagStd,
        out: &[f32],
        actions: &Rows,
        d_ratio: &[f64],
        ratio: &[f64],
        sign: f64,
    ) -> (Vec<f32>, Vec<f32>) {
        let k = self.actor.mlp.output_dim();
        let mut d_out = vec![0.0f32; out.len()];
        let mut d_log_std = vec![0.0f32; self.actor.log_std.len()];
        let mut lp = Vec::new();
        let rows = out.chunks_exact(k).zip(d_out.chunks_exact_mut(k));
        for (t, ((o, g), a)) in rows.zip(actions.iter()).enumerate() {
            let scale = sign * d_ratio[t] * ratio[t];
            match self.actor.head {
                Head::Gaussian { .. } => {
                    gaussian::log_prob_grad(a, o, std, scale, g, &mut d_log_std);
                }
                Head::Categorical { n } => {
                    lp.resize(n, 0.0);
                    categorical::log_softmax(o, &mut lp);
                    categorical::log_prob_grad(&lp, a[0] as usize, scale, g);
                }
            }
        }
        (d_out, d_log_std)
    }

    /// App. E: gradients of each objective's own clipped surrogate
    /// (normalised advantage, unweighted), pairwise cosine < 0 counted.
    fn gradient_conflict(&self, s: &mut Scratch, cfg: &Config) -> f64 {
        let (rows, d) = (s.mb.len(), s.mb.omega.width());
        if d < 2 {
            return 0.0;
        }
        let out = self
            .actor
            .mlp
            .forward(s.mb.inputs.as_slice(), rows, &mut s.actor_cache)
            .to_vec();
        let std = DiagStd::new(&self.actor.log_std);
        let ratio = self.ratios(&std, &out, &s.mb.actions, &s.mb.logp_old);
        let mut grads = Vec::with_capacity(d);
        for i in 0..d {
            // Objective i alone: ω = e_i in the LSW surrogate.
            let mut one_hot = Rows::zeros(rows, d);
            one_hot.iter_mut().for_each(|w| w[i] = 1.0);
            let sur = late_stage_weighting(
                &ratio,
                s.mb.adv.as_slice(),
                one_hot.as_slice(),
                d,
                cfg.clip,
                AdvScale::PerObjective,
            );
            let (d_out, d_log_std) =
                self.log_prob_output_grads(&std, &out, &s.mb.actions, &sur.d_ratio, &ratio, 1.0);
            let mut g = vec![0.0; self.actor.mlp.params().len()];
            self.actor.mlp.backward(&mut s.actor_cache, &d_out, &mut g);
            g.extend_from_slice(&d_log_std);
            grads.push(g);
        }
        conflict_prevalence(&grads)
    }
}

/// Dispatches to the configured scalarisation.
fn surrogate(cfg: &Config, ratio: &[f64], adv: &Rows, omega: &Rows) -> Surrogate {
    let (adv, omega, d) = (adv.as_slice(), omega.as_slice(), adv.width());
    match cfg.scalarization {
        Scalarization::Es => early_scalarization(ratio, adv, omega, d, cfg.clip, cfg.norm_adv),
        Scalarization::Mvs => mid_vectorial_scalarization(ratio, adv, omega, d, cfg.clip),
        Scalarization::Lsw => {
            let scale = match (cfg.norm_adv, cfg.adv_scope) {
                (false, _) => AdvScale::Raw,
                (true, NormScope::Objective) => AdvScale::PerObjective,
                (true, NormScope::Shared) => AdvScale::Shared,
            };
            late_stage_weighting(ratio, adv, omega, d, cfg.clip, scale)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::algo::config::Preset;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    /// A minibatch whose old policy differs from the current one, so ratios
    /// spread on both sides of the clip range.
    fn batch(actor: &Actor, rows: usize, d: usize, rng: &mut ChaCha8Rng) -> Scratch {
        let width = actor.mlp.input_dim();
        let mut s = Scratch::default();
        let mb = &mut s.mb;
        (mb.inputs, mb.omega, mb.adv) =
            (Rows::zeros(0, width), Rows::zeros(0, d), Rows::zeros(0, d));
        for _ in 0..rows {
            let mut w: Vec<f32> = (0..d).map(|_| rng.random::<f32>() + 0.05).collect();
            let sum: f32 = w.iter().sum();
            w.iter_mut().for_each(|x| *x /= sum);
            let mut x: Vec<f32> = (0..width - d)
                .map(|_| rng.random::<f32>() * 2.0 - 1.0)
                .collect();
            x.extend_from_slice(&w);
            mb.inputs.push(&x);
            mb.omega.push(&w);
            let a: Vec<f32> = (0..d).map(|_| rng.random::<f32>() * 2.0 - 1.0).collect();
            mb.adv.push(&a);
        }
        let out = actor
            .mlp
            .forward(mb.inputs.as_slice(), rows, &mut s.actor_cache)
            .to_vec();
        let mut actions = vec![0.0; rows * actor.action_width()];
        let mut logp = vec![0.0; rows];
        actor.sample(&out, rng, &mut actions, &mut logp);
        mb.actions = Rows::from_flat(actions, actor.action_width());
        let logp_old = logp
            .iter()
            .map(|l| l + (rng.random::<f32>() - 0.5) * 1.0)
            .collect();
        mb.logp_old = Rows::from_flat(logp_old, 1);
        s
    }

    fn check_gradients(head: Head, scalarization: Scalarization, div_lambda: f64) {
        let mut rng = ChaCha8Rng::seed_from_u64(11);
        let d = 3;
        let actor = Actor::new(2 + d, &[6], head.clone(), -0.3, &mut rng).unwrap();
        let critic = Critic::new(2 + d, &[4], d, &mut rng).unwrap();
        let mut learner = Learner::new(actor, critic, 1e-3);
        // A larger output gain than the 0.01 init, so the policy depends on ω.
        let (w_at, b_at) = learner.actor.mlp.layer_offsets(1);
        learner.actor.mlp.params_mut()[w_at..b_at]
            .iter_mut()
            .for_each(|p| *p *= 80.0);
        let mut cfg = Config::preset(Preset::Paper);
        cfg.scalarization = scalarization;
        cfg.entropy_coef = 0.01;
        cfg.div_lambda = div_lambda;
        cfg.div_std_floor = 1e-3; // below σ: the floor is inactive
        let mut s = batch(&learner.actor, 16, d, &mut rng);
        let loss_at = |l: &Learner, s: &mut Scratch| {
            l.actor_gradients(s, &cfg, &mut ChaCha8Rng::seed_from_u64(5))
                .loss
        };
        let g = learner.actor_gradients(&mut s, &cfg, &mut ChaCha8Rng::seed_from_u64(5));
        let cf = g.figures.clip_fraction;
        assert!(
            cf > 0.0 && cf < 1.0,
            "both branches exercised: clip fraction {cf}"
        );
        let h = 2e-3f32;
        let n = learner.actor.mlp.params().len();
        for i in (0..n).step_by(3) {
            let p0 = learner.actor.mlp.params()[i];
            learner.actor.mlp.params_mut()[i] = p0 + h;
            let up = loss_at(&learner, &mut s);
            learner.actor.mlp.params_mut()[i] = p0 - h;
            let dn = loss_at(&learner, &mut s);
            learner.actor.mlp.params_mut()[i] = p0;
            let num = (up - dn) / (2.0 * h as f64);
            let ana = g.params[i] as f64;
            assert!(
                (num - ana).abs() <= 2e-3 + 3e-2 * ana.abs(),
                "{head:?} {scalarization:?} λ={div_lambda} param {i}: analytic {ana} vs numeric {num}"
            );
        }
        // The log-std gets no gradient from the diversity term (stop-gradient), so
        // it is checked against the loss without it.
        if div_lambda == 0.0 {
            for j in 0..learner.actor.log_std.len() {
                let l0 = learner.actor.log_std[j];
                learner.actor.log_std[j] = l0 + h;
                let up = loss_at(&learner, &mut s);
                learner.actor.log_std[j] = l0 - h;
                let dn = loss_at(&learner, &mut s);
                learner.actor.log_std[j] = l0;
                let num = (up - dn) / (2.0 * h as f64);
                assert!(
                    (num - g.log_std[j] as f64).abs() <= 2e-3 + 3e-2 * num.abs(),
                    "log_std {j}: {} vs {num}",
                    g.log_std[j]
                );
            }
        }
    }

    #[test]
    fn actor_gradients_match_finite_differences() {
        for head in [Head::Gaussian { dim: 2 }, Head::Categorical { n: 4 }] {
            for sc in [Scalarization::Es, Scalarization::Mvs, Scalarization::Lsw] {
                check_gradients(head.clone(), sc, 0.0);
            }
            check_gradients(head, Scalarization::Lsw, 0.5);
        }
    }

    #[test]
    fn explained_variance_by_hand() {
        // Objective 0: G = 1..4, V = (1, 2, 3, 3): residual variance 0.1875,
        // Var(G) = 1.25 → 0.85. Objective 1: V = G → 1. Objective 2: G constant → none.
        let returns = Rows::from_flat(
            vec![1.0, 5.0, 2.0, 2.0, 6.0, 2.0, 3.0, 7.0, 2.0, 4.0, 8.0, 2.0],
            3,
        );
        let values = Rows::from_flat(
            vec![1.0, 5.0, 0.0, 2.0, 6.0, 1.0, 3.0, 7.0, 2.0, 3.0, 8.0, 3.0],
            3,
        );
        let ev = explained_variance(&values, &returns);
        assert!((ev[0].unwrap() - 0.85).abs() < 1e-12, "{ev:?}");
        assert_eq!(ev[1], Some(1.0));
        assert_eq!(ev[2], None);
    }

    /// A rollout of random inputs, actions sampled from `actor`, random
    /// rewards and values: enough for `update` to move the policy.
    fn random_rollout(
        actor: &Actor,
        steps: usize,
        envs: usize,
        d: usize,
        rng: &mut ChaCha8Rng,
    ) -> Rollout {
        let width = actor.mlp.input_dim();
        let mut roll = Rollout::new(steps, envs, d, width, actor.action_width());
        for k in 0..roll.len() {
            let mut w: Vec<f32> = (0..d).map(|_| rng.random::<f32>() + 0.05).collect();
            let sum: f32 = w.iter().sum();
            w.iter_mut().for_each(|x| *x /= sum);
            let x = roll.inputs.row_mut(k);
            for v in x[..width - d].iter_mut() {
                *v = rng.random::<f32>() * 2.0 - 1.0;
            }
            x[width - d..].copy_from_slice(&w);
            roll.omega.row_mut(k).copy_from_slice(&w);
            for r in roll.rewards.row_mut(k) {
                *r = rng.random::<f32>() * 2.0 - 1.0;
            }
            roll.episode_end[k] = rng.random::<f32>() < 0.05;
        }
        let mut cache = MlpCache::default();
        let out = actor
            .mlp
            .forward(roll.inputs.as_slice(), roll.len(), &mut cache)
            .to_vec();
        let mut logp = vec![0.0; roll.len()];
        let mut actions = vec![0.0; roll.len() * actor.action_width()];
        actor.sample(&out, rng, &mut actions, &mut logp);
        roll.actions = Rows::from_flat(actions, actor.action_width());
        roll.logp = Rows::from_flat(logp, 1);
        roll
    }

    /// One update of a small Gaussian learner (seed 21, 2 objectives,
    /// `actions` dimensions) on a random rollout of 2 envs × 64 steps in 4
    /// minibatches × 10 epochs, with `lr` and `tweak` applied to the config.
    fn small_update(
        actions: usize,
        lr: f64,
        tweak: impl Fn(&mut Config),
    ) -> (UpdateStats, Learner) {
        let mut rng = ChaCha8Rng::seed_from_u64(21);
        let d = 2;
        let head = Head::Gaussian { dim: actions };
        let actor = Actor::new(3 + d, &[8], head, 0.0, &mut rng).unwrap();
        let critic = Critic::new(3 + d, &[8], d, &mut rng).unwrap();
        let mut learner = Learner::new(actor, critic, lr);
        let mut roll = random_rollout(&learner.actor, 64, 2, d, &mut rng);
        let mut cfg = Config::preset(Preset::Paper);
        (cfg.num_envs, cfg.rollout_steps, cfg.minibatches, cfg.epochs) = (2, 64, 4, 10);
        tweak(&mut cfg);
        let stats = learner.update(&mut roll, &cfg, &mut rng);
        (stats, learner)
    }

    /// `target_kl` stops the epochs after the first whose mean approximate
    /// KL exceeds it; without one (or one never reached) every epoch runs and
    /// the result is the same bit for bit.
    #[test]
    fn target_kl_stops_the_epochs_early() {
        let run = |target_kl: Option<f64>| {
            let (stats, learner) = small_update(2, 3e-3, |cfg| cfg.target_kl = target_kl);
            (stats, learner.actor.mlp.params().to_vec())
        };
        let (all, params_all) = run(None);
        assert_eq!(all.epochs, 10);
        assert!(all.minibatch_mean.approx_kl > 0.0);
        let (never, params_never) = run(Some(1e9));
        assert_eq!(never.epochs, 10);
        assert_eq!(
            params_never, params_all,
            "an unreached target changes nothing"
        );
        // Below the first epoch's KL (> 0: its minibatches after the first
        // are measured after a step): one epoch only.
        let (one, params_one) = run(Some(1e-12));
        assert_eq!(one.epochs, 1);
        assert_ne!(params_one, params_all);
    }

    /// `log_std_min` holds the log-std at its floor where the update would
    /// push it lower, and a floor never reached changes nothing.
    #[test]
    fn log_std_min_is_a_floor() {
        let run = |log_std_min: Option<f64>| {
            let (_, learner) = small_update(3, 3e-2, |cfg| cfg.log_std_min = log_std_min);
            learner.actor.log_std.clone()
        };
        let free = run(None);
        let lowest = free.iter().copied().fold(f32::INFINITY, f32::min);
        assert!(
            lowest < -0.1,
            "the set-up must push a log-std down: {free:?}"
        );
        let floor = lowest / 2.0;
        let held = run(Some(floor as f64));
        assert!(held.iter().all(|&l| l >= floor), "{held:?} under {floor}");
        assert!(held.contains(&floor), "{held:?} never at {floor}");
        assert_eq!(run(Some(-20.0)), free, "an unreached floor changes nothing");
    }

    #[test]
    fn critic_step_reduces_its_loss_on_a_fixed_batch() {
        let mut rng = ChaCha8Rng::seed_from_u64(3);
        let d = 2;
        let actor = Actor::new(3 + d, &[8], Head::Gaussian { dim: 1 }, 0.0, &mut rng).unwrap();
        let critic = Critic::new(3 + d, &[16], d, &mut rng).unwrap();
        let mut learner = Learner::new(actor, critic, 1e-2);
        let cfg = Config::preset(Preset::Paper);
        let mut s = batch(&learner.actor, 32, d, &mut rng);
        // Targets: a smooth function of the inputs, different per objective.
        let targets = s.mb.inputs.iter().flat_map(|x| [x[0] + x[3], x[1] * x[4]]);
        s.mb.ret = Rows::from_flat(targets.collect(), d);
        let first = learner.critic_step(&mut s, &cfg).0;
        let mut last = first;
        for _ in 0..300 {
            last = learner.critic_step(&mut s, &cfg).0;
        }
        assert!(last < 0.1 * first, "critic loss {first} → {last}");
    }
}
