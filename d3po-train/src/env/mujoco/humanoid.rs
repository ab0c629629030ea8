//! Humanoid (`mo-humanoid-v5`): MO-Gymnasium 1.3.2's `MOHumanoidEnv`
//! (`mo_gymnasium/envs/mujoco/humanoid_v5.py`) over Gymnasium 1.4.0's
//! `HumanoidEnv` v5 (`gymnasium/envs/mujoco/humanoid_v5.py`), on
//! `assets/humanoid.xml` (Gymnasium's, unchanged), with the same arithmetic.
//!
//! * Action Box(−0.4, 0.4)¹⁷ (the actuators' `ctrlrange`); MuJoCo gets it
//!   clipped, the control cost is of the action as given (Gymnasium's
//!   `data.ctrl`, which MuJoCo clamps only internally).
//! * Step: `frame_skip` = 5 steps of 0.003 s (RK4), dt = 0.015 s, then
//!   `mj_rnePostConstraint` (the contact forces `cfrc_ext`).
//! * Observation (348): `qpos[2..]` (22: the x, y position excluded unless
//!   `exclude_current_positions_from_observation` is false), `qvel` (23),
//!   then for bodies 1.. (13; the world body left out) `cinert` (13 × 10),
//!   `cvel` (13 × 6), `qfrc_actuator[6..]` (17: the free joint's left out)
//!   and `cfrc_ext` (13 × 6), each of the last four unless its
//!   `include_*_in_observation` is false. They are MuJoCo's values as
//!   `mj_step` leaves them (computed at the start of its last substep), as
//!   Gymnasium reads them.
//! * Reward terms: `x_velocity` = Δ(mass centre)ₓ / dt, the mass centre
//!   `Σ_b mass_b · xipos_b / Σ_b mass_b` (`np.einsum` adds bodies in order,
//!   `sum` in NumPy's pairwise order); `reward_ctrl = −ctrl_cost_weight (0.1)
//!   · Σ aᵢ²`; `reward_contact = −clip(contact_cost_weight (5e-7) · Σ
//!   cfrc_ext², contact_cost_range (−∞, 10))` (all bodies, the world's
//!   included, unclipped forces); `reward_survive = healthy_reward (5)` if
//!   healthy, else 0.
//!   MO-Gymnasium's vector, float32: `[x_velocity, reward_ctrl /
//!   ctrl_cost_weight] + reward_survive + reward_contact`; each `+=` (NumPy
//!   float64s) adds in float64 and rounds back to float32.
//!   `forward_reward_weight` only weighs Gymnasium's scalar reward.
//! * Healthy: z = `qpos[2]` in the open interval `healthy_z_range` (1, 2).
//!   Unhealthy terminates (`terminate_when_unhealthy`).
//! * Reset: `init_qpos + U(−s, s)`, `init_qvel + U(−s, s)`, s =
//!   `reset_noise_scale` (1e-2); the reset observation's contact forces are
//!   those `mj_resetData` leaves (zero), as in Gymnasium.
//! * Registered with `max_episode_steps=1000`.
//!
//! Options (Gymnasium's keyword arguments, same names and defaults):
//! `forward_reward_weight`, `ctrl_cost_weight`, `contact_cost_weight`,
//! `contact_cost_range`, `healthy_reward`, `terminate_when_unhealthy`,
//! `healthy_z_range`, `reset_noise_scale`,
//! `exclude_current_positions_from_observation`,
//! `include_cinert_in_observation`, `include_cvel_in_observation`,
//! `include_qfrc_actuator_in_observation`, `include_cfrc_ext_in_observation`,
//! `frame_skip`. The reset noise comes from the env's ChaCha8 stream, not
//! NumPy's (same distribution).

use super::locomotion::{Locomotion, ResetNoise, np_clip, take_frame_skip, take_range};
use super::numpy_sum;
use crate::env::{Action, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};

const XML: &str = include_str!("assets/humanoid.xml");

/// The env options, with Gymnasium's defaults.
#[derive(Clone, Debug, PartialEq)]
pub struct HumanoidConfig {
    /// Weight of the forward velocity in Gymnasium's scalar reward (unused by the vector).
    pub forward_reward_weight: f64,
    /// Weight of Σ a² in `reward_ctrl`.
    pub ctrl_cost_weight: f64,
    /// Weight of Σ cfrc_ext² in `reward_contact`.
    pub contact_cost_weight: f64,
    /// Clip range of the contact cost.
    pub contact_cost_range: (f64, f64),
    /// `reward_survive` while healthy.
    pub healthy_reward: f64,
    /// An unhealthy state ends the episode.
    pub terminate_when_unhealthy: bool,
    /// Open interval for the torso height.
    pub healthy_z_range: (f64, f64),
    /// Half-width of the uniform reset noise.
    pub reset_noise_scale: f64,
    /// Leave the x, y position out of the observation.
    pub exclude_current_positions_from_observation: bool,
    /// Observe the bodies' com-based inertia.
    pub include_cinert_in_observation: bool,
    /// Observe the bodies' com-based velocity.
    pub include_cvel_in_observation: bool,
    /// Observe the actuator forces.
    pub include_qfrc_actuator_in_observation: bool,
    /// Observe the contact forces.
    pub include_cfrc_ext_in_observation: bool,
    /// Physics steps per env step.
    pub frame_skip: usize,
}

