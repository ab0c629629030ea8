//! Deep Sea Treasure (`deep-sea-treasure-v0`, `deep-sea-treasure-concave-v0`).
//!
//! Semantics of MO-Gymnasium 1.3.2 (`envs/deep_sea_treasure`): a submarine
//! starts at the top-left cell of an 11×11 grid; actions 0..4 move it up,
//! down, left, right. A move off the grid or into a rock (map value −10) is
//! ignored. Landing on a treasure ends the episode. Reward, every step:
//! `[treasure value here (0 elsewhere), −1]`, as float32.
//! Observation: `[row, column]` (int32 in the reference, here as f64 in
//! `[0, 11]`), or with `float_state=true` both multiplied by 0.1 in float32.
//!
//! `deep-sea-treasure-v0` uses the reference's default map, `DEFAULT_MAP`,
//! which is the *convex* map of Yang et al. (2019) (the class names it
//! `"convex"`); `deep-sea-treasure-concave-v0` is the map of Vamplew et al.
//! (`CONCAVE_MAP`). Both are registered with `max_episode_steps=100`.

use super::checks::{as_f32, check_len, discrete_index};
use super::{Action, ActionSpace, BoxSpace, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};

/// Which treasure map.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum DstMap {
    /// Yang et al. (2019): the default map of `deep-sea-treasure-v0`.
    Convex,
    /// Vamplew et al.: `deep-sea-treasure-concave-v0`.
    Concave,
}

const SIZE: usize = 11;
const ROCK: f64 = -10.0;
const R: f64 = ROCK;

/// Rows top to bottom; row index is the first observation entry.
const CONVEX_MAP: [[f64; SIZE]; SIZE] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [0.7, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, 8.2, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, 11.5, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, R, 14.0, 15.1, 16.1, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, 19.6, 20.3, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, R, R, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, R, R, 22.4, 0.0, 0.0],
    [R, R, R, R, R, R, R, R, R, 23.7, 0.0],
];

