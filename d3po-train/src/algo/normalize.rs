//! Running statistics for observation and per-objective reward normalisation.

use super::config::{NormScope, RewardNorm};
use anyhow::{bail, ensure};

const EPS: f64 = 1e-8;

/// Per-coordinate running mean and variance (Chan et al.'s parallel update,
/// as Gymnasium's `RunningMeanStd`, starting from a tiny pseudo-count).
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RunningMeanStd {
    pub mean: Vec<f64>,
    pub var: Vec<f64>,
    pub count: f64,
}

impl RunningMeanStd {
    pub fn new(dim: usize) -> Self {
        Self {
            mean: vec![0.0; dim],
            var: vec![1.0; dim],
            count: 1e-4,
        }
    }

    /// Checks deserialised statistics of `dim` coordinates: lengths, finite
    /// values, variances ≥ 0 and a positive count. The error names the field.
    pub fn check(&self, dim: usize) -> anyhow::Result<()> {
        for (name, xs) in [("mean", &self.mean), ("var", &self.var)] {
            ensure!(
                xs.len() == dim,
                "{name} has {} entries, expected {dim}",
                xs.len()
            );
            if let Some(i) = xs.iter().position(|x| !x.is_finite()) {
                bail!("{name}[{i}] = {} is not finite", xs[i]);
            }
        }
        if let Some(i) = self.var.iter().position(|&v| v < 0.0) {
            bail!("var[{i}] = {} is negative", self.var[i]);
        }
        ensure!(
            self.count.is_finite() && self.count > 0.0,
            "count = {} must be positive and finite",
            self.count
        );
        Ok(())
    }

    /// Adds `rows` samples (row-major `[rows × dim]`).
    pub fn update(&mut self, batch: &[f64], rows: usize) {
        let dim = self.mean.len();
        if rows == 0 || dim == 0 {
            return;
        }
        let n = rows as f64;
        for j in 0..dim {
            let col = (0..rows).map(|r| batch[r * dim + j]);
            let m = col.clone().sum::<f64>() / n;
            let v = col.map(|x| (x - m) * (x - m)).sum::<f64>() / n;
            let delta = m - self.mean[j];
            let total = self.count + n;
            self.mean[j] += delta * n / total;
            let m2 = self.var[j] * self.count + v * n + delta * delta * self.count * n / total;
            self.var[j] = m2 / total;
        }
        self.count += n;
    }

    /// `clip((x − μ) / √(σ² + ε))` in place: the same formula d3po-infer applies.
    pub fn normalize(&self, x: &mut [f64], clip: f64) {
        let dim = self.mean.len();
        for (k, v) in x.iter_mut().enumerate() {
            let j = k % dim;
            *v = ((*v - self.mean[j]) / (self.var[j] + EPS).sqrt()).clamp(-clip, clip);
        }
    }
}

/// Per-objective reward scaling for `num_envs` parallel envs.
#[derive(Clone, Debug, serde::Serialize, serde::Deserialize)]
pub struct RewardNormalizer {
    mode: RewardNorm,
    #[serde(default = "objective_scope")]
    scope: NormScope,
    gamma: f64,
    clip: f64,
    dim: usize,
    stats: RunningMeanStd,
    /// Discounted return so far, per env and objective (mode `Return`).
    returns: Vec<f64>,
}

fn objective_scope() -> NormScope {
    NormScope::Objective
}

impl RewardNormalizer {
    pub fn new(
        mode: RewardNorm,
        scope: NormScope,
        dim: usize,
        num_envs: usize,
        gamma: f64,
        clip: f64,
    ) -> Self {
        Self {
            mode,
            scope,
            gamma,
            clip,
            dim,
            stats: RunningMeanStd::new(dim),
            returns: vec![0.0; dim * num_envs],
        }
    }

    /// Updates the statistics with one vector step (`rewards` is
    /// `[num_envs × dim]`), rewrites it normalised, and forgets the return
    /// of envs whose episode ended.
    pub fn apply(&mut self, rewards: &mut [f64], done: &[bool]) {
        match self.mode {
            RewardNorm::None => {}
            RewardNorm::Return => {
                for (g, &r) in self.returns.iter_mut().zip(rewards.iter()) {
                    *g = self.gamma * *g + r;
                }
                self.stats.update(&self.returns, done.len());
                let shared = self.shared_var();
                for (k, r) in rewards.iter_mut().enumerate() {
                    let var = shared.unwrap_or(self.stats.var[k % self.dim]);
                    *r = (*r / (var + EPS).sqrt()).clamp(-self.clip, self.clip);
                }
            }
            RewardNorm::Reward => {
                self.stats.update(rewards, done.len());
                match self.shared_var() {
                    None => self.stats.normalize(rewards, self.clip),
                    Some(var) => {
                        for (k, r) in rewards.iter_mut().enumerate() {
                            let mean = self.stats.mean[k % self.dim];
                            *r = ((*r - mean) / (var + EPS).sqrt()).clamp(-self.clip, self.clip);
                        }
                    }
                }
            }
        }
        for (i, &d) in done.iter().enumerate() {
            if d {
                self.returns[i * self.dim..(i + 1) * self.dim].fill(0.0);
            }
        }
    }
}

