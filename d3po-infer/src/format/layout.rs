use core::ops::Range;

use super::header::{ActionSpace, Activation, Header};
use crate::error::Error;
use crate::limits::{
    MAX_ACTION_DIM, MAX_HIDDEN_LAYERS, MAX_HIDDEN_WIDTH, MAX_INPUT_DIM, MAX_PARAMS, MAX_PREF_DIM,
};

/// Most dense layers: the hidden ones plus the output layer.
const MAX_LAYERS: usize = MAX_HIDDEN_LAYERS + 1;

/// Where every array lives in the parameter blob, derived from a validated
/// [`Header`]. The blob holds, in this order (all `f32`):
///
/// 1. `obs_mean[obs_dim]`, `obs_var[obs_dim]` — the observation normaliser;
/// 2. continuous only: `action_low[dim]`, `action_high[dim]`, `log_std[dim]`;
/// 3. per dense layer `l` (hidden layers, then the output layer):
///    `weight[in_l × out_l]` input-major (`weight[i * out_l + o]`), then
///    `bias[out_l]`. The first layer's input is `[normalised obs, ω]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Layout {
    obs_dim: usize,
    pref_dim: usize,
    action: ActionSpace,
    activation: Activation,
    obs_clip: f32,
    obs_epsilon: f32,
    layers: usize,
    /// `widths[0]` is the input, `widths[layers]` the output.
    widths: [usize; MAX_LAYERS + 1],
    weight_at: [usize; MAX_LAYERS],
    bias_at: [usize; MAX_LAYERS],
    bounds_at: usize,
    param_count: usize,
}

fn dim(what: &'static str, value: u32, max: usize) -> Result<usize, Error> {
    let v = value as usize;
    if v == 0 || v > max {
        return Err(Error::DimOutOfRange {
            what,
            value: value as u64,
            max: max as u64,
        });
    }
    Ok(v)
}

/// A running offset that refuses to overflow or exceed [`MAX_PARAMS`].
struct Cursor(usize);

impl Cursor {
    fn take(&mut self, len: usize) -> Result<usize, Error> {
        let start = self.0;
        self.0 = start
            .checked_add(len)
            .filter(|&end| end <= MAX_PARAMS)
            .ok_or(Error::DimOutOfRange {
                what: "parameter count",
                value: start as u64 + len as u64,
                max: MAX_PARAMS as u64,
            })?;
        Ok(start)
    }
}