impl Default for HumanoidConfig {
    fn default() -> Self {
        HumanoidConfig {
            forward_reward_weight: 1.25,
            ctrl_cost_weight: 0.1,
            contact_cost_weight: 5e-7,
            contact_cost_range: (f64::NEG_INFINITY, 10.0),
            healthy_reward: 5.0,
            terminate_when_unhealthy: true,
            healthy_z_range: (1.0, 2.0),
            reset_noise_scale: 1e-2,
            exclude_current_positions_from_observation: true,
            include_cinert_in_observation: true,
            include_cvel_in_observation: true,
            include_qfrc_actuator_in_observation: true,
            include_cfrc_ext_in_observation: true,
            frame_skip: 5,
        }
    }
}

const OPTIONS: &[&str] = &[
    "forward_reward_weight",
    "ctrl_cost_weight",
    "contact_cost_weight",
    "contact_cost_range",
    "healthy_reward",
    "terminate_when_unhealthy",
    "healthy_z_range",
    "reset_noise_scale",
    "exclude_current_positions_from_observation",
    "include_cinert_in_observation",
    "include_cvel_in_observation",
    "include_qfrc_actuator_in_observation",
    "include_cfrc_ext_in_observation",
    "frame_skip",
];

/// The free joint's velocity coordinates, left out of `qfrc_actuator`.
const FREE_JOINT_DOFS: usize = 6;

/// The MO-Gymnasium Humanoid.
pub struct Humanoid {
    core: Locomotion,
    config: HumanoidConfig,
    /// `body_mass.sum()` in NumPy's order, the mass centre's denominator.
    total_mass: f64,
    squares: Vec<f64>,
}

impl Humanoid {
    /// Builds the env `id` from `config`.
    pub fn new(id: &str, config: HumanoidConfig) -> Result<Self, EnvError> {
        let c = &config;
        let core = Locomotion::new(id, XML, c.frame_skip, &["forward", "energy"], |sim| {
            let bodies = sim.nbody() - 1;
            sim.nq() + sim.nv() - 2 * usize::from(c.exclude_current_positions_from_observation)
                + 10 * bodies * usize::from(c.include_cinert_in_observation)
                + 6 * bodies * usize::from(c.include_cvel_in_observation)
                + (sim.nv() - FREE_JOINT_DOFS) * usize::from(c.include_qfrc_actuator_in_observation)
                + 6 * bodies * usize::from(c.include_cfrc_ext_in_observation)
        })?;
        Ok(Humanoid {
            total_mass: numpy_sum::sum(core.sim.body_mass()),
            squares: Vec::with_capacity(6 * core.sim.nbody()),
            core,
            config,
        })
    }

    /// Builds `id` with the options in `options` (Gymnasium's defaults otherwise).
    pub fn from_options(id: &str, mut options: EnvOptions) -> Result<Self, EnvError> {
        let d = HumanoidConfig::default();
        let o = &mut options;
        let config = HumanoidConfig {
            forward_reward_weight: o.take_f64(
                id,
                "forward_reward_weight",
                d.forward_reward_weight,
            )?,
            ctrl_cost_weight: o.take_f64(id, "ctrl_cost_weight", d.ctrl_cost_weight)?,
            contact_cost_weight: o.take_f64(id, "contact_cost_weight", d.contact_cost_weight)?,
            contact_cost_range: take_range(o, id, "contact_cost_range", d.contact_cost_range)?,
            healthy_reward: o.take_f64(id, "healthy_reward", d.healthy_reward)?,
            terminate_when_unhealthy: o.take_bool(
                id,
                "terminate_when_unhealthy",
                d.terminate_when_unhealthy,
            )?,
            healthy_z_range: take_range(o, id, "healthy_z_range", d.healthy_z_range)?,
            reset_noise_scale: o.take_f64(id, "reset_noise_scale", d.reset_noise_scale)?,
            exclude_current_positions_from_observation: o.take_bool(
                id,
                "exclude_current_positions_from_observation",
                d.exclude_current_positions_from_observation,
            )?,
            include_cinert_in_observation: o.take_bool(
                id,
                "include_cinert_in_observation",
                d.include_cinert_in_observation,
            )?,
            include_cvel_in_observation: o.take_bool(
                id,
                "include_cvel_in_observation",
                d.include_cvel_in_observation,
            )?,
            include_qfrc_actuator_in_observation: o.take_bool(
                id,
                "include_qfrc_actuator_in_observation",
                d.include_qfrc_actuator_in_observation,
            )?,
            include_cfrc_ext_in_observation: o.take_bool(
                id,
                "include_cfrc_ext_in_observation",
                d.include_cfrc_ext_in_observation,
            )?,
            frame_skip: take_frame_skip(o, id, d.frame_skip)?,
        };
        options.finish(id, OPTIONS)?;
        Humanoid::new(id, config)
    }

