//! One rollout of `T` steps of `N` envs, and the minibatches drawn from it.
//! Sample `k = t·N + e` (time-major) is row `k` of every field; each row
//! carries its own ω (Alg. 1 line 8).

use super::rows::Rows;
use std::ops::Range;

#[derive(Clone, Debug, Default)]
pub struct Rollout {
    pub steps: usize,
    pub envs: usize,
    /// The normalised observation and ω each action was taken with (the network input).
    pub inputs: Rows,
    /// The sampled actions (pre-squash; a categorical action as one index).
    pub actions: Rows,
    /// log π_old(a | s, ω), width 1.
    pub logp: Rows,
    pub omega: Rows,
    /// Normalised reward vectors.
    pub rewards: Rows,
    /// V(s, ω), one entry per objective.
    pub values: Rows,
    /// The bootstrap target V(s′, ω) of each row (0 after a terminal state).
    pub next_values: Rows,
    /// The episode ended after this row's step (terminated or truncated).
    pub episode_end: Vec<bool>,
    /// Per-objective GAE advantages and returns (written by the update).
    pub adv: Rows,
    pub ret: Rows,
}

impl Rollout {
    /// Zeroed storage; `dim` objectives, network inputs of `input_dim`.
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
            inputs: Rows::zeros(b, input_dim),
            actions: Rows::zeros(b, action_width),
            logp: Rows::zeros(b, 1),
            omega: Rows::zeros(b, dim),
            rewards: Rows::zeros(b, dim),
            values: Rows::zeros(b, dim),
            next_values: Rows::zeros(b, dim),
            episode_end: vec![false; b],
            adv: Rows::zeros(b, dim),
            ret: Rows::zeros(b, dim),
        }
    }

    /// Number of objectives.
    pub fn dim(&self) -> usize {
        self.omega.width()
    }

    pub fn len(&self) -> usize {
        self.steps * self.envs
    }

    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }

    /// The rows of step `t`, one per env.
    pub fn step_rows(&self, t: usize) -> Range<usize> {
        t * self.envs..(t + 1) * self.envs
    }
}

/// The rollout rows of one minibatch, copied out in the shuffled order.
#[derive(Clone, Debug, Default)]
pub struct Minibatch {
    pub inputs: Rows,
    pub actions: Rows,
    pub logp_old: Rows,
    pub adv: Rows,
    pub ret: Rows,
    pub omega: Rows,
}

impl Minibatch {
    /// Makes this minibatch the rollout rows `idx`.
    pub fn gather(&mut self, roll: &Rollout, idx: &[usize]) {
        self.inputs.gather(&roll.inputs, idx);
        self.actions.gather(&roll.actions, idx);
        self.logp_old.gather(&roll.logp, idx);
        self.adv.gather(&roll.adv, idx);
        self.ret.gather(&roll.ret, idx);
        self.omega.gather(&roll.omega, idx);
    }

    pub fn len(&self) -> usize {
        self.omega.len()
    }

    pub fn is_empty(&self) -> bool {
        self.omega.is_empty()
    }
}
