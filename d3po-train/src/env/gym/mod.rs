//! The MO-Gymnasium bridge: any environment registered with Gymnasium or
//! MO-Gymnasium, simulated by Python worker processes.
//!
//! Ids: `gym:ID` always means the Python env `ID`; a plain id that no native
//! environment has falls through to Python (so `mo-lunar-lander-v3` works as
//! is, while `minecart-v0` and `mo-hopper-2obj-v5` are native and
//! `gym:minecart-v0`, `gym:mo-hopper-2obj-v5` MO-Gymnasium's).
//! That choice is the registry's ([`super::registry::python_id`]): this
//! module only knows Python ids. An id Gymnasium does not register, or a
//! Python that cannot run, is [`EnvError::NoPythonEnv`].
//!
//! Transport: each worker is `python -I -c worker.py` (isolated, see
//! `process.rs`) hosting one or more envs; the trainer writes fixed-size
//! binary frames to its stdin and reads answers
//! from its stdout ([`protocol`]). A vector env spreads its envs over one
//! worker per core ([`GymPool`]); a single env ([`GymEnv`], used by
//! evaluation and `env rollout`) has its own worker. No libpython is linked.
//!
//! Semantics are Gymnasium's own, since Gymnasium runs them: `terminated` and
//! `truncated` as the env reports them, `reset(seed=…)` seeding, the
//! registered `max_episode_steps` (option `max_episode_steps=N|none`), and
//! same-step autoreset in vector envs (the final observation is returned
//! separately). Options `bridge_workers=N`, `bridge_timeout=SECONDS` (per
//! step, default 10), `bridge_start_timeout=SECONDS` (default 60),
//! `bridge_spin_us=N` and `bridge_worker_spin_us=N` (spin-before-block
//! budgets of the trainer's and the workers' reads, see `process.rs`) set the
//! bridge; every other option is a `gym.make` keyword argument (JSON literals
//! keep their type: `xml_file="…"`, `forward_reward_weight=2`).
//!
//! Ids `module:Env-v0` (after the prefix) import `module` first, so user
//! code can register envs (Gymnasium's own convention).
//!
//! Faults: a worker that dies, hangs past the timeout or raises is reported
//! with its traceback (from its stderr log; a hung one is asked for its
//! stack first) and the env becomes unusable; dropping the env kills and
//! reaps every worker and its process group; a worker whose trainer died
//! ends itself and its group (`process.rs`, `worker.py`).

mod pool;
mod process;
pub mod protocol;
pub mod python;

pub use pool::{BridgeOptions, GymPool, StepBuffers};

use super::{Action, BatchActions, EnvError, EnvOptions, EnvSpec, MoEnv, StepInfo};

/// The prefix that forces the Python bridge.
pub const PREFIX: &str = "gym:";

/// One Python env as a [`MoEnv`] (its own worker, no autoreset).
pub struct GymEnv {
    pool: GymPool,
    obs: Vec<f64>,
    final_obs: Vec<f64>,
    rewards: Vec<f64>,
    terminated: [bool; 1],
    truncated: [bool; 1],
    needs_reset: bool,
}

impl GymEnv {
    /// Starts a worker for the Python env `id` (without the `gym:` prefix).
    pub fn new(id: &str, options: EnvOptions) -> Result<Self, EnvError> {
        let pool = GymPool::spawn(id, options, 1, false)?;
        let (od, rd) = (pool.spec().obs_dim(), pool.spec().reward_dim());
        Ok(GymEnv {
            pool,
            obs: vec![0.0; od],
            final_obs: vec![0.0; od],
            rewards: vec![0.0; rd],
            terminated: [false],
            truncated: [false],
            needs_reset: true,
        })
    }

    /// Process id of the worker (tests kill it to check fault handling).
    pub fn worker_pid(&self) -> u32 {
        self.pool.worker_pids()[0]
    }
}

impl MoEnv for GymEnv {
    fn spec(&self) -> &EnvSpec {
        self.pool.spec()
    }

    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError> {
        self.needs_reset = true;
        self.pool.reset(&[seed], obs)?;
        self.needs_reset = false;
        Ok(())
    }

    fn step(
        &mut self,
        action: Action<'_>,
        obs: &mut [f64],
        reward: &mut [f64],
    ) -> Result<StepInfo, EnvError> {
        if self.needs_reset {
            return Err(EnvError::NeedsReset {
                env: self.spec().id.clone(),
            });
        }
        let spec = self.pool.spec();
        let index;
        let batch = match (action, &spec.action_space) {
            (Action::Discrete(_), super::ActionSpace::Discrete { n }) => {
                index = [super::discrete_index(&spec.id, action, *n)?];
                BatchActions::Discrete(&index)
            }
            (Action::Continuous(v), super::ActionSpace::Box(b)) => {
                if v.len() != b.dim() || v.iter().any(|x| x.is_nan()) {
                    return Err(EnvError::BadAction {
                        env: spec.id.clone(),
                        message: format!("expected {} finite values, got {:?}", b.dim(), v),
                    });
                }
                BatchActions::Continuous(v)
            }
            _ => {
                return Err(EnvError::BadAction {
                    env: spec.id.clone(),
                    message: "action kind does not match the action space".into(),
                });
            }
        };
        self.needs_reset = true;
        self.pool.step(
            batch,
            StepBuffers {
                obs: &mut self.obs,
                rewards: &mut self.rewards,
                terminated: &mut self.terminated,
                truncated: &mut self.truncated,
                final_obs: &mut self.final_obs,
            },
        )?;
        obs.copy_from_slice(&self.obs);
        reward.copy_from_slice(&self.rewards);
        let info = StepInfo {
            terminated: self.terminated[0],
            truncated: self.truncated[0],
        };
        self.needs_reset = info.done();
        Ok(info)
    }
}
