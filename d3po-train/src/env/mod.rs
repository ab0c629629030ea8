//! Multi-objective environments: the [`MoEnv`] interface, its spaces and
//! metadata, the native environments, the vector wrapper and the registry.
//!
//! Conventions (identical to Gymnasium / MO-Gymnasium):
//! * `reset(Some(seed))` reseeds the environment's generator; `reset(None)`
//!   continues its stream, so a seeded first reset makes a whole run
//!   reproducible.
//! * `step` reports `terminated` (a terminal state of the MDP: do not
//!   bootstrap) and `truncated` (time limit or other cut: bootstrap from the
//!   observation) separately; both may be true.
//! * Observations, actions and rewards are `f64` at this interface; the
//!   trainer converts to `f32` for the networks.
//! * Continuous actions are clipped to the action bounds (documented per
//!   env); a wrong length or a NaN is an error. A discrete action out of
//!   range is an error.

use std::fmt;

pub mod building;
mod checks;
pub mod deep_sea_treasure;
pub mod fruit_tree;
mod fruit_tree_data;
pub mod gym;
pub mod minecart;
pub mod mountain_car;
#[cfg(feature = "mujoco")]
pub mod mujoco;
mod options;
pub mod registry;
pub mod resource_gathering;
mod seeding;
pub mod time_limit;
pub mod vector;

pub use checks::{clip_continuous, discrete_index};
pub use options::EnvOptions;
pub use registry::{ids, make};
pub use time_limit::TimeLimit;
pub use vector::{BatchActions, EpisodeStats, VectorEnv};

/// A box: per-dimension inclusive bounds (±∞ allowed).
#[derive(Clone, Debug, PartialEq)]
pub struct BoxSpace {
    /// Lower bounds.
    pub low: Vec<f64>,
    /// Upper bounds.
    pub high: Vec<f64>,
}

impl BoxSpace {
    /// A box of `dim` dimensions with the same bounds everywhere.
    pub fn uniform(dim: usize, low: f64, high: f64) -> Self {
        BoxSpace {
            low: vec![low; dim],
            high: vec![high; dim],
        }
    }
    /// Number of dimensions.
    pub fn dim(&self) -> usize {
        self.low.len()
    }
}

/// An action space.
#[derive(Clone, Debug, PartialEq)]
pub enum ActionSpace {
    /// `n` actions, numbered `0..n`.
    Discrete {
        /// Number of actions.
        n: usize,
    },
    /// A continuous box.
    Box(BoxSpace),
}

impl ActionSpace {
    /// Length of the action vector: the box dimension, or 1 for discrete.
    pub fn len(&self) -> usize {
        match self {
            ActionSpace::Discrete { .. } => 1,
            ActionSpace::Box(b) => b.dim(),
        }
    }
    /// Never true for a valid space (kept for clippy's `len_without_is_empty`).
    pub fn is_empty(&self) -> bool {
        self.len() == 0
    }
}

/// An action handed to [`MoEnv::step`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Action<'a> {
    /// Index of a discrete action.
    Discrete(usize),
    /// A continuous action vector (clipped to the bounds by the env).
    Continuous(&'a [f64]),
}

/// Everything a user needs to know about an environment.
#[derive(Clone, Debug, PartialEq)]
pub struct EnvSpec {
    /// Registry id, e.g. `deep-sea-treasure-v0`.
    pub id: String,
    /// Observation space.
    pub obs_space: BoxSpace,
    /// Action space.
    pub action_space: ActionSpace,
    /// One name per objective; its length is the reward dimension.
    pub objectives: Vec<String>,
    /// Default hypervolume reference point (maximisation), one per objective.
    pub ref_point: Vec<f64>,
    /// Default evaluation discount γ for fronts (the paper's App. I).
    pub gamma: f64,
    /// Episode limit applied by the registry (truncation), if any.
    pub max_episode_steps: Option<usize>,
    /// A continuous action outside the Box is clipped to it by the env (every
    /// env but building-9d with `clip_actions=false`, whose bounds are
    /// nominal). An exported model treats its mean the same way.
    pub clips_actions: bool,
}

