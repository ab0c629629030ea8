//! Running statistics for observation and per-objective reward normalisation.

use super::config::RewardNorm;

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
    gamma: f64,
    clip: f64,
    dim: usize,
    stats: RunningMeanStd,
    /// Discounted return so far, per env and objective (mode `Return`).
    returns: Vec<f64>,
}

impl RewardNormalizer {
    pub fn new(mode: RewardNorm, dim: usize, num_envs: usize, gamma: f64, clip: f64) -> Self {
        Self {
            mode,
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
                for (k, r) in rewards.iter_mut().enumerate() {
                    let var = self.stats.var[k % self.dim];
                    *r = (*r / (var + EPS).sqrt()).clamp(-self.clip, self.clip);
                }
            }
            RewardNorm::Reward => {
                self.stats.update(rewards, done.len());
                self.stats.normalize(rewards, self.clip);
            }
        }
        for (i, &d) in done.iter().enumerate() {
            if d {
                self.returns[i * self.dim..(i + 1) * self.dim].fill(0.0);
            }
        }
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

    #[test]
    fn return_scaling_uses_the_discounted_return_and_resets_per_env() {
        let mut n = RewardNormalizer::new(RewardNorm::Return, 1, 2, 0.5, 100.0);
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
