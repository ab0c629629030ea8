//! Swimmer (`mo-swimmer-v5`): MO-Gymnasium 1.3.2's `MOSwimmerEnv`
//! (`mo_gymnasium/envs/mujoco/swimmer_v5.py`) over Gymnasium 1.4.0's
//! `SwimmerEnv` v5 (`gymnasium/envs/mujoco/swimmer_v5.py`), on
//! `assets/swimmer.xml` (Gymnasium's, unchanged), with the same arithmetic.
//!
//! * Action Box(−1, 1)² (the actuators' `ctrlrange`); MuJoCo gets it
//!   clipped, the control cost is of the action as given (as in Gymnasium).
//! * Step: `frame_skip` = 4 steps of 0.01 s (RK4), dt = 0.04 s. (Gymnasium's
//!   `mj_rnePostConstraint` after them fills only quantities the swimmer
//!   never reads, so it is skipped.)
//! * Observation (8): `qpos[2..]` (3: the x, y position excluded unless
//!   `exclude_current_positions_from_observation` is false, 10 then) and
//!   `qvel` (5).
//! * Reward terms: `x_velocity = Δqpos[0] / dt`; `reward_ctrl =
//!   −ctrl_cost_weight (1e-4) · Σ aᵢ²` (NumPy's summation order). MO-Gymnasium's
//!   vector, float32: `[x_velocity, reward_ctrl / ctrl_cost_weight]`.
//!   `forward_reward_weight` only weighs Gymnasium's scalar reward.
//! * Never terminates (no health); registered with `max_episode_steps=1000`.
//! * Reset: `init_qpos + U(−s, s)`, `init_qvel + U(−s, s)`, s =
//!   `reset_noise_scale` (0.1); init_qpos = 0.
//! * Metadata as the bridge reports `gym:mo-swimmer-v5` (not in the paper's
//!   table, so the bridge's defaults for an unlisted id with unbounded
//!   rewards): reference point [0, 0], γ = 1.
//!
//! Options (Gymnasium's keyword arguments, same names and defaults):
//! `forward_reward_weight`, `ctrl_cost_weight`, `reset_noise_scale`,
//! `exclude_current_positions_from_observation`, `frame_skip`. The reset
//! noise comes from the env's ChaCha8 stream, not NumPy's (same distribution).

use super::locomotion::{Locomotion, ResetNoise, take_frame_skip};
use super::numpy_sum;
use crate::env::{Action, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};

const XML: &str = include_str!("assets/swimmer.xml");

/// The env options, with Gymnasium's defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct SwimmerConfig {
    /// Weight of the forward velocity in Gymnasium's scalar reward (unused by the vector).
    pub forward_reward_weight: f64,
    /// Weight of Σ a² in `reward_ctrl`.
    pub ctrl_cost_weight: f64,
    /// Half-width of the uniform reset noise.
    pub reset_noise_scale: f64,
    /// Leave the x, y position out of the observation.
    pub exclude_current_positions_from_observation: bool,
    /// Physics steps per env step.
    pub frame_skip: usize,
}

impl Default for SwimmerConfig {
    fn default() -> Self {
        SwimmerConfig {
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 1e-4,
            reset_noise_scale: 0.1,
            exclude_current_positions_from_observation: true,
            frame_skip: 4,
        }
    }
}

const OPTIONS: &[&str] = &[
    "forward_reward_weight",
    "ctrl_cost_weight",
    "reset_noise_scale",
    "exclude_current_positions_from_observation",
    "frame_skip",
];

/// The MO-Gymnasium Swimmer.
pub struct Swimmer {
    core: Locomotion,
    config: SwimmerConfig,
    squares: Vec<f64>,
}

