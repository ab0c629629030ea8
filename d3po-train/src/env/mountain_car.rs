//! Multi-objective Mountain Car (`mo-mountaincar-v0`).
//!
//! Semantics of MO-Gymnasium 1.3.2 (`envs/mountain_car`) on top of
//! Gymnasium's `MountainCarEnv` (classic control). State `(position,
//! velocity)` in f64; a reset draws position uniformly in `[−0.6, −0.4)`,
//! velocity 0. A step with action `a ∈ {0 reverse, 1 none, 2 forward}`:
//! ```text
//! v ← clip(v + ((a−1)·0.001 + cos(3p)·(−0.0025)), −0.07, 0.07)
//! p ← clip(p + v, −1.2, 0.6);   if p = −1.2 and v < 0 { v ← 0 }
//! terminated ⇔ p ≥ 0.5 and v ≥ 0
//! ```
//! Reward (float32) `[time, reverse, forward]` = `[0 if terminated else −1,
//! −1 if a = 0, −1 if a = 2]`. Observation `[p, v]` rounded to float32,
//! bounds `[−1.2, −0.07]..[0.6, 0.07]`. Registered with
//! `max_episode_steps=200`. Options `reset_low` / `reset_high` set the
//! reset range (Gymnasium's `reset(options={"low", "high"})`, given here at
//! construction so that registry, vector env and CLI can use it).

use rand::Rng;
use rand_chacha::ChaCha8Rng;

use super::checks::{as_f32, check_len, discrete_index};
use super::seeding;
use super::{Action, ActionSpace, BoxSpace, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};

const ID: &str = "mo-mountaincar-v0";
const MIN_POSITION: f64 = -1.2;
const MAX_POSITION: f64 = 0.6;
const MAX_SPEED: f64 = 0.07;
const GOAL_POSITION: f64 = 0.5;
const GOAL_VELOCITY: f64 = 0.0;
const FORCE: f64 = 0.001;
const GRAVITY: f64 = 0.0025;
/// Gymnasium's default reset range of the position.
const RESET_LOW: f64 = -0.6;
const RESET_HIGH: f64 = -0.4;

/// Reset bounds must be a finite interval on the track.
fn check_bounds(low: f64, high: f64) -> Result<(), EnvError> {
    let on_track = |x: f64| (MIN_POSITION..=MAX_POSITION).contains(&x);
    if on_track(low) && on_track(high) && low <= high {
        Ok(())
    } else {
        Err(EnvError::BadOption {
            env: ID.to_string(),
            message: format!(
                "reset bounds [{low}, {high}]: need {MIN_POSITION} <= reset_low <= reset_high <= {MAX_POSITION}"
            ),
        })
    }
}

/// The multi-objective mountain car.
#[derive(Debug)]
pub struct MoMountainCar {
    spec: EnvSpec,
    rng: ChaCha8Rng,
    position: f64,
    velocity: f64,
    /// Range of the reset position (Gymnasium's `reset(options={"low", "high"})`).
    reset_low: f64,
    reset_high: f64,
    active: bool,
}

impl Default for MoMountainCar {
    fn default() -> Self {
        Self::new()
    }
}

impl MoMountainCar {
    /// Builds the environment (unseeded until the first `reset(Some(seed))`).
    pub fn new() -> Self {
        MoMountainCar {
            spec: EnvSpec {
                id: ID.to_string(),
                obs_space: BoxSpace {
                    low: vec![as_f32(MIN_POSITION), as_f32(-MAX_SPEED)],
                    high: vec![as_f32(MAX_POSITION), as_f32(MAX_SPEED)],
                },
                action_space: ActionSpace::Discrete { n: 3 },
                objectives: vec![
                    "time_penalty".into(),
                    "reverse_penalty".into(),
                    "forward_penalty".into(),
                ],
                // Ours: no published default. Each objective is ≥ −1 per step,
                // so under the 200-step limit every return is ≥ −200.
                ref_point: vec![-200.0, -200.0, -200.0],
                // Ours: the paper's discrete-env value (App. I), no source for this env.
                gamma: 0.99,
                max_episode_steps: None,
                clips_actions: true,
            },
            rng: seeding::unseeded(),
            position: 0.0,
            velocity: 0.0,
            reset_low: RESET_LOW,
            reset_high: RESET_HIGH,
            active: false,
        }
    }

    /// Builds from `key=value` options `reset_low` and `reset_high`: the
    /// range of the reset position (default `[−0.6, −0.4)`), what Gymnasium
    /// takes as `reset(options={"low": …, "high": …})`. They must lie in the
    /// track `[−1.2, 0.6]` with `low ≤ high`; `low = high` starts every
    /// episode at exactly that position (how reference trajectories are
    /// replayed, also from the CLI).
    pub fn from_options(mut options: EnvOptions) -> Result<Self, EnvError> {
        let low = options.take_f64(ID, "reset_low", RESET_LOW)?;
        let high = options.take_f64(ID, "reset_high", RESET_HIGH)?;
        options.finish(ID, &["reset_low", "reset_high"])?;
        check_bounds(low, high)?;
        let mut env = Self::new();
        env.reset_low = low;
        env.reset_high = high;
        Ok(env)
    }

    /// Like `reset`, with the position drawn uniformly in `[low, high)`
    /// instead of the configured range — Gymnasium's
    /// `reset(options={"low", "high"})`. `low == high` starts at exactly
    /// that position.
    pub fn reset_with_bounds(
        &mut self,
        seed: Option<u64>,
        low: f64,
        high: f64,
        obs: &mut [f64],
    ) -> Result<(), EnvError> {
        check_len(ID, "observation buffer", obs.len(), 2)?;
        check_bounds(low, high)?;
        seeding::reseed(&mut self.rng, seed);
        // NumPy's uniform(low, high) is low + (high − low)·U[0, 1).
        self.position = low + (high - low) * self.rng.random::<f64>();
        self.velocity = 0.0;
        self.active = true;
        obs[0] = as_f32(self.position);
        obs[1] = as_f32(self.velocity);
        Ok(())
    }
}

impl MoEnv for MoMountainCar {
    fn spec(&self) -> &EnvSpec {
        &self.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        self.reset_with_bounds(seed, self.reset_low, self.reset_high, obs)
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
        let a = discrete_index(ID, action, 3)?;
        check_len(ID, "observation buffer", obs.len(), 2)?;
        check_len(ID, "reward buffer", reward.len(), 3)?;
        // Same operation order as the reference (`v += push + gravity`), so
        // the f64 results agree bit for bit where libm's cos does.
        let push = (a as f64 - 1.0) * FORCE + (3.0 * self.position).cos() * (-GRAVITY);
        let mut v = (self.velocity + push).clamp(-MAX_SPEED, MAX_SPEED);
        let p = (self.position + v).clamp(MIN_POSITION, MAX_POSITION);
        if p == MIN_POSITION && v < 0.0 {
            v = 0.0;
        }
        let terminated = p >= GOAL_POSITION && v >= GOAL_VELOCITY;
        self.position = p;
        self.velocity = v;
        reward[0] = if terminated { 0.0 } else { -1.0 };
        reward[1] = if a == 0 { -1.0 } else { 0.0 };
        reward[2] = if a == 2 { -1.0 } else { 0.0 };
        self.active = !terminated;
        obs[0] = as_f32(p);
        obs[1] = as_f32(v);
        Ok(StepInfo {
            terminated,
            truncated: false,
        })
    }
}
