//! Evaluation of the preference-conditioned actor π(a | s, ω).

mod dense;
mod sample;
pub(crate) mod tanh;

use crate::error::Error;
use crate::format::{ActionSpace, Activation, Layout, ModelFile, Squash};
use crate::limits::{MAX_HIDDEN_WIDTH, MAX_INPUT_DIM};
use crate::preference::Preference;

/// A policy ready to evaluate: a validated [`Layout`] bound to its parameters.
///
/// Evaluation uses only stack scratch space (≤ `MAX_INPUT_DIM + 2 ·
/// MAX_HIDDEN_WIDTH` floats, 6 KiB) and never panics or allocates. A `Policy`
/// is `Copy` and `Sync`: share one between threads freely.
#[derive(Clone, Copy, Debug)]
pub struct Policy<'a> {
    layout: Layout,
    params: &'a [f32],
}

impl<'a> Policy<'a> {
    /// Binds `params` (in `layout` order) to `layout`, checking their length
    /// and values as the file reader does.
    pub fn new(layout: Layout, params: &'a [f32]) -> Result<Self, Error> {
        if params.len() != layout.param_count() {
            return Err(Error::ParamCount {
                expected: layout.param_count(),
                found: params.len(),
            });
        }
        layout.check_params(|i| params[i])?;
        Ok(Policy { layout, params })
    }

    /// Loads a model file without copying its weights. The bytes must be
    /// 4-byte aligned (use [`include_model!`](crate::include_model)), else
    /// [`Error::Misaligned`]; [`Policy::from_bytes_into`] always works.
    pub fn from_bytes(bytes: &'a [u8]) -> Result<Self, Error> {
        let file = ModelFile::parse(bytes)?;
        Ok(Policy {
            layout: file.layout,
            params: file.params_zero_copy()?,
        })
    }

    /// Loads a model file, copying its weights into the front of `storage`
    /// (at least `layout().param_count()` floats; [`Error::BufferTooSmall`]
    /// says how many are needed).
    pub fn from_bytes_into(bytes: &[u8], storage: &'a mut [f32]) -> Result<Self, Error> {
        let file = ModelFile::parse(bytes)?;
        let n = file.layout.param_count();
        if storage.len() < n {
            return Err(Error::BufferTooSmall {
                needed: n,
                len: storage.len(),
            });
        }
        let (dst, _) = storage.split_at_mut(n);
        file.copy_params(dst)?;
        Ok(Policy {
            layout: file.layout,
            params: dst,
        })
    }

    /// The model's layout (dimensions, action space, parameter ranges).
    pub fn layout(&self) -> &Layout {
        &self.layout
    }

