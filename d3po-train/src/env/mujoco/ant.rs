//! Ant (`mo-ant-v5`, `mo-ant-2obj-v5`): MO-Gymnasium 1.3.2's `MOAntEnv`
//! (`mo_gymnasium/envs/mujoco/ant_v5.py`) over Gymnasium 1.4.0's `AntEnv` v5
//! (`gymnasium/envs/mujoco/ant_v5.py`), on `assets/ant.xml` (Gymnasium's,
//! unchanged), with the same arithmetic.
//!
//! * Action Box(−1, 1)⁸ (the actuators' `ctrlrange`); MuJoCo gets it clipped,
//!   the control cost is of the action as given (as in Gymnasium).
//! * Step: `frame_skip` = 5 steps of 0.01 s (RK4), dt = 0.05 s, then
//!   `mj_rnePostConstraint` (the contact forces `cfrc_ext`).
//! * Observation (105): `qpos[2..]` (13: the x, y position excluded unless
//!   `exclude_current_positions_from_observation` is false), `qvel` (14) and,
//!   with `include_cfrc_ext_in_observation` (default), the contact forces
//!   of bodies 1.. (13 × 6), each clipped to `contact_force_range` (−1, 1).
//! * Reward terms: `x_velocity`, `y_velocity` = Δ(xpos of `main_body` = 1, the
//!   torso)[x, y] / dt; `reward_ctrl = −ctrl_cost_weight (0.5) · Σ aᵢ²`;
//!   `reward_contact = −contact_cost_weight (5e-4) · Σ clip(cfrc_ext)²`
//!   (all bodies, the world's included); `reward_survive = healthy_reward`
//!   if healthy, else 0 (sums in NumPy's order, [`super::numpy_sum`]).
//!   MO-Gymnasium's vector, float32: with `cost_objective` (mo-ant-v5)
//!   `[x_velocity, y_velocity, reward_ctrl / ctrl_cost_weight]`, without
//!   (mo-ant-2obj-v5) `[x_velocity, y_velocity] + reward_ctrl`; then
//!   `+ reward_survive + reward_contact` for every objective. Each `+=` of a
//!   NumPy float64 adds in float64 and rounds back to float32.
//! * Healthy: every `qpos`, `qvel` finite and z = `qpos[2]` in the closed
//!   interval `healthy_z_range` (0.2, 1.0). Unhealthy terminates
//!   (`terminate_when_unhealthy`).
//! * Reset: `init_qpos + U(−s, s)`, `init_qvel + s · N(0, 1)`, s =
//!   `reset_noise_scale` (0.1); the reset observation's contact forces are
//!   those `mj_resetData` leaves (zero), as in Gymnasium.
//! * Registered with `max_episode_steps=1000`.
//!
//! Options (Gymnasium's keyword arguments, same names and defaults):
//! `cost_objective`, `forward_reward_weight`, `ctrl_cost_weight`,
//! `contact_cost_weight`, `healthy_reward`, `main_body` (a body index),
//! `terminate_when_unhealthy`, `healthy_z_range`, `contact_force_range`,
//! `reset_noise_scale`, `exclude_current_positions_from_observation`,
//! `include_cfrc_ext_in_observation`, `frame_skip`. The reset noise comes
//! from the env's ChaCha8 stream, not NumPy's (same distribution).

use super::locomotion::{Locomotion, ResetNoise, np_clip, take_frame_skip, take_range};
use super::numpy_sum;
use crate::env::{Action, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};

const XML: &str = include_str!("assets/ant.xml");

/// The env options, with Gymnasium's and MO-Gymnasium's defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct AntConfig {
    /// The control cost as a third objective (mo-ant-v5) or added to the two others.
    pub cost_objective: bool,
    /// Weight of the forward velocity in Gymnasium's scalar reward (unused by the vector).
    pub forward_reward_weight: f64,
    /// Weight of Σ a² in `reward_ctrl`.
    pub ctrl_cost_weight: f64,
    /// Weight of Σ clip(cfrc_ext)² in `reward_contact`.
    pub contact_cost_weight: f64,
    /// `reward_survive` while healthy.
    pub healthy_reward: f64,
    /// The body whose displacement gives the velocities.
    pub main_body: usize,
    /// An unhealthy state ends the episode.
    pub terminate_when_unhealthy: bool,
    /// Closed interval for the torso height.
    pub healthy_z_range: (f64, f64),
    /// Clip range of the contact forces.
    pub contact_force_range: (f64, f64),
    /// Scale of the reset noise.
    pub reset_noise_scale: f64,
    /// Leave the x, y position out of the observation.
    pub exclude_current_positions_from_observation: bool,
    /// Observe the clipped contact forces.
    pub include_cfrc_ext_in_observation: bool,
    /// Physics steps per env step.
    pub frame_skip: usize,
}

