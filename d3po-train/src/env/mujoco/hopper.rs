//! Hopper (`mo-hopper-v5`, `mo-hopper-2obj-v5`): MO-Gymnasium 1.3.2's
//! `MOHopperEnv` (`mo_gymnasium/envs/mujoco/hopper_v5.py`) over Gymnasium
//! 1.4.0's `HopperEnv` v5 (`gymnasium/envs/mujoco/hopper_v5.py`), on
//! `assets/hopper.xml` (Gymnasium's, unchanged), with the same arithmetic.
//!
//! * Action Box(−1, 1)³ (the actuators' `ctrlrange`): thigh, leg, foot
//!   torques. MuJoCo gets the action clipped to the box, as its `ctrlrange`
//!   clamping would; the control cost, as in Gymnasium, is of the action as
//!   given (the bridge, like Gymnasium, passes it unclipped).
//! * Step: `frame_skip` = 4 steps of 0.002 s (RK4), so dt = 0.008 s.
//! * Observation (11): `qpos[1..]` (z, torso angle, 3 joint angles: the x
//!   position is excluded unless `exclude_current_positions_from_observation`
//!   is false, 12 then) and `clip(qvel, −10, 10)` (6).
//! * Reward terms (Gymnasium's `info`): `x_velocity = Δx / dt`,
//!   `z_distance_from_origin = qpos[1] − init_qpos[1]`,
//!   `reward_ctrl = −ctrl_cost_weight · Σ aᵢ²` (NumPy's summation order), and
//!   `reward_survive = healthy_reward` if healthy, else 0.
//!   MO-Gymnasium's vector, float32: with `cost_objective` (mo-hopper-v5)
//!   `[x_velocity, 10·z_distance, reward_ctrl / ctrl_cost_weight] +
//!   reward_survive`; without (mo-hopper-2obj-v5)
//!   `[x_velocity, 10·z_distance] + reward_ctrl + reward_survive`. The
//!   float32 roundings follow NumPy: the array is rounded to float32 first;
//!   `+= reward_ctrl` (a NumPy float64) adds in float64 and rounds back;
//!   `+= reward_survive` (a Python float) adds in float32.
//! * Healthy: every entry of `state_vector()[2:]` (= `qpos[2..]`, `qvel`) in
//!   the open interval `healthy_state_range` (−100, 100), z in
//!   `healthy_z_range` (0.7, ∞) and the torso angle in `healthy_angle_range`
//!   (−0.2, 0.2). Unhealthy terminates (`terminate_when_unhealthy`).
//! * Reset: `init_qpos + U(−s, s)`, `init_qvel + U(−s, s)` per coordinate,
//!   s = `reset_noise_scale` (5e-3); init_qpos = [0, 1.25, 0, 0, 0, 0].
//! * Registered with `max_episode_steps=1000` (the registry's [`TimeLimit`]).
//!
//! Options (Gymnasium's keyword arguments, same names and defaults):
//! `cost_objective`, `forward_reward_weight`, `ctrl_cost_weight`,
//! `healthy_reward`, `terminate_when_unhealthy`, `healthy_state_range`,
//! `healthy_z_range`, `healthy_angle_range` (`lo,hi`, `inf` allowed),
//! `reset_noise_scale`, `exclude_current_positions_from_observation`,
//! `frame_skip`. Not provided: `xml_file`, the camera and render options.
//!
//! Random streams: the reset noise comes from the env's ChaCha8 stream
//! (`env::seeding`), not NumPy's, so a seed gives other (equally
//! distributed) initial states than in Python.
//!
//! [`TimeLimit`]: crate::env::TimeLimit

use super::locomotion::{Locomotion, ResetNoise, take_frame_skip, take_range};
use super::numpy_sum;
use crate::env::{Action, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};

const XML: &str = include_str!("assets/hopper.xml");

/// The env options, with Gymnasium's and MO-Gymnasium's defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct HopperConfig {
    /// The control cost as a third objective (mo-hopper-v5) or added to the two others.
    pub cost_objective: bool,
    /// Weight of the forward velocity in Gymnasium's scalar reward (unused by the vector).
    pub forward_reward_weight: f64,
    /// Weight of Σ a² in `reward_ctrl`.
    pub ctrl_cost_weight: f64,
    /// `reward_survive` while healthy.
    pub healthy_reward: f64,
    /// An unhealthy state ends the episode.
    pub terminate_when_unhealthy: bool,
    /// Open interval for `qpos[2..]` and `qvel`.
    pub healthy_state_range: (f64, f64),
    /// Open interval for the torso height z.
    pub healthy_z_range: (f64, f64),
    /// Open interval for the torso angle.
    pub healthy_angle_range: (f64, f64),
    /// Half-width of the uniform reset noise.
    pub reset_noise_scale: f64,
    /// Leave the x position out of the observation.
    pub exclude_current_positions_from_observation: bool,
    /// Physics steps per env step.
    pub frame_skip: usize,
}

impl HopperConfig {
    /// The defaults of `mo-hopper-v5` (`cost_objective` true) or
    /// `mo-hopper-2obj-v5` (false).
    pub fn new(cost_objective: bool) -> Self {
        HopperConfig {
            cost_objective,
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 1e-3,
            healthy_reward: 1.0,
            terminate_when_unhealthy: true,
            healthy_state_range: (-100.0, 100.0),
            healthy_z_range: (0.7, f64::INFINITY),
            healthy_angle_range: (-0.2, 0.2),
            reset_noise_scale: 5e-3,
            exclude_current_positions_from_observation: true,
            frame_skip: 4,
        }
    }
}