    /// The bound parameters.
    pub fn params(&self) -> &'a [f32] {
        self.params
    }

    /// Observation dimension.
    pub fn obs_dim(&self) -> usize {
        self.layout.obs_dim()
    }

    /// Preference dimension.
    pub fn pref_dim(&self) -> usize {
        self.layout.pref_dim()
    }

    /// Length of the action buffer [`act`](Self::act) and
    /// [`sample`](Self::sample) write: the action dimension, or 1 for a
    /// discrete model (the action index as `f32`).
    pub fn action_len(&self) -> usize {
        match self.layout.action() {
            ActionSpace::Continuous { .. } => self.layout.output_dim(),
            ActionSpace::Discrete { .. } => 1,
        }
    }

    /// Length of the uniform noise [`sample`](Self::sample) needs: the action
    /// dimension rounded up to even (Box–Muller pairs), or 1 for discrete.
    pub fn noise_len(&self) -> usize {
        match self.layout.action() {
            ActionSpace::Continuous { .. } => self.layout.output_dim().div_ceil(2) * 2,
            ActionSpace::Discrete { .. } => 1,
        }
    }

    /// Raw network output (Gaussian mean, or logits) for `obs` and a checked
    /// preference; `out` must hold `layout().output_dim()` values.
    pub fn forward(&self, obs: &[f32], pref: &Preference, out: &mut [f32]) -> Result<(), Error> {
        let l = &self.layout;
        if obs.len() != l.obs_dim() {
            return Err(Error::ObsLength {
                expected: l.obs_dim(),
                found: obs.len(),
            });
        }
        if pref.dim() != l.pref_dim() {
            return Err(Error::PrefLength {
                expected: l.pref_dim(),
                found: pref.dim(),
            });
        }
        if out.len() != l.output_dim() {
            return Err(Error::OutputLength {
                expected: l.output_dim(),
                found: out.len(),
            });
        }
        if let Some(index) = obs.iter().position(|o| !o.is_finite()) {
            return Err(Error::ObsNonFinite { index });
        }

        // Input = [clip((obs − mean) / sqrt(var + ε)), ω].
        let mut input = [0.0f32; MAX_INPUT_DIM];
        let (x_obs, x_rest) = input.split_at_mut(l.obs_dim());
        let mean = &self.params[l.obs_mean()];
        let var = &self.params[l.obs_var()];
        let (eps, clip) = (l.obs_epsilon(), l.obs_clip());
        for (((x, &o), &m), &v) in x_obs.iter_mut().zip(obs).zip(mean).zip(var) {
            *x = ((o - m) / libm::sqrtf(v + eps)).max(-clip).min(clip);
        }
        x_rest[..l.pref_dim()].copy_from_slice(pref.as_slice());

        // Dense layers, ping-ponging between two stack buffers.
        let mut bufs = [[0.0f32; MAX_HIDDEN_WIDTH]; 2];
        let last = l.num_layers() - 1;
        for layer in 0..=last {
            let (n_in, n_out) = l.layer_dims(layer);
            let w = &self.params[l.weights(layer)];
            let b = &self.params[l.bias(layer)];
            let (first, second) = bufs.split_at_mut(1);
            let (prev, next) = if layer % 2 == 1 {
                (&first[0], &mut second[0])
            } else {
                (&second[0], &mut first[0])
            };
            let x = if layer == 0 {
                &input[..n_in]
            } else {
                &prev[..n_in]
            };
            if layer == last {
                dense::dense(x, w, b, out);
            } else {
                let h = &mut next[..n_out];
                dense::dense(x, w, b, h);
                match l.activation() {
                    Activation::Tanh => tanh::tanh_in_place(h),
                    Activation::Relu => h.iter_mut().for_each(|v| *v = v.max(0.0)),
                }
            }
        }
        if let Some(index) = out.iter().position(|o| !o.is_finite()) {
            return Err(Error::NonFiniteOutput { index });
        }
        Ok(())
    }

    /// Deterministic action: the Gaussian mean mapped into the bounds (clip or
    /// tanh-squash, as the header says), or the argmax for a discrete model
    /// (written as `out[0] = index as f32`). `pref` is checked and normalised
    /// (see [`Preference`]).
    pub fn act(&self, obs: &[f32], pref: &[f32], out: &mut [f32]) -> Result<(), Error> {
        self.act_with(obs, &Preference::for_dim(pref, self.pref_dim())?, out)
    }

    /// [`act`](Self::act) with an already checked preference.
    pub fn act_with(&self, obs: &[f32], pref: &Preference, out: &mut [f32]) -> Result<(), Error> {
        self.check_action_len(out)?;
        match self.layout.action() {
            ActionSpace::Continuous { squash, .. } => {
                self.forward(obs, pref, out)?;
                self.squash(squash, out);
            }
            ActionSpace::Discrete { n } => {
                let mut logits = [0.0f32; MAX_HIDDEN_WIDTH];
                let logits = &mut logits[..n as usize];
                self.forward(obs, pref, logits)?;
                out[0] = sample::argmax(logits) as f32;
            }
        }
        Ok(())
    }

    /// Deterministic action index of a discrete model.
    pub fn act_discrete(&self, obs: &[f32], pref: &[f32]) -> Result<usize, Error> {
        let ActionSpace::Discrete { n } = self.layout.action() else {
            return Err(Error::WrongActionKind);
        };
        let mut logits = [0.0f32; MAX_HIDDEN_WIDTH];
        let logits = &mut logits[..n as usize];
        self.forward(obs, &Preference::for_dim(pref, self.pref_dim())?, logits)?;
        Ok(sample::argmax(logits))
    }

    /// Stochastic action from caller-supplied uniform noise in [0, 1)
    /// (`noise_len()` values). Continuous: `mean + exp(log_std) · z` with z
    /// from Box–Muller, then mapped into the bounds like [`act`](Self::act);
    /// discrete: a draw from softmax(logits) by inverse CDF (`out[0]`).
    pub fn sample(
        &self,
        obs: &[f32],
        pref: &[f32],
        noise: &[f32],
        out: &mut [f32],
    ) -> Result<(), Error> {
        let pref = Preference::for_dim(pref, self.pref_dim())?;
        self.check_action_len(out)?;
        if noise.len() != self.noise_len() {
            return Err(Error::NoiseLength {
                expected: self.noise_len(),
                found: noise.len(),
            });
        }
        sample::check_uniform(noise)?;
        match self.layout.action() {
            ActionSpace::Continuous { squash, .. } => {
                self.forward(obs, &pref, out)?;
                let log_std = &self.params[self.layout.log_std()];
                for (k, (a, &ls)) in out.iter_mut().zip(log_std).enumerate() {
                    let (z0, z1) = sample::gaussian_pair(noise[k & !1], noise[k | 1]);
                    let z = if k % 2 == 0 { z0 } else { z1 };
                    *a += libm::expf(ls) * z;
                }
                self.squash(squash, out);
            }
            ActionSpace::Discrete { n } => {
                let mut logits = [0.0f32; MAX_HIDDEN_WIDTH];
                let logits = &mut logits[..n as usize];
                self.forward(obs, &pref, logits)?;
                out[0] = sample::categorical(logits, noise[0]) as f32;
            }
        }
        Ok(())
    }

    fn check_action_len(&self, out: &[f32]) -> Result<(), Error> {
        if out.len() != self.action_len() {
            return Err(Error::OutputLength {
                expected: self.action_len(),
                found: out.len(),
            });
        }
        Ok(())
    }

    fn squash(&self, squash: Squash, out: &mut [f32]) {
        let low = &self.params[self.layout.action_low()];
        let high = &self.params[self.layout.action_high()];
        for ((a, &lo), &hi) in out.iter_mut().zip(low).zip(high) {
            *a = match squash {
                // max/min, not clamp: never panics, and lo ≤ hi is validated.
                Squash::Clip => a.max(lo).min(hi),
                Squash::Tanh => lo + 0.5 * (tanh::fast_tanh(*a) + 1.0) * (hi - lo),
            };
        }
    }
}
