//! Fruit Tree (`fruit-tree-v0`).
//!
//! Semantics of MO-Gymnasium 1.3.2 (`envs/fruit_tree`): a full binary tree of
//! depth `d` (5, 6 or 7; the registered default is 6). The agent starts at the
//! root, observation `[row, index in row] = [0, 0]`; action 0 goes to the left
//! child `(row+1, 2·index)`, action 1 to the right child `(row+1, 2·index+1)`.
//! Inner nodes give a zero reward; reaching a leaf (row `d`) gives that leaf's
//! six nutrients (float32) and terminates, so every episode has exactly `d`
//! steps. No time limit is registered. Observation bounds `[0, 2^d − 1]`.

use super::checks::{as_f32, check_len, discrete_index};
use super::fruit_tree_data::{FRUITS_DEPTH_5, FRUITS_DEPTH_6, FRUITS_DEPTH_7};
use super::{Action, ActionSpace, BoxSpace, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};

const ID: &str = "fruit-tree-v0";
const NUTRIENTS: usize = 6;

/// The leaves of a tree of `depth`, left to right; `None` unless 5, 6 or 7.
pub fn fruits(depth: usize) -> Option<&'static [[f64; NUTRIENTS]]> {
    match depth {
        5 => Some(&FRUITS_DEPTH_5),
        6 => Some(&FRUITS_DEPTH_6),
        7 => Some(&FRUITS_DEPTH_7),
        _ => None,
    }
}

/// The discounted Pareto front, as MO-Gymnasium's `pareto_front(gamma)`:
/// every fruit, discounted by `γ^(d−1)` because it arrives on step `d`. (All
/// fruits of each table are mutually non-dominated.) `None` for a depth
/// other than 5, 6 or 7.
pub fn pareto_front(depth: usize, gamma: f64) -> Option<Vec<[f64; NUTRIENTS]>> {
    let factor = gamma.powi(depth as i32 - 1);
    fruits(depth).map(|f| f.iter().map(|row| row.map(|x| x * factor)).collect())
}

/// The fruit tree environment.
#[derive(Debug)]
pub struct FruitTree {
    spec: EnvSpec,
    depth: usize,
    leaves: &'static [[f64; NUTRIENTS]],
    row: usize,
    index: usize,
    active: bool,
}

impl FruitTree {
    /// Builds a tree of `depth` 5, 6 or 7.
    pub fn new(depth: usize) -> Result<Self, EnvError> {
        let leaves = fruits(depth).ok_or_else(|| EnvError::BadOption {
            env: ID.to_string(),
            message: format!("depth={depth}: the tree exists for depth 5, 6 or 7"),
        })?;
        Ok(FruitTree {
            spec: EnvSpec {
                id: ID.to_string(),
                obs_space: BoxSpace::uniform(2, 0.0, ((1usize << depth) - 1) as f64),
                action_space: ActionSpace::Discrete { n: 2 },
                objectives: ["protein", "carbs", "fats", "vitamins", "minerals", "water"]
                    .map(String::from)
                    .to_vec(),
                // morl-baselines examples/lcn_fruit_tree.py: ref_point=np.zeros(6).
                ref_point: vec![0.0; NUTRIENTS],
                // Same example: MORecordEpisodeStatistics(gamma=1.0), pareto_front(gamma=1.0).
                gamma: 1.0,
                max_episode_steps: None,
                clips_actions: true,
            },
            depth,
            leaves,
            row: 0,
            index: 0,
            active: false,
        })
    }

    /// Builds from `key=value` options: `depth` (5, 6 or 7; default 6).
    pub fn from_options(mut options: EnvOptions) -> Result<Self, EnvError> {
        let depth = options.take_u64(ID, "depth", 6)?;
        options.finish(ID, &["depth"])?;
        FruitTree::new(usize::try_from(depth).unwrap_or(usize::MAX))
    }

    /// Tree depth (number of steps per episode).
    pub fn depth(&self) -> usize {
        self.depth
    }

    /// The discounted true Pareto front of this tree (see [`pareto_front`]).
    pub fn pareto_front(&self, gamma: f64) -> Vec<[f64; NUTRIENTS]> {
        let factor = gamma.powi(self.depth as i32 - 1);
        self.leaves
            .iter()
            .map(|row| row.map(|x| x * factor))
            .collect()
    }
}

impl MoEnv for FruitTree {
    fn known_front(&self, gamma: f64) -> Option<Vec<Vec<f64>>> {
        Some(
            self.pareto_front(gamma)
                .iter()
                .map(|p| p.to_vec())
                .collect(),
        )
    }

    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, _seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        // Deterministic env: the seed has nothing to drive.
        check_len(ID, "observation buffer", obs.len(), 2)?;
        self.row = 0;
        self.index = 0;
        self.active = true;
        obs.copy_from_slice(&[0.0, 0.0]);
        Ok(())
    }

    fn step(
        &mut self,
        action: Action<'_>,
        obs: &mut [f64],
        reward: &mut [f64],
    ) -> Result<StepInfo, EnvError> {
        if !self.active {
            return Err(EnvError::NeedsReset {
                env: ID.to_string(),
            });
        }
        let a = discrete_index(ID, action, 2)?;
        check_len(ID, "observation buffer", obs.len(), 2)?;
        check_len(ID, "reward buffer", reward.len(), NUTRIENTS)?;
        self.row += 1;
        self.index = 2 * self.index + a;
        let terminated = self.row == self.depth;
        if terminated {
            for (r, &x) in reward.iter_mut().zip(&self.leaves[self.index]) {
                *r = as_f32(x);
            }
        } else {
            reward.fill(0.0);
        }
        self.active = !terminated;
        obs[0] = self.row as f64;
        obs[1] = self.index as f64;
        Ok(StepInfo {
            terminated,
            truncated: false,
        })
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn tables_have_one_fruit_per_leaf() {
        for d in 5..=7 {
            assert_eq!(fruits(d).map(<[_]>::len), Some(1 << d));
        }
        assert!(fruits(4).is_none());
        assert!(FruitTree::new(8).is_err());
    }
}
