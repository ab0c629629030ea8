//! The MuJoCo model and data of one environment, and the few operations
//! Gymnasium's `MujocoEnv` (1.4.0, `gymnasium/envs/mujoco/mujoco_env.py`)
//! performs on them. Every native MuJoCo env goes through this, so loading,
//! resetting, setting the state and stepping are done one way, the way the
//! Python reference does them:
//! * load: `MjModel` from the XML, `MjData` from it; `init_qpos` / `init_qvel`
//!   are the fresh data's `qpos` / `qvel` (the model's `qpos0`, zero velocity).
//! * reset: `mj_resetData`, then the env's `reset_model` sets `qpos`, `qvel`
//!   (`set_state`: copy, then `mj_forward`).
//! * step (`do_simulation`): `ctrl ← action`, `mj_step` `frame_skip` times,
//!   then `mj_rnePostConstraint`. That last call only fills `cacc`,
//!   `cfrc_int` and `cfrc_ext` (contact forces), which the dynamics never
//!   read: an env that observes contact forces (Ant, Humanoid) makes it
//!   ([`Sim::rne_post_constraint`]); Hopper skips it.

use mujoco_rs::prelude::{MjData, MjModel};
use rand::Rng;
use rand_chacha::ChaCha8Rng;
use rand_distr::StandardNormal;

use crate::env::EnvError;

/// One simulation: the compiled model, its data, and the initial state.
pub(crate) struct Sim {
    data: MjData<Box<MjModel>>,
    init_qpos: Vec<f64>,
    init_qvel: Vec<f64>,
    frame_skip: usize,
}

impl Sim {
    /// Compiles `xml` (the model of env `id`); `frame_skip` physics steps per env step.
    pub(crate) fn load(id: &str, xml: &str, frame_skip: usize) -> Result<Self, EnvError> {
        let model = MjModel::from_xml_string(xml)
            .map_err(|e| EnvError::Other(format!("{id}: MuJoCo cannot load the model: {e}")))?;
        let data = MjData::try_new(Box::new(model))
            .map_err(|e| EnvError::Other(format!("{id}: MuJoCo cannot make the data: {e}")))?;
        Ok(Sim {
            init_qpos: data.qpos().to_vec(),
            init_qvel: data.qvel().to_vec(),
            data,
            frame_skip,
        })
    }

    /// Number of position coordinates (`nq`).
    pub(crate) fn nq(&self) -> usize {
        self.init_qpos.len()
    }

    /// Number of velocity coordinates (`nv`).
    pub(crate) fn nv(&self) -> usize {
        self.init_qvel.len()
    }

    /// Number of actuators (`nu`), the action dimension.
    pub(crate) fn nu(&self) -> usize {
        self.data.ctrl().len()
    }

    /// The actuators' control ranges (`actuator_ctrlrange`), Gymnasium's action box.
    pub(crate) fn ctrl_range(&self) -> Vec<[f64; 2]> {
        self.data.model().actuator_ctrlrange().to_vec()
    }

    /// `init_qpos`: the position the reset noise is added to.
    pub(crate) fn init_qpos(&self) -> &[f64] {
        &self.init_qpos
    }

    /// Duration of one env step, `timestep · frame_skip` (Gymnasium's `dt`).
    pub(crate) fn dt(&self) -> f64 {
        self.data.model().opt().timestep * self.frame_skip as f64
    }

    /// `mj_resetData` then `set_state(qpos, qvel)`. The lengths are the
    /// model's (callers pass `nq` / `nv` values; checked by the public API).
    pub(crate) fn reset_to(&mut self, qpos: &[f64], qvel: &[f64]) {
        self.data.reset();
        self.data.qpos_mut().copy_from_slice(qpos);
        self.data.qvel_mut().copy_from_slice(qvel);
        self.data.forward();
    }