impl AntConfig {
    /// The defaults of `mo-ant-v5` (`cost_objective` true) or `mo-ant-2obj-v5` (false).
    pub fn new(cost_objective: bool) -> Self {
        AntConfig {
            cost_objective,
            forward_reward_weight: 1.0,
            ctrl_cost_weight: 0.5,
            contact_cost_weight: 5e-4,
            healthy_reward: 1.0,
            main_body: 1,
            terminate_when_unhealthy: true,
            healthy_z_range: (0.2, 1.0),
            contact_force_range: (-1.0, 1.0),
            reset_noise_scale: 0.1,
            exclude_current_positions_from_observation: true,
            include_cfrc_ext_in_observation: true,
            frame_skip: 5,
        }
    }
}

const OPTIONS: &[&str] = &[
    "cost_objective",
    "forward_reward_weight",
    "ctrl_cost_weight",
    "contact_cost_weight",
    "healthy_reward",
    "main_body",
    "terminate_when_unhealthy",
    "healthy_z_range",
    "contact_force_range",
    "reset_noise_scale",
    "exclude_current_positions_from_observation",
    "include_cfrc_ext_in_observation",
    "frame_skip",
];

/// The MO-Gymnasium Ant.
pub struct Ant {
    core: Locomotion,
    config: AntConfig,
    squares: Vec<f64>,
    /// Contact forces clipped to `contact_force_range`, all bodies, flat.
    contact: Vec<f64>,
}