impl RewardNormalizer {
    /// Checks a deserialised normaliser against `fresh`, the one the run's
    /// config builds: the same mode, scope, γ, clip and dimension, statistics
    /// of that dimension, and one finite return per env and objective. The
    /// error names the field.
    pub fn check_like(&self, fresh: &RewardNormalizer) -> anyhow::Result<()> {
        ensure!(
            (self.mode, self.scope) == (fresh.mode, fresh.scope),
            "mode/scope {:?}/{:?} differ from the config's {:?}/{:?}",
            self.mode,
            self.scope,
            fresh.mode,
            fresh.scope
        );
        for (name, got, want) in [
            ("gamma", self.gamma, fresh.gamma),
            ("clip", self.clip, fresh.clip),
        ] {
            ensure!(
                got == want,
                "{name} = {got} differs from the config's {want}"
            );
        }
        ensure!(
            self.dim == fresh.dim,
            "dim = {} differs from the env's {} objectives",
            self.dim,
            fresh.dim
        );
        ensure!(
            self.returns.len() == fresh.returns.len(),
            "returns has {} entries, expected {} (num_envs × objectives)",
            self.returns.len(),
            fresh.returns.len()
        );
        self.check_values()
    }

    /// Statistics of `dim` finite values (variances ≥ 0) and finite
    /// returns: what a checkpoint can store and a resume accepts.
    pub fn check_values(&self) -> anyhow::Result<()> {
        self.stats
            .check(self.dim)
            .map_err(|e| anyhow::anyhow!("stats.{e}"))?;
        if let Some(i) = self.returns.iter().position(|x| !x.is_finite()) {
            bail!("returns[{i}] = {} is not finite", self.returns[i]);
        }
        Ok(())
    }

    /// With a shared scope, the mean of the objectives' running variances.
    fn shared_var(&self) -> Option<f64> {
        (self.scope == NormScope::Shared)
            .then(|| self.stats.var.iter().sum::<f64>() / self.dim.max(1) as f64)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn batched_updates_equal_the_two_pass_statistics() {
        let data: Vec<f64> = (0..60)
            .map(|i| ((i * 37) % 11) as f64 * 0.5 - 1.0)
            .collect();
        let mut rms = RunningMeanStd::new(3);
        for chunk in data.chunks(9 * 3).collect::<Vec<_>>() {
            rms.update(chunk, chunk.len() / 3);
        }
        for j in 0..3 {
            let col: Vec<f64> = data.iter().skip(j).step_by(3).copied().collect();
            let m = col.iter().sum::<f64>() / col.len() as f64;
            let v = col.iter().map(|x| (x - m).powi(2)).sum::<f64>() / col.len() as f64;
            // The 1e-4 pseudo-count (mean 0, var 1) shifts the result by ~1e-5.
            assert!((rms.mean[j] - m).abs() < 1e-4 && (rms.var[j] - v).abs() < 1e-4);
        }
    }

    /// Objective 1 varies 10× more than objective 0. Per objective both come
    /// out at unit scale; with a shared scale objective 1 stays 10× larger.
    #[test]
    fn shared_scope_keeps_the_ratio_of_the_objectives() {
        for (scope, ratio) in [(NormScope::Objective, 1.0), (NormScope::Shared, 10.0)] {
            let mut n = RewardNormalizer::new(RewardNorm::Reward, scope, 2, 1, 0.99, 100.0);
            let mut last = vec![0.0; 2];
            for t in 0..2000 {
                let s = if t % 2 == 0 { 1.0 } else { -1.0 };
                let mut r = vec![5.0 + s, 50.0 + 10.0 * s];
                n.apply(&mut r, &[false]);
                last = r;
            }
            assert!(
                (last[1] / last[0] - ratio).abs() < 1e-3,
                "{scope:?}: {last:?} (expected a ratio of {ratio})"
            );
            assert!(last[0] < 0.0 && last[1] < 0.0, "centred: {last:?}");
        }
    }

    #[test]
    fn return_scaling_uses_the_discounted_return_and_resets_per_env() {
        let mut n =
            RewardNormalizer::new(RewardNorm::Return, NormScope::Objective, 1, 2, 0.5, 100.0);
        let mut r = vec![1.0, 2.0];
        n.apply(&mut r, &[true, false]);
        assert_eq!(
            n.returns,
            vec![0.0, 2.0],
            "env 0 ended: its return is forgotten"
        );
        let mut r2 = vec![1.0, 2.0];
        n.apply(&mut r2, &[false, false]);
        assert_eq!(n.returns, vec![1.0, 3.0]);
        // Scaled by the running std only, not centred: signs are kept.
        assert!(r2[0] > 0.0 && r2[1] > r2[0]);
    }
}
