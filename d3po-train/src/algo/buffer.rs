//! One rollout: `T` steps of `N` envs, stored flat with sample index
//! `k = t·N + e` (time-major), each row carrying its own ω (Alg. 1 line 8).

#[derive(Clone, Debug, Default)]
pub struct Rollout {
    pub steps: usize,
    pub envs: usize,
    /// Objectives `d`.
    pub dim: usize,
    /// Network input width: normalised observation + ω.
    pub input_dim: usize,
    pub action_width: usize,
    /// `[B × input_dim]`: the normalised observation and ω the action was taken with.
    pub inputs: Vec<f32>,
    pub actions: Vec<f32>,
    pub logp: Vec<f32>,
    /// `[B × d]`
    pub omega: Vec<f32>,
    /// `[B × d]` normalised rewards.
    pub rewards: Vec<f32>,
    pub values: Vec<f32>,
    pub next_values: Vec<f32>,
    pub episode_end: Vec<bool>,
    pub adv: Vec<f32>,
    pub ret: Vec<f32>,
}

impl Rollout {
    pub fn new(
        steps: usize,
        envs: usize,
        dim: usize,
        input_dim: usize,
        action_width: usize,
    ) -> Self {
        let b = steps * envs;
        Self {
            steps,
            envs,
            dim,
            input_dim,
            action_width,
            inputs: vec![0.0; b * input_dim],
            actions: vec![0.0; b * action_width],
            logp: vec![0.0; b],
            omega: vec![0.0; b * dim],
            rewards: vec![0.0; b * dim],
            values: vec![0.0; b * dim],
            next_values: vec![0.0; b * dim],
            episode_end: vec![false; b],
            adv: vec![0.0; b * dim],
            ret: vec![0.0; b * dim],
        }
    }

    pub fn len(&self) -> usize {
        self.steps * self.envs
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// Copies the rows `idx` of a `[B × width]` field into `out`.
    pub fn gather(field: &[f32], width: usize, idx: &[usize], out: &mut Vec<f32>) {
        out.clear();
        for &k in idx {
            out.extend_from_slice(&field[k * width..(k + 1) * width]);
        }
    }
}