impl Ant {
    /// Builds the env `id` from `config`.
    pub fn new(id: &str, config: AntConfig) -> Result<Self, EnvError> {
        let objectives: &[&str] = if config.cost_objective {
            &["x_velocity", "y_velocity", "energy"]
        } else {
            &["x_velocity", "y_velocity"]
        };
        let c = &config;
        let core = Locomotion::new(id, XML, c.frame_skip, objectives, |sim| {
            sim.nq() + sim.nv() - 2 * usize::from(c.exclude_current_positions_from_observation)
                + 6 * (sim.nbody() - 1) * usize::from(c.include_cfrc_ext_in_observation)
        })?;
        let nbody = core.sim.nbody();
        if config.main_body >= nbody {
            return Err(EnvError::BadOption {
                env: id.to_string(),
                message: format!(
                    "main_body={} is not a body index (the model has {nbody})",
                    config.main_body
                ),
            });
        }
        Ok(Ant {
            squares: Vec::with_capacity(6 * nbody),
            contact: vec![0.0; 6 * nbody],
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
        let d = AntConfig::new(cost_objective);
        let config = AntConfig {
            cost_objective: options.take_bool(id, "cost_objective", d.cost_objective)?,
            forward_reward_weight: options.take_f64(
                id,
                "forward_reward_weight",
                d.forward_reward_weight,
            )?,
            ctrl_cost_weight: options.take_f64(id, "ctrl_cost_weight", d.ctrl_cost_weight)?,
            contact_cost_weight: options.take_f64(
                id,
                "contact_cost_weight",
                d.contact_cost_weight,
            )?,
            healthy_reward: options.take_f64(id, "healthy_reward", d.healthy_reward)?,
            main_body: options
                .take(id, "main_body", |v| v.parse::<usize>().ok())?
                .unwrap_or(d.main_body),
            terminate_when_unhealthy: options.take_bool(
                id,
                "terminate_when_unhealthy",
                d.terminate_when_unhealthy,
            )?,
            healthy_z_range: take_range(&mut options, id, "healthy_z_range", d.healthy_z_range)?,
            contact_force_range: take_range(
                &mut options,
                id,
                "contact_force_range",
                d.contact_force_range,
            )?,
            reset_noise_scale: options.take_f64(id, "reset_noise_scale", d.reset_noise_scale)?,
            exclude_current_positions_from_observation: options.take_bool(
                id,
                "exclude_current_positions_from_observation",
                d.exclude_current_positions_from_observation,
            )?,
            include_cfrc_ext_in_observation: options.take_bool(
                id,
                "include_cfrc_ext_in_observation",
                d.include_cfrc_ext_in_observation,
            )?,
            frame_skip: take_frame_skip(&mut options, id, d.frame_skip)?,
        };
        options.finish(id, OPTIONS)?;
        Ant::new(id, config)
    }

    /// The options this env was built with.
    pub fn config(&self) -> &AntConfig {
        &self.config
    }

    /// Starts an episode from a given state (Gymnasium's `set_state` after a
    /// reset): `mj_resetData`, `qpos` (15), `qvel` (14), `mj_forward`.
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

    /// Joint positions `qpos` (free joint: x, y, z, quaternion; 8 hinges).
    pub fn qpos(&self) -> &[f64] {
        self.core.sim.qpos()
    }

    /// Joint velocities `qvel`.
    pub fn qvel(&self) -> &[f64] {
        self.core.sim.qvel()
    }

    /// `contact_forces`: `cfrc_ext` clipped, into `self.contact`.
    fn clip_contact_forces(&mut self) {
        let (lo, hi) = self.config.contact_force_range;
        for (c, &f) in self
            .contact
            .iter_mut()
            .zip(self.core.sim.cfrc_ext().as_flattened())
        {
            *c = np_clip(f, lo, hi);
        }
    }

    fn write_obs(&mut self, obs: &mut [f64]) {
        self.clip_contact_forces();
        let skip = 2 * usize::from(self.config.exclude_current_positions_from_observation);
        let qpos = &self.core.sim.qpos()[skip..];
        let qvel = self.core.sim.qvel();
        let (pos, rest) = obs.split_at_mut(qpos.len());
        let (vel, forces) = rest.split_at_mut(qvel.len());
        pos.copy_from_slice(qpos);
        vel.copy_from_slice(qvel);
        // Bodies 1..: the world body's entry is left out.
        forces.copy_from_slice(&self.contact[6..6 + forces.len()]);
    }

    fn is_healthy(&self) -> bool {
        let (qpos, qvel) = (self.core.sim.qpos(), self.core.sim.qvel());
        let (lo, hi) = self.config.healthy_z_range;
        qpos.iter().chain(qvel).all(|x| x.is_finite()) && lo <= qpos[2] && qpos[2] <= hi
    }
}

impl MoEnv for Ant {
    fn spec(&self) -> &EnvSpec {
        &self.core.spec
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        let scale = self.config.reset_noise_scale;
        self.core
            .reset(seed, obs, ResetNoise::UniformNormal, scale)?;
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
        let body = self.config.main_body;
        let before = self.core.sim.xpos(body);
        self.core.simulate();
        self.core.sim.rne_post_constraint();
        let after = self.core.sim.xpos(body);
        let dt = self.core.sim.dt();
        let (x_velocity, y_velocity) = ((after[0] - before[0]) / dt, (after[1] - before[1]) / dt);
        let reward_ctrl =
            -(self.config.ctrl_cost_weight * numpy_sum::sum_of_squares(raw, &mut self.squares));
        self.write_obs(obs);
        let reward_contact = -(self.config.contact_cost_weight
            * numpy_sum::sum_of_squares(&self.contact, &mut self.squares));
        let healthy = self.is_healthy();
        // NumPy bool times float: 0.0 · h keeps the sign of a negative h.
        let survive = f64::from(u8::from(healthy)) * self.config.healthy_reward;
        // `vec += x` with x a NumPy float64: float64 sum, rounded to float32.
        let add = |r: f32, x: f64| (f64::from(r) + x) as f32;
        let finish = |r: f32| f64::from(add(add(r, survive), reward_contact));
        if self.config.cost_objective {
            let energy = reward_ctrl / self.config.ctrl_cost_weight;
            reward[0] = finish(x_velocity as f32);
            reward[1] = finish(y_velocity as f32);
            reward[2] = finish(energy as f32);
        } else {
            reward[0] = finish(add(x_velocity as f32, reward_ctrl));
            reward[1] = finish(add(y_velocity as f32, reward_ctrl));
        }
        Ok(self
            .core
            .end_step(healthy, self.config.terminate_when_unhealthy))
    }
}