/// Same rock layout as the convex map, different treasure values.
const CONCAVE_MAP: [[f64; SIZE]; SIZE] = [
    [0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [1.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, 2.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, 3.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, R, 5.0, 8.0, 16.0, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, 0.0, 0.0, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, 24.0, 50.0, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, R, R, 0.0, 0.0, 0.0],
    [R, R, R, R, R, R, R, R, 74.0, 0.0, 0.0],
    [R, R, R, R, R, R, R, R, R, 124.0, 0.0],
];

/// True (undiscounted) Pareto front of the convex map: `[treasure, −steps]`
/// with the fewest steps that reach each treasure (MO-Gymnasium's
/// `CONVEX_FRONT`).
pub const CONVEX_FRONT: [[f64; 2]; 10] = [
    [0.7, -1.0],
    [8.2, -3.0],
    [11.5, -5.0],
    [14.0, -7.0],
    [15.1, -8.0],
    [16.1, -9.0],
    [19.6, -13.0],
    [20.3, -14.0],
    [22.4, -17.0],
    [23.7, -19.0],
];

/// True (undiscounted) Pareto front of the concave map (`CONCAVE_FRONT`).
pub const CONCAVE_FRONT: [[f64; 2]; 10] = [
    [1.0, -1.0],
    [2.0, -3.0],
    [3.0, -5.0],
    [5.0, -7.0],
    [8.0, -8.0],
    [16.0, -9.0],
    [24.0, -13.0],
    [50.0, -14.0],
    [74.0, -17.0],
    [124.0, -19.0],
];

/// The discounted Pareto front, as MO-Gymnasium's `pareto_front(gamma)`: a
/// treasure reached in `n` steps is worth `treasure · γ^(n−1)` (it arrives on
/// the last step) and the time penalty is `−Σ_{i<n} γ^i`.
pub fn pareto_front(map: DstMap, gamma: f64) -> Vec<[f64; 2]> {
    let front = match map {
        DstMap::Convex => &CONVEX_FRONT,
        DstMap::Concave => &CONCAVE_FRONT,
    };
    front
        .iter()
        .map(|&[treasure, neg_steps]| {
            let steps = (-neg_steps) as i32;
            let time: f64 = (0..steps).map(|i| gamma.powi(i)).sum();
            [treasure * gamma.powi(steps - 1), -time]
        })
        .collect()
}

/// The Deep Sea Treasure environment.
#[derive(Debug)]
pub struct DeepSeaTreasure {
    spec: EnvSpec,
    map: &'static [[f64; SIZE]; SIZE],
    kind: DstMap,
    float_state: bool,
    row: usize,
    col: usize,
    /// An episode is running (reset called, no terminal state yet).
    active: bool,
}

impl DeepSeaTreasure {
    /// Builds the environment. `float_state` scales the observation to `[0, 1]`.
    pub fn new(map: DstMap, float_state: bool) -> Self {
        let id = match map {
            DstMap::Convex => "deep-sea-treasure-v0",
            DstMap::Concave => "deep-sea-treasure-concave-v0",
        };
        let obs_space = if float_state {
            BoxSpace::uniform(2, 0.0, 1.0)
        } else {
            // The reference declares high = len(row) = 11, one past the last index.
            BoxSpace::uniform(2, 0.0, SIZE as f64)
        };
        DeepSeaTreasure {
            spec: EnvSpec {
                id: id.to_string(),
                obs_space,
                action_space: ActionSpace::Discrete { n: 4 },
                objectives: vec!["treasure".into(), "time_penalty".into()],
                // morl-baselines examples/ols_dst.py and pql_dst.py (both maps).
                ref_point: vec![0.0, -25.0],
                // Same examples: MORecordEpisodeStatistics(gamma=0.99).
                gamma: 0.99,
                max_episode_steps: None,
                clips_actions: true,
            },
            map: match map {
                DstMap::Convex => &CONVEX_MAP,
                DstMap::Concave => &CONCAVE_MAP,
            },
            kind: map,
            float_state,
            row: 0,
            col: 0,
            active: false,
        }
    }

    /// Builds from `key=value` options: `float_state` (bool, default false).
    pub fn from_options(map: DstMap, mut options: EnvOptions) -> Result<Self, EnvError> {
        let env = DeepSeaTreasure::new(map, false);
        let float_state = options.take_bool(&env.spec.id, "float_state", false)?;
        options.finish(&env.spec.id, &["float_state"])?;
        Ok(DeepSeaTreasure::new(map, float_state))
    }

    /// The discounted true Pareto front of this map (see [`pareto_front`]).
    pub fn pareto_front(&self, gamma: f64) -> Vec<[f64; 2]> {
        pareto_front(self.kind, gamma)
    }

    fn write_obs(&self, obs: &mut [f64]) {
        if self.float_state {
            obs[0] = (self.row as f32 * 0.1f32) as f64;
            obs[1] = (self.col as f32 * 0.1f32) as f64;
        } else {
            obs[0] = self.row as f64;
            obs[1] = self.col as f64;
        }
    }
}

impl MoEnv for DeepSeaTreasure {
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
        check_len(&self.spec.id, "observation buffer", obs.len(), 2)?;
        self.row = 0;
        self.col = 0;
        self.active = true;
        self.write_obs(obs);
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
                env: self.spec.id.clone(),
            });
        }
        let a = discrete_index(&self.spec.id, action, 4)?;
        check_len(&self.spec.id, "observation buffer", obs.len(), 2)?;
        check_len(&self.spec.id, "reward buffer", reward.len(), 2)?;
        let (dr, dc): (isize, isize) = [(-1, 0), (1, 0), (0, -1), (0, 1)][a];
        let (nr, nc) = (self.row as isize + dr, self.col as isize + dc);
        let inside = (0..SIZE as isize).contains(&nr) && (0..SIZE as isize).contains(&nc);
        if inside && self.map[nr as usize][nc as usize] != ROCK {
            self.row = nr as usize;
            self.col = nc as usize;
        }
        let here = self.map[self.row][self.col];
        let terminated = here != 0.0 && here != ROCK;
        reward[0] = if terminated { as_f32(here) } else { 0.0 };
        reward[1] = -1.0;
        self.active = !terminated;
        self.write_obs(obs);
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
    fn both_maps_share_the_rock_layout() {
        for r in 0..SIZE {
            for c in 0..SIZE {
                assert_eq!(CONVEX_MAP[r][c] == ROCK, CONCAVE_MAP[r][c] == ROCK);
            }
        }
    }

    #[test]
    fn discounted_front_at_gamma_one_is_the_table() {
        assert_eq!(pareto_front(DstMap::Convex, 1.0), CONVEX_FRONT.to_vec());
    }

    #[test]
    fn float_state_scales_in_float32() {
        let mut env = DeepSeaTreasure::new(DstMap::Convex, true);
        let mut obs = [0.0; 2];
        let mut r = [0.0; 2];
        env.reset(None, &mut obs).unwrap();
        env.step(Action::Discrete(3), &mut obs, &mut r).unwrap();
        assert_eq!(obs, [0.0, 0.1f32 as f64]);
    }
}
