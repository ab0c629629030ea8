//! Resource Gathering (`resource-gathering-v0`).
//!
//! Semantics of MO-Gymnasium 1.3.2 (`envs/resource_gathering`, after Barrett
//! & Narayanan 2008). A 5×5 grid, rows top to bottom:
//! ```text
//!   .  .  G  E  .        G gold (0,2)   M gem (1,4)
//!   .  .  E  .  M        E enemies (1,2) and (0,3)
//!   .  .  .  .  .        H home (4,2), the start
//!   .  .  .  .  .
//!   .  .  H  .  .
//! ```
//! Actions 0..4 move up, down, left, right; a move off the grid leaves the
//! agent in place. After the move, the cell the agent stands on acts:
//! gold/gem set their flag (they are never used up); an enemy kills with
//! probability 0.1 — drawn on *every* step spent on an enemy cell — giving
//! `[−1, 0, 0]` and terminating; home terminates with `[0, gold, gem]`. Note
//! that a move off the grid from home (e.g. "down" at the start) ends the
//! episode at once with `[0, 0, 0]`, as in the reference.
//! Observation `[row, column, has_gold, has_gem]` (int32 there), bounds
//! `[0, 5]`. Registered with `max_episode_steps=100`.

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::checks::{check_len, discrete_index};
use super::seeding;
use super::{Action, ActionSpace, BoxSpace, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};
use crate::dominance::non_dominated_points;

const ID: &str = "resource-gathering-v0";
const SIZE: usize = 5;
const HOME: (usize, usize) = (4, 2);
/// Probability that an enemy cell kills the agent, per step spent on it.
pub const KILL_PROBABILITY: f64 = 0.1;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
enum Cell {
    Empty,
    Gold,
    Gem,
    Enemy,
    Home,
}

const fn cell(row: usize, col: usize) -> Cell {
    match (row, col) {
        (0, 2) => Cell::Gold,
        (1, 4) => Cell::Gem,
        (1, 2) | (0, 3) => Cell::Enemy,
        HOME => Cell::Home,
        _ => Cell::Empty,
    }
}

/// The discounted Pareto front of expected returns, as MO-Gymnasium's
/// `pareto_front(gamma)`: the non-dominated subset of six reference
/// strategies (direct gem; both resources through both enemies; gold through
/// E1 both ways; both dodging E1; gold dodging all enemies; gold through E1
/// once), each weighted by its survival probabilities. Duplicates removed.
pub fn pareto_front(gamma: f64) -> Vec<[f64; 3]> {
    let g = |n: i32| gamma.powi(n);
    let (p_live, p_die) = (1.0 - KILL_PROBABILITY, KILL_PROBABILITY);
    let candidates = [
        // Straight to the gem and back: 10 steps, no enemy.
        [0.0, 0.0, g(10)],
        // Gold and gem via E1 and E2: death at step 7 (E2) or 9 (E1).
        [
            -(p_die * g(7) + p_live * p_die * g(9)),
            p_live * p_live * g(12),
            p_live * p_live * g(12),
        ],
        // Gold via E1 out (step 3) and back (step 5): 8 steps.
        [
            -(p_die * g(3) + p_live * p_die * g(5)),
            p_live * p_live * g(8),
            0.0,
        ],
        // Gold and gem dodging E1, through E2 at step 7: 14 steps.
        [-(p_die * g(7)), p_live * g(14), p_live * g(14)],
        // Gold dodging every enemy: 12 steps.
        [0.0, g(12), 0.0],
        // Gold through E1 once (step 7): 10 steps.
        [-(p_die * g(7)), p_live * g(10), 0.0],
    ];
    non_dominated_points(&candidates)
}

/// The resource gathering environment.
#[derive(Debug)]
pub struct ResourceGathering {
    spec: EnvSpec,
    rng: ChaCha8Rng,
    pos: (usize, usize),
    has_gold: bool,
    has_gem: bool,
    active: bool,
}