impl Swimmer {
    /// Builds the env `id` from `config`.
    pub fn new(id: &str, config: SwimmerConfig) -> Result<Self, EnvError> {
        let exclude = 2 * usize::from(config.exclude_current_positions_from_observation);
        let mut core =
            Locomotion::new(id, XML, config.frame_skip, &["forward", "energy"], |sim| {
                sim.nq() + sim.nv() - exclude
            })?;
        // What the bridge reports for this id (see the module doc).
        core.spec.ref_point = vec![0.0; 2];
        core.spec.gamma = 1.0;
        Ok(Swimmer {
            squares: Vec::with_capacity(core.sim.nu()),
            core,
            config,
        })
    }

    /// Builds `id` with the options in `options` (Gymnasium's defaults otherwise).
    pub fn from_options(id: &str, mut options: EnvOptions) -> Result<Self, EnvError> {
        let d = SwimmerConfig::default();
        let o = &mut options;
        let config = SwimmerConfig {
            forward_reward_weight: o.take_f64(
                id,
                "forward_reward_weight",
                d.forward_reward_weight,
            )?,
            ctrl_cost_weight: o.take_f64(id, "ctrl_cost_weight", d.ctrl_cost_weight)?,
            reset_noise_scale: o.take_f64(id, "reset_noise_scale", d.reset_noise_scale)?,
            exclude_current_positions_from_observation: o.take_bool(
                id,
                "exclude_current_positions_from_observation",
                d.exclude_current_positions_from_observation,
            )?,
            frame_skip: take_frame_skip(o, id, d.frame_skip)?,
        };
        options.finish(id, OPTIONS)?;
        Swimmer::new(id, config)
    }

    /// The options this env was built with.
    pub fn config(&self) -> &SwimmerConfig {
        &self.config
    }

    /// Starts an episode from a given state (Gymnasium's `set_state` after a
    /// reset): `mj_resetData`, `qpos` (5), `qvel` (5), `mj_forward`.
    pub fn reset_to_state(
        &mut self,
        qpos: &[f64],
        qvel: &[f64],
        obs: &mut [f64],
    ) -> Result<(), EnvError> {
        self.core.set_state(qpos, qvel, obs)?;
        self.write_obs(obs);
        Ok(())
    }

    /// Joint positions `qpos` (x, y slides, body rotation, 2 hinges).
    pub fn qpos(&self) -> &[f64] {
        self.core.sim.qpos()
    }

    /// Joint velocities `qvel`.
    pub fn qvel(&self) -> &[f64] {
        self.core.sim.qvel()
    }

    fn write_obs(&self, obs: &mut [f64]) {
        let skip = 2 * usize::from(self.config.exclude_current_positions_from_observation);
        let qpos = &self.core.sim.qpos()[skip..];
        let (pos, vel) = obs.split_at_mut(qpos.len());
        pos.copy_from_slice(qpos);
        vel.copy_from_slice(self.core.sim.qvel());
    }
}

impl MoEnv for Swimmer {
    fn spec(&self) -> &EnvSpec {
        &self.core.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        let scale = self.config.reset_noise_scale;
        self.core.reset(seed, obs, ResetNoise::Uniform, scale)?;
        self.write_obs(obs);
        Ok(())
    }

    fn step(
        &mut self,
        action: Action<'_>,
        obs: &mut [f64],
        reward: &mut [f64],
    ) -> Result<StepInfo, EnvError> {
        let raw = self.core.begin_step(action, obs, reward)?;
        let x_before = self.core.sim.qpos()[0];
        self.core.simulate();
        let x_velocity = (self.core.sim.qpos()[0] - x_before) / self.core.sim.dt();
        let w = self.config.ctrl_cost_weight;
        let reward_ctrl = -(w * numpy_sum::sum_of_squares(raw, &mut self.squares));
        reward[0] = f64::from(x_velocity as f32);
        reward[1] = f64::from((reward_ctrl / w) as f32);
        self.write_obs(obs);
        // No health: the episode ends only by the time limit.
        Ok(self.core.end_step(true, false))
    }
}