impl EnvSpec {
    /// Number of objectives.
    pub fn reward_dim(&self) -> usize {
        self.objectives.len()
    }
    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.obs_space.dim()
    }
}

/// What a step reports besides the observation and the reward vector.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct StepInfo {
    /// The MDP reached a terminal state.
    pub terminated: bool,
    /// The episode was cut (time limit); the observation is still valid.
    pub truncated: bool,
}

impl StepInfo {
    /// The episode is over, either way.
    pub fn done(&self) -> bool {
        self.terminated || self.truncated
    }
}

/// Errors of environments and the registry.
#[derive(Clone, Debug, PartialEq)]
pub enum EnvError {
    /// No environment has this id.
    UnknownId {
        /// The id asked for.
        id: String,
        /// The native ids.
        known: Vec<String>,
        /// Why the Python bridge does not provide it either (`None`: only
        /// the native envs were asked).
        bridge: Option<String>,
    },
    /// The Python bridge cannot provide `id`: Gymnasium / MO-Gymnasium do
    /// not register it, or Python cannot run to ask them (`reason` says which).
    NoPythonEnv {
        /// The Python id (without `gym:`).
        id: String,
        /// What the bridge found.
        reason: String,
    },
    /// An option key the environment does not know, or a bad value.
    BadOption {
        /// Environment id.
        env: String,
        /// What is wrong.
        message: String,
    },
    /// The action does not fit the action space.
    BadAction {
        /// Environment id.
        env: String,
        /// What is wrong.
        message: String,
    },
    /// `step` before `reset`, or after the episode ended without a reset.
    NeedsReset {
        /// Environment id.
        env: String,
    },
    /// Anything else (data files, external processes).
    Other(String),
}

impl fmt::Display for EnvError {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            EnvError::UnknownId { id, known, bridge } => {
                write!(
                    f,
                    "unknown environment id '{id}': no native env has it (native ids: {})",
                    known.join(", ")
                )?;
                match bridge {
                    Some(reason) => write!(f, ", and no Python env either: {reason}"),
                    None => Ok(()),
                }
            }
            EnvError::NoPythonEnv { id, reason } => {
                write!(f, "no Python environment '{id}': {reason}")
            }
            EnvError::BadOption { env, message } => write!(f, "{env}: bad option: {message}"),
            EnvError::BadAction { env, message } => write!(f, "{env}: bad action: {message}"),
            EnvError::NeedsReset { env } => {
                write!(
                    f,
                    "{env}: step called before reset or after the episode ended"
                )
            }
            EnvError::Other(m) => f.write_str(m),
        }
    }
}

impl std::error::Error for EnvError {}

/// A multi-objective environment with a vector reward.
///
/// Buffers are supplied by the caller so that stepping never allocates:
/// `obs` has `spec().obs_dim()` entries, `reward` has `spec().reward_dim()`.
pub trait MoEnv: Send {
    /// The environment's spaces and metadata.
    fn spec(&self) -> &EnvSpec;
    /// Starts an episode; writes the first observation.
    fn reset(&mut self, seed: Option<u64>, obs: &mut [f64]) -> Result<(), EnvError>;
    /// Advances one step; writes the next observation and the reward vector.
    fn step(
        &mut self,
        action: Action<'_>,
        obs: &mut [f64],
        reward: &mut [f64],
    ) -> Result<StepInfo, EnvError>;
    /// The env's known Pareto front of γ-discounted returns (for plots),
    /// where the env has one: the grid worlds' exact fronts, Minecart's
    /// MO-Gymnasium approximation.
    fn known_front(&self, _gamma: f64) -> Option<Vec<Vec<f64>>> {
        None
    }
}