impl Default for ResourceGathering {
    fn default() -> Self {
        Self::new()
    }
}

impl ResourceGathering {
    /// Builds the environment (unseeded until the first `reset(Some(seed))`).
    pub fn new() -> Self {
        ResourceGathering {
            spec: EnvSpec {
                id: ID.to_string(),
                obs_space: BoxSpace::uniform(4, 0.0, 5.0),
                action_space: ActionSpace::Discrete { n: 4 },
                objectives: vec!["enemy".into(), "gold".into(), "gem".into()],
                // Ours: no published default. Returns lie in [-1,0]×[0,1]×[0,1];
                // -1 everywhere is dominated by every return and gives the
                // gem-only and gold-only points a non-zero volume.
                ref_point: vec![-1.0, -1.0, -1.0],
                // Ours: the paper's discrete-env value (App. I), no source for this env.
                gamma: 0.99,
                max_episode_steps: None,
                clips_actions: true,
            },
            rng: seeding::unseeded(),
            pos: HOME,
            has_gold: false,
            has_gem: false,
            active: false,
        }
    }

    /// Builds from `key=value` options (none are known).
    pub fn from_options(options: EnvOptions) -> Result<Self, EnvError> {
        options.finish(ID, &[])?;
        Ok(Self::new())
    }

    fn write_obs(&self, obs: &mut [f64]) {
        obs[0] = self.pos.0 as f64;
        obs[1] = self.pos.1 as f64;
        obs[2] = f64::from(u8::from(self.has_gold));
        obs[3] = f64::from(u8::from(self.has_gem));
    }
}

impl MoEnv for ResourceGathering {
    fn known_front(&self, gamma: f64) -> Option<Vec<Vec<f64>>> {
        Some(pareto_front(gamma).iter().map(|p| p.to_vec()).collect())
    }

    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        check_len(ID, "observation buffer", obs.len(), 4)?;
        seeding::reseed(&mut self.rng, seed);
        self.pos = HOME;
        self.has_gold = false;
        self.has_gem = false;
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
                env: ID.to_string(),
            });
        }
        let a = discrete_index(ID, action, 4)?;
        check_len(ID, "observation buffer", obs.len(), 4)?;
        check_len(ID, "reward buffer", reward.len(), 3)?;
        let (dr, dc): (isize, isize) = [(-1, 0), (1, 0), (0, -1), (0, 1)][a];
        let (nr, nc) = (self.pos.0 as isize + dr, self.pos.1 as isize + dc);
        if (0..SIZE as isize).contains(&nr) && (0..SIZE as isize).contains(&nc) {
            self.pos = (nr as usize, nc as usize);
        }
        reward.fill(0.0);
        let mut terminated = false;
        match cell(self.pos.0, self.pos.1) {
            Cell::Gold => self.has_gold = true,
            Cell::Gem => self.has_gem = true,
            Cell::Enemy => {
                if self.rng.random::<f64>() < KILL_PROBABILITY {
                    reward[0] = -1.0;
                    terminated = true;
                }
            }
            Cell::Home => {
                reward[1] = f64::from(u8::from(self.has_gold));
                reward[2] = f64::from(u8::from(self.has_gem));
                terminated = true;
            }
            Cell::Empty => {}
        }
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
    fn undiscounted_front_keeps_three_strategies() {
        // By hand: the gem-only [0,0,1], gold-only [0,1,0] and "both, dodging
        // E1" [-0.1, 0.9, 0.9] dominate the other three candidates at γ = 1.
        let mut front = pareto_front(1.0);
        front.sort_by(|a, b| a.partial_cmp(b).unwrap());
        assert_eq!(front.len(), 3);
        let expected = [[-0.1, 0.9, 0.9], [0.0, 0.0, 1.0], [0.0, 1.0, 0.0]];
        for (p, e) in front.iter().zip(expected) {
            for k in 0..3 {
                assert!((p[k] - e[k]).abs() < 1e-12, "{p:?} vs {e:?}");
            }
        }
    }
}