impl Layout {
    /// Validates every size and setting of `header` and derives the layout.
    pub fn from_header(header: &Header<'_>) -> Result<Self, Error> {
        let obs_dim = dim("obs_dim", header.obs_dim, MAX_INPUT_DIM)?;
        let pref_dim = dim("pref_dim", header.pref_dim, MAX_PREF_DIM)?;
        let input = obs_dim + pref_dim;
        if input > MAX_INPUT_DIM {
            return Err(Error::DimOutOfRange {
                what: "input dim (obs_dim + pref_dim)",
                value: input as u64,
                max: MAX_INPUT_DIM as u64,
            });
        }
        let out = match header.action {
            ActionSpace::Continuous { dim: d, .. } => dim("action dim", d, MAX_ACTION_DIM)?,
            ActionSpace::Discrete { n } => dim("number of actions", n, MAX_ACTION_DIM)?,
        };
        let hidden = header.hidden_layers as usize;
        if hidden > MAX_HIDDEN_LAYERS {
            return Err(Error::DimOutOfRange {
                what: "hidden layer count",
                value: hidden as u64,
                max: MAX_HIDDEN_LAYERS as u64,
            });
        }
        let mut widths = [0usize; MAX_LAYERS + 1];
        widths[0] = input;
        for (l, &size) in header.hidden_sizes.iter().enumerate() {
            if l < hidden {
                widths[l + 1] = dim("hidden layer width", size, MAX_HIDDEN_WIDTH)?;
            } else if size != 0 {
                return Err(Error::InvalidHeader {
                    what: "unused hidden sizes must be 0",
                });
            }
        }
        let layers = hidden + 1;
        widths[layers] = out;

        if !(header.obs_clip.is_finite() && header.obs_clip > 0.0) {
            return Err(Error::InvalidHeader {
                what: "obs_clip must be finite and > 0",
            });
        }
        if !(header.obs_epsilon.is_finite() && header.obs_epsilon >= 0.0) {
            return Err(Error::InvalidHeader {
                what: "obs_epsilon must be finite and >= 0",
            });
        }
        if !header.objectives.is_empty() {
            let mut found = 0usize;
            for name in header.objective_names() {
                if name.is_empty() {
                    return Err(Error::InvalidHeader {
                        what: "empty objective name",
                    });
                }
                found += 1;
            }
            if found != pref_dim {
                return Err(Error::ObjectiveNames {
                    found,
                    expected: pref_dim,
                });
            }
        }

        let mut cursor = Cursor(0);
        cursor.take(2 * obs_dim)?;
        let bounds_at = cursor.0;
        if let ActionSpace::Continuous { .. } = header.action {
            cursor.take(3 * out)?;
        }
        let mut weight_at = [0usize; MAX_LAYERS];
        let mut bias_at = [0usize; MAX_LAYERS];
        for l in 0..layers {
            weight_at[l] = cursor.take(widths[l] * widths[l + 1])?;
            bias_at[l] = cursor.take(widths[l + 1])?;
        }
        Ok(Layout {
            obs_dim,
            pref_dim,
            action: header.action,
            activation: header.activation,
            obs_clip: header.obs_clip,
            obs_epsilon: header.obs_epsilon,
            layers,
            widths,
            weight_at,
            bias_at,
            bounds_at,
            param_count: cursor.0,
        })
    }

    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.obs_dim
    }
    /// Preference dimension (number of objectives).
    pub fn pref_dim(&self) -> usize {
        self.pref_dim
    }
    /// Network input width: `obs_dim + pref_dim`.
    pub fn input_dim(&self) -> usize {
        self.widths[0]
    }
    /// Network output width: action dimension, or number of discrete actions.
    pub fn output_dim(&self) -> usize {
        self.widths[self.layers]
    }
    /// Action space of the model.
    pub fn action(&self) -> ActionSpace {
        self.action
    }
    /// Hidden activation.
    pub fn activation(&self) -> Activation {
        self.activation
    }
    /// Clamp of normalised observations.
    pub fn obs_clip(&self) -> f32 {
        self.obs_clip
    }
    /// ε of the observation normaliser.
    pub fn obs_epsilon(&self) -> f32 {
        self.obs_epsilon
    }
    /// Number of dense layers (hidden layers + output layer).
    pub fn num_layers(&self) -> usize {
        self.layers
    }
    /// `(inputs, outputs)` of dense layer `l` (`l < num_layers()`).
    pub fn layer_dims(&self, l: usize) -> (usize, usize) {
        let l = l.min(self.layers - 1);
        (self.widths[l], self.widths[l + 1])
    }
    /// Total number of `f32` parameters.
    pub fn param_count(&self) -> usize {
        self.param_count
    }
    /// Observation means.
    pub fn obs_mean(&self) -> Range<usize> {
        0..self.obs_dim
    }
    /// Observation variances.
    pub fn obs_var(&self) -> Range<usize> {
        self.obs_dim..2 * self.obs_dim
    }
    /// Lower action bounds (empty for discrete models).
    pub fn action_low(&self) -> Range<usize> {
        self.continuous_block(0)
    }
    /// Upper action bounds (empty for discrete models).
    pub fn action_high(&self) -> Range<usize> {
        self.continuous_block(1)
    }
    /// Log standard deviations of the Gaussian (empty for discrete models).
    pub fn log_std(&self) -> Range<usize> {
        self.continuous_block(2)
    }
    fn continuous_block(&self, k: usize) -> Range<usize> {
        match self.action {
            ActionSpace::Continuous { .. } => {
                let d = self.output_dim();
                self.bounds_at + k * d..self.bounds_at + (k + 1) * d
            }
            ActionSpace::Discrete { .. } => self.bounds_at..self.bounds_at,
        }
    }
    /// Input-major weights of dense layer `l`.
    pub fn weights(&self, l: usize) -> Range<usize> {
        let (i, o) = self.layer_dims(l);
        let at = self.weight_at[l.min(self.layers - 1)];
        at..at + i * o
    }
    /// Biases of dense layer `l`.
    pub fn bias(&self, l: usize) -> Range<usize> {
        let (_, o) = self.layer_dims(l);
        let at = self.bias_at[l.min(self.layers - 1)];
        at..at + o
    }

    /// Checks the values of a parameter blob of this layout: all finite,
    /// variances ≥ 0, `low ≤ high`. `value(i)` returns parameter `i`.
    pub fn check_params(&self, value: impl Fn(usize) -> f32) -> Result<(), Error> {
        for index in 0..self.param_count {
            if !value(index).is_finite() {
                return Err(Error::NonFiniteParam { index });
            }
        }
        for index in self.obs_var() {
            if value(index) < 0.0 {
                return Err(Error::InvalidParam {
                    what: "observation variance < 0",
                    index,
                });
            }
        }
        for (lo, hi) in self.action_low().zip(self.action_high()) {
            if value(lo) > value(hi) {
                return Err(Error::InvalidParam {
                    what: "action low > high",
                    index: lo,
                });
            }
        }
        Ok(())
    }
}
