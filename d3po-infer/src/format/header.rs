use serde::{Deserialize, Serialize};

use crate::limits::MAX_HIDDEN_LAYERS;

/// How the network's output becomes an action.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum ActionSpace {
    /// A Box action: the output is the mean of a Gaussian with a
    /// state-independent log-std stored in the file.
    Continuous {
        /// Number of action components.
        dim: u32,
        /// How the mean (or a sample) is mapped into the bounds.
        squash: Squash,
    },
    /// A Discrete action: the output is a vector of logits.
    Discrete {
        /// Number of actions.
        n: u32,
    },
}

/// Mapping of a continuous network output into `[low, high]`.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Squash {
    /// `clamp(x, low, high)` — what PPO-style trainers (and d3po-train) do:
    /// the Gaussian lives in action space and the environment clips.
    Clip,
    /// `low + (tanh(x) + 1) / 2 · (high − low)`.
    Tanh,
    /// `x` unchanged: for a plant that takes any finite action, where the
    /// bounds are nominal (building-9d with `clip_actions=false`, as the
    /// reference environment). Tag 2; readers before it reject the header.
    Identity,
}

/// Hidden-layer non-linearity.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Serialize, Deserialize)]
pub enum Activation {
    /// tanh (the paper's choice), evaluated with [`fast_tanh`](crate::fast_tanh).
    Tanh,
    /// max(0, x).
    Relu,
}

/// The model header: every size and setting needed to interpret the
/// parameter blob. Encoded with postcard; strings are borrowed from the file.
#[derive(Clone, Copy, Debug, PartialEq, Serialize, Deserialize)]
pub struct Header<'a> {
    /// Observation dimension.
    pub obs_dim: u32,
    /// Preference dimension d (number of objectives).
    pub pref_dim: u32,
    /// Action space and output mapping.
    pub action: ActionSpace,
    /// Number of hidden layers actually used (0 = linear policy).
    pub hidden_layers: u8,
    /// Widths of the hidden layers; entries past `hidden_layers` must be 0.
    pub hidden_sizes: [u32; MAX_HIDDEN_LAYERS],
    /// Hidden-layer activation.
    pub activation: Activation,
    /// Normalised observations are clamped to `[-obs_clip, obs_clip]`
    /// (finite, > 0; use a large value such as 1e30 for "no clip").
    pub obs_clip: f32,
    /// ε in `(obs − mean) / sqrt(var + ε)` (finite, ≥ 0).
    pub obs_epsilon: f32,
    /// Objective names joined by `'\n'`, exactly `pref_dim` non-empty names.
    #[serde(borrow)]
    pub objectives: &'a str,
    /// Id of the environment the policy was trained on (may be empty).
    #[serde(borrow)]
    pub env_id: &'a str,
}

impl<'a> Header<'a> {
    /// Names of the objectives, in preference order.
    pub fn objective_names(&self) -> impl Iterator<Item = &'a str> + 'a {
        self.objectives.split('\n')
    }

    /// Hidden-layer widths in use.
    pub fn hidden(&self) -> &[u32] {
        let n = (self.hidden_layers as usize).min(MAX_HIDDEN_LAYERS);
        &self.hidden_sizes[..n]
    }
}