    /// The options this env was built with.
    pub fn config(&self) -> &HumanoidConfig {
        &self.config
    }

    /// Starts an episode from a given state (Gymnasium's `set_state` after a
    /// reset): `mj_resetData`, `qpos` (24), `qvel` (23), `mj_forward`.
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

    /// Joint positions `qpos` (free joint: x, y, z, quaternion; 17 hinges).
    pub fn qpos(&self) -> &[f64] {
        self.core.sim.qpos()
    }

    /// Joint velocities `qvel`.
    pub fn qvel(&self) -> &[f64] {
        self.core.sim.qvel()
    }

    /// `mass_center`: x, y of `Σ mass · xipos / Σ mass`, bodies added in
    /// order as `np.einsum("b,bj->j", …)` does (no fused multiply-add).
    fn mass_center(&self) -> [f64; 2] {
        let sim = &self.core.sim;
        let mut num = [0.0; 3];
        for (&m, x) in sim.body_mass().iter().zip(sim.xipos()) {
            for (n, &xj) in num.iter_mut().zip(x) {
                *n += m * xj;
            }
        }
        [num[0] / self.total_mass, num[1] / self.total_mass]
    }

    fn write_obs(&self, obs: &mut [f64]) {
        let c = &self.config;
        let sim = &self.core.sim;
        let skip = 2 * usize::from(c.exclude_current_positions_from_observation);
        // Bodies 1..: the world body's entries are left out.
        let parts: [(bool, &[f64]); 6] = [
            (true, &sim.qpos()[skip..]),
            (true, sim.qvel()),
            (
                c.include_cinert_in_observation,
                sim.cinert()[1..].as_flattened(),
            ),
            (
                c.include_cvel_in_observation,
                sim.cvel()[1..].as_flattened(),
            ),
            (
                c.include_qfrc_actuator_in_observation,
                &sim.qfrc_actuator()[FREE_JOINT_DOFS..],
            ),
            (
                c.include_cfrc_ext_in_observation,
                sim.cfrc_ext()[1..].as_flattened(),
            ),
        ];
        let mut rest = obs;
        for (_, part) in parts.iter().filter(|(included, _)| *included) {
            let (head, tail) = rest.split_at_mut(part.len());
            head.copy_from_slice(part);
            rest = tail;
        }
    }

    fn is_healthy(&self) -> bool {
        let (lo, hi) = self.config.healthy_z_range;
        let z = self.core.sim.qpos()[2];
        lo < z && z < hi
    }
}

impl MoEnv for Humanoid {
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
        let before = self.mass_center();
        self.core.simulate();
        self.core.sim.rne_post_constraint();
        let after = self.mass_center();
        let x_velocity = (after[0] - before[0]) / self.core.sim.dt();
        self.write_obs(obs);

        let c = &self.config;
        let reward_ctrl = -(c.ctrl_cost_weight * numpy_sum::sum_of_squares(raw, &mut self.squares));
        let forces = self.core.sim.cfrc_ext().as_flattened();
        let contact_cost =
            c.contact_cost_weight * numpy_sum::sum_of_squares(forces, &mut self.squares);
        let (lo, hi) = c.contact_cost_range;
        let reward_contact = -np_clip(contact_cost, lo, hi);
        let healthy = self.is_healthy();
        // NumPy bool times float: 0.0 · h keeps the sign of a negative h.
        let survive = f64::from(u8::from(healthy)) * c.healthy_reward;
        // `vec += x` with x a NumPy float64: float64 sum, rounded to float32.
        let add = |r: f32, x: f64| (f64::from(r) + x) as f32;
        let finish = |r: f32| f64::from(add(add(r, survive), reward_contact));
        reward[0] = finish(x_velocity as f32);
        reward[1] = finish((reward_ctrl / c.ctrl_cost_weight) as f32);
        Ok(self.core.end_step(healthy, c.terminate_when_unhealthy))
    }
}