const OPTIONS: &[&str] = &[
    "cost_objective",
    "forward_reward_weight",
    "ctrl_cost_weight",
    "healthy_reward",
    "terminate_when_unhealthy",
    "healthy_state_range",
    "healthy_z_range",
    "healthy_angle_range",
    "reset_noise_scale",
    "exclude_current_positions_from_observation",
    "frame_skip",
];

/// The MO-Gymnasium Hopper.
pub struct Hopper {
    core: Locomotion,
    config: HopperConfig,
    squares: Vec<f64>,
}

impl Hopper {
    /// Builds the env `id` from `config`.
    pub fn new(id: &str, config: HopperConfig) -> Result<Self, EnvError> {
        let objectives: &[&str] = if config.cost_objective {
            &["forward", "height", "energy"]
        } else {
            &["forward", "height"]
        };
        let exclude = usize::from(config.exclude_current_positions_from_observation);
        let core = Locomotion::new(id, XML, config.frame_skip, objectives, |sim| {
            sim.nq() + sim.nv() - exclude
        })?;
        Ok(Hopper {
            squares: Vec::with_capacity(core.sim.nu()),
            core,
            config,
        })
    }

    /// Builds `id` with `cost_objective` defaulting to `cost_objective`
    /// (the id's registration) and the other options from `options`.
    pub fn from_options(
        id: &str,
        cost_objective: bool,
        mut options: EnvOptions,
    ) -> Result<Self, EnvError> {
        let d = HopperConfig::new(cost_objective);
        let config = HopperConfig {
            cost_objective: options.take_bool(id, "cost_objective", d.cost_objective)?,
            forward_reward_weight: options.take_f64(
                id,
                "forward_reward_weight",
                d.forward_reward_weight,
            )?,
            ctrl_cost_weight: options.take_f64(id, "ctrl_cost_weight", d.ctrl_cost_weight)?,
            healthy_reward: options.take_f64(id, "healthy_reward", d.healthy_reward)?,
            terminate_when_unhealthy: options.take_bool(
                id,
                "terminate_when_unhealthy",
                d.terminate_when_unhealthy,
            )?,
            healthy_state_range: take_range(
                &mut options,
                id,
                "healthy_state_range",
                d.healthy_state_range,
            )?,
            healthy_z_range: take_range(&mut options, id, "healthy_z_range", d.healthy_z_range)?,
            healthy_angle_range: take_range(
                &mut options,
                id,
                "healthy_angle_range",
                d.healthy_angle_range,
            )?,
            reset_noise_scale: options.take_f64(id, "reset_noise_scale", d.reset_noise_scale)?,
            exclude_current_positions_from_observation: options.take_bool(
                id,
                "exclude_current_positions_from_observation",
                d.exclude_current_positions_from_observation,
            )?,
            frame_skip: take_frame_skip(&mut options, id, d.frame_skip)?,
        };
        options.finish(id, OPTIONS)?;
        Hopper::new(id, config)
    }

    /// The options this env was built with.
    pub fn config(&self) -> &HopperConfig {
        &self.config
    }

    /// Starts an episode from a given state instead of a random one (what
    /// Gymnasium's `set_state` does after a reset): `mj_resetData`, then
    /// `qpos` (6) and `qvel` (6), `mj_forward`. For comparisons with the
    /// Python env from the same state.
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

    /// Joint positions `qpos` (x, z, torso angle, thigh, leg, foot).
    pub fn qpos(&self) -> &[f64] {
        self.core.sim.qpos()
    }

    /// Joint velocities `qvel`.
    pub fn qvel(&self) -> &[f64] {
        self.core.sim.qvel()
    }

    fn write_obs(&self, obs: &mut [f64]) {
        let skip = usize::from(self.config.exclude_current_positions_from_observation);
        let qpos = &self.core.sim.qpos()[skip..];
        let (pos, vel) = obs.split_at_mut(qpos.len());
        pos.copy_from_slice(qpos);
        for (o, &v) in vel.iter_mut().zip(self.core.sim.qvel()) {
            *o = v.clamp(-10.0, 10.0);
        }
    }

    fn is_healthy(&self) -> bool {
        let (qpos, qvel) = (self.core.sim.qpos(), self.core.sim.qvel());
        let inside = |(lo, hi): (f64, f64), x: f64| lo < x && x < hi;
        let c = &self.config;
        qpos[2..]
            .iter()
            .chain(qvel)
            .all(|&x| inside(c.healthy_state_range, x))
            && inside(c.healthy_z_range, qpos[1])
            && inside(c.healthy_angle_range, qpos[2])
    }
}

impl MoEnv for Hopper {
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
        let sim = &self.core.sim;
        let x_velocity = (sim.qpos()[0] - x_before) / sim.dt();
        let height = 10.0 * (sim.qpos()[1] - sim.init_qpos()[1]);
        let sum_sq = numpy_sum::sum_of_squares(raw, &mut self.squares);
        let reward_ctrl = -(self.config.ctrl_cost_weight * sum_sq);
        let healthy = self.is_healthy();
        // Python's `bool * float`: 0.0 · h keeps the sign of a negative h.
        let survive = f64::from(u8::from(healthy)) * self.config.healthy_reward;
        let add_survive = |r: f32| r + survive as f32;
        if self.config.cost_objective {
            let energy = reward_ctrl / self.config.ctrl_cost_weight;
            reward[0] = f64::from(add_survive(x_velocity as f32));
            reward[1] = f64::from(add_survive(height as f32));
            reward[2] = f64::from(add_survive(energy as f32));
        } else {
            let add_ctrl = |r: f64| (f64::from(r as f32) + reward_ctrl) as f32;
            reward[0] = f64::from(add_survive(add_ctrl(x_velocity)));
            reward[1] = f64::from(add_survive(add_ctrl(height)));
        }
        self.write_obs(obs);
        Ok(self
            .core
            .end_step(healthy, self.config.terminate_when_unhealthy))
    }
}