    /// Gymnasium's `reset_model` noise: `init + U(−scale, scale)` per
    /// coordinate, positions first, then velocities, then [`Sim::reset_to`].
    /// Drawn as NumPy's `uniform(low, high)` computes it, `low + (high − low)·u`
    /// with u in [0, 1), so a scale of 0 is no noise rather than an empty range.
    pub(crate) fn reset_uniform(&mut self, rng: &mut ChaCha8Rng, scale: f64) {
        let uniform =
            |rng: &mut ChaCha8Rng, x: f64| x + (-scale + 2.0 * scale * rng.random::<f64>());
        let qpos: Vec<f64> = self.init_qpos.iter().map(|&x| uniform(rng, x)).collect();
        let qvel: Vec<f64> = self.init_qvel.iter().map(|&x| uniform(rng, x)).collect();
        self.reset_to(&qpos, &qvel);
    }

    /// Ant's `reset_model` noise: positions `init + U(−scale,
    /// scale)` as in [`Sim::reset_uniform`], velocities `init + scale · N(0, 1)`.
    pub(crate) fn reset_uniform_normal(&mut self, rng: &mut ChaCha8Rng, scale: f64) {
        let qpos: Vec<f64> = self
            .init_qpos
            .iter()
            .map(|&x| x + (-scale + 2.0 * scale * rng.random::<f64>()))
            .collect();
        let qvel: Vec<f64> = self
            .init_qvel
            .iter()
            .map(|&x| x + scale * rng.sample::<f64, _>(StandardNormal))
            .collect();
        self.reset_to(&qpos, &qvel);
    }

    /// `mj_rnePostConstraint`: fills `cacc`, `cfrc_int` and `cfrc_ext` for
    /// the state reached (Gymnasium calls it after every `do_simulation`).
    pub(crate) fn rne_post_constraint(&mut self) {
        self.data.rne_post_constraint();
    }

    /// Cartesian position of body `body`'s frame (`data.xpos`).
    pub(crate) fn xpos(&self, body: usize) -> [f64; 3] {
        self.data.xpos()[body]
    }

    /// Cartesian position of each body's centre of mass (`data.xipos`).
    pub(crate) fn xipos(&self) -> &[[f64; 3]] {
        self.data.xipos()
    }

    /// Mass of each body (`model.body_mass`), the world's (0) included.
    pub(crate) fn body_mass(&self) -> &[f64] {
        self.data.model().body_mass()
    }

    /// Com-based inertia and mass per body (`data.cinert`, 10 per body).
    pub(crate) fn cinert(&self) -> &[[f64; 10]] {
        self.data.cinert()
    }

    /// Com-based velocity per body (`data.cvel`, rotation then translation).
    pub(crate) fn cvel(&self) -> &[[f64; 6]] {
        self.data.cvel()
    }

    /// Actuator forces in joint space (`data.qfrc_actuator`, `nv`).
    pub(crate) fn qfrc_actuator(&self) -> &[f64] {
        self.data.qfrc_actuator()
    }

    /// Number of bodies, the world (0) included.
    pub(crate) fn nbody(&self) -> usize {
        self.data.xpos().len()
    }

    /// Com-based external forces per body (`data.cfrc_ext`, 6 per body).
    pub(crate) fn cfrc_ext(&self) -> &[[f64; 6]] {
        self.data.cfrc_ext()
    }

    /// `do_simulation`: sets the controls (MuJoCo clamps them to
    /// `ctrlrange` itself) and advances `frame_skip` physics steps.
    pub(crate) fn step(&mut self, ctrl: &[f64]) {
        self.data.ctrl_mut().copy_from_slice(ctrl);
        for _ in 0..self.frame_skip {
            self.data.step();
        }
    }

    /// Joint positions.
    pub(crate) fn qpos(&self) -> &[f64] {
        self.data.qpos()
    }

    /// Joint velocities.
    pub(crate) fn qvel(&self) -> &[f64] {
        self.data.qvel()
    }
}
