//! The preference-conditioned actor π(a | s, ω) and the multi-head critic
//! V(s, ω) ∈ ℝᵈ (paper §4.1), both MLPs on `[normalised obs, ω]`.

use crate::nn::init::init_mlp;
use crate::nn::{Mlp, MlpCache, categorical, gaussian};
use rand::Rng;
use rand_distr::StandardNormal;

/// What the actor outputs.
#[derive(Clone, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
pub enum Head {
    /// Gaussian mean of `dim` actions, with a state-independent log-std.
    Gaussian { dim: usize },
    /// Logits of `n` actions.
    Categorical { n: usize },
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Actor {
    pub mlp: Mlp,
    pub head: Head,
    /// Log-std per action dimension (empty for a categorical head).
    pub log_std: Vec<f32>,
}

impl Actor {
    /// Orthogonal init: hidden gain √2, output gain 0.01 (CleanRL PPO).
    pub fn new(
        input: usize,
        hidden: &[usize],
        head: Head,
        log_std_init: f32,
        rng: &mut impl Rng,
    ) -> anyhow::Result<Self> {
        let out = match head {
            Head::Gaussian { dim } => dim,
            Head::Categorical { n } => n,
        };
        let sizes: Vec<usize> = std::iter::once(input)
            .chain(hidden.iter().copied())
            .chain([out])
            .collect();
        let mut mlp = Mlp::new(&sizes)?;
        init_mlp(&mut mlp, 2f64.sqrt(), 0.01, rng);
        let log_std = match head {
            Head::Gaussian { dim } => vec![log_std_init; dim],
            Head::Categorical { .. } => Vec::new(),
        };
        Ok(Self { mlp, head, log_std })
    }

    /// Width of one action row in rollout storage (1 for a categorical head).
    pub fn action_width(&self) -> usize {
        match self.head {
            Head::Gaussian { dim } => dim,
            Head::Categorical { .. } => 1,
        }
    }

    /// Samples one action per row of `out` (network outputs of the rows),
    /// writing the actions and their log-probabilities.
    pub fn sample(&self, out: &[f32], rng: &mut impl Rng, actions: &mut [f32], logp: &mut [f32]) {
        let k = self.mlp.output_dim();
        let w = self.action_width();
        let std = gaussian::DiagStd::new(&self.log_std);
        let sigma: Vec<f32> = self.log_std.iter().map(|l| l.exp()).collect();
        for (r, row) in out.chunks_exact(k).enumerate() {
            let a = &mut actions[r * w..(r + 1) * w];
            match self.head {
                Head::Gaussian { .. } => {
                    for ((ai, &m), &s) in a.iter_mut().zip(row).zip(&sigma) {
                        *ai = m + s * rng.sample::<f32, _>(StandardNormal);
                    }
                    logp[r] = gaussian::log_prob(a, row, &std) as f32;
                }
                Head::Categorical { n } => {
                    let mut lp = vec![0.0; n];
                    categorical::log_softmax(row, &mut lp);
                    let u: f64 = rng.random();
                    let mut acc = 0.0;
                    let mut pick = n - 1;
                    for (i, &l) in lp.iter().enumerate() {
                        acc += l.exp();
                        if u < acc {
                            pick = i;
                            break;
                        }
                    }
                    a[0] = pick as f32;
                    logp[r] = lp[pick] as f32;
                }
            }
        }
    }

    /// Forward pass over `rows` inputs.
    pub fn forward<'c>(&self, x: &[f32], rows: usize, cache: &'c mut MlpCache) -> &'c [f32] {
        self.mlp.forward(x, rows, cache)
    }
}

#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct Critic {
    pub mlp: Mlp,
}

impl Critic {
    /// One unweighted value head per objective; output gain 1.
    pub fn new(
        input: usize,
        hidden: &[usize],
        objectives: usize,
        rng: &mut impl Rng,
    ) -> anyhow::Result<Self> {
        let sizes: Vec<usize> = std::iter::once(input)
            .chain(hidden.iter().copied())
            .chain([objectives])
            .collect();
        let mut mlp = Mlp::new(&sizes)?;
        init_mlp(&mut mlp, 2f64.sqrt(), 1.0, rng);
        Ok(Self { mlp })
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use rand::SeedableRng;
    use rand_chacha::ChaCha8Rng;

    #[test]
    fn gaussian_samples_have_the_stated_spread_and_log_prob() {
        let mut rng = ChaCha8Rng::seed_from_u64(1);
        let actor = Actor::new(3, &[8], Head::Gaussian { dim: 2 }, -1.0, &mut rng).unwrap();
        let n = 20_000;
        let mean = [0.5f32, -0.5].repeat(n);
        let (mut a, mut lp) = (vec![0f32; 2 * n], vec![0f32; n]);
        actor.sample(&mean, &mut rng, &mut a, &mut lp);
        let s0: Vec<f64> = a.iter().step_by(2).map(|&x| x as f64).collect();
        let m = s0.iter().sum::<f64>() / n as f64;
        let sd = (s0.iter().map(|x| (x - m).powi(2)).sum::<f64>() / n as f64).sqrt();
        // σ = e^{-1} = 0.368; 5σ bounds on the sample mean and std.
        assert!((m - 0.5).abs() < 5.0 * 0.368 / (n as f64).sqrt(), "{m}");
        assert!((sd - 0.368).abs() < 0.01, "{sd}");
        let lp0 = gaussian::log_prob(&a[..2], &mean[..2], &gaussian::DiagStd::new(&actor.log_std));
        assert!((lp[0] as f64 - lp0).abs() < 1e-5);
    }

    #[test]
    fn categorical_sampling_frequencies_follow_softmax() {
        let mut rng = ChaCha8Rng::seed_from_u64(2);
        let actor = Actor::new(3, &[8], Head::Categorical { n: 3 }, 0.0, &mut rng).unwrap();
        let n = 30_000;
        let logits = [0.0f32, 1.0, -1.0].repeat(n);
        let (mut a, mut lp) = (vec![0f32; n], vec![0f32; n]);
        actor.sample(&logits, &mut rng, &mut a, &mut lp);
        let z: f64 = [0.0f64, 1.0, -1.0].iter().map(|v| v.exp()).sum();
        for (k, logit) in [0.0f64, 1.0, -1.0].iter().enumerate() {
            let p = logit.exp() / z;
            let freq = a.iter().filter(|&&x| x as usize == k).count() as f64 / n as f64;
            assert!(
                (freq - p).abs() < 5.0 * (p * (1.0 - p) / n as f64).sqrt(),
                "action {k}: {freq} vs {p}"
            );
        }
    }
}
