//! Evaluation of the preference-conditioned actor π(a | s, ω).

mod dense;
mod elementary;
#[cfg(feature = "alloc")]
mod owned;
mod rsqrt;
mod sample;
mod scratch;
pub(crate) mod tanh;

#[cfg(feature = "alloc")]
pub use owned::OwnedPolicy;
pub use scratch::Scratch;

use crate::error::Error;
use crate::format::{ActionSpace, Activation, Layout, ModelFile, Squash};
use crate::limits::{INPUT_CHUNK, MAX_HIDDEN_WIDTH};
use crate::preference::Preference;

/// A policy ready to evaluate: a validated [`Layout`] bound to its parameters.
///
/// Evaluation never panics or allocates; its only memory is a [`Scratch`]
/// (3.25 KiB, on the stack unless the caller provides one). A `Policy` is
/// `Copy` and `Sync`: share one between threads freely.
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
        self.forward_with(&mut Scratch::new(), obs, pref, out)
    }

    /// [`forward`](Self::forward) using the caller's scratch space.
    pub fn forward_with(
        &self,
        scratch: &mut Scratch,
        obs: &[f32],
        pref: &Preference,
        out: &mut [f32],
    ) -> Result<(), Error> {
        self.run(&mut scratch.chunk, &mut scratch.hidden, obs, pref, out)
    }

    /// The network: checks, then layer by layer into `out`.
    fn run(
        &self,
        chunk: &mut [f32; INPUT_CHUNK],
        hidden: &mut [f32; 2 * MAX_HIDDEN_WIDTH],
        obs: &[f32],
        pref: &Preference,
        out: &mut [f32],
    ) -> Result<(), Error> {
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
        let (h0, h1) = hidden.split_at_mut(MAX_HIDDEN_WIDTH);
        let last = l.num_layers() - 1;

        // Layer 0 reads [clip((obs − mean) / sqrt(var + ε)), ω], normalising
        // the observation a chunk at a time (no input-sized buffer).
        let (_, n0) = l.layer_dims(0);
        let w0 = &self.params[l.weights(0)];
        let y0: &mut [f32] = if last == 0 { &mut *out } else { &mut h0[..n0] };
        let mean = &self.params[l.obs_mean()];
        let var = &self.params[l.obs_var()];
        let (eps, clip) = (l.obs_epsilon(), l.obs_clip());
        let chunks = obs
            .chunks(INPUT_CHUNK)
            .zip(mean.chunks(INPUT_CHUNK))
            .zip(var.chunks(INPUT_CHUNK));
        // The first chunk starts from the bias, the others from y0.
        let mut base = Some(&self.params[l.bias(0)]);
        // Chunk k uses weight rows k·CHUNK…; `add` reads only as many rows as
        // the chunk has inputs.
        for (((o, m), v), rows) in chunks.zip(w0.chunks(INPUT_CHUNK * n0)) {
            let x = &mut chunk[..o.len()];
            for (((x, &o), &m), &v) in x.iter_mut().zip(o).zip(m).zip(v) {
                *x = ((o - m) * rsqrt::inv_sqrt(v + eps)).max(-clip).min(clip);
            }
            dense::add(x, rows, base.take(), y0);
        }
        dense::add(pref.as_slice(), &w0[l.obs_dim() * n0..], base, y0);
        if last > 0 {
            activate(l.activation(), y0);
        }

        // Further layers ping-pong between the two hidden buffers.
        for layer in 1..=last {
            let (n_in, n_out) = l.layer_dims(layer);
            let w = &self.params[l.weights(layer)];
            let b = &self.params[l.bias(layer)];
            let (x, y): (&[f32], &mut [f32]) = if layer % 2 == 1 {
                (
                    &h0[..n_in],
                    if layer == last {
                        &mut *out
                    } else {
                        &mut h1[..n_out]
                    },
                )
            } else {
                (
                    &h1[..n_in],
                    if layer == last {
                        &mut *out
                    } else {
                        &mut h0[..n_out]
                    },
                )
            };
            dense::dense(x, w, b, y);
            if layer < last {
                activate(l.activation(), y);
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
    /// (see [`Preference`]). On error `out` is left untouched.
    pub fn act(&self, obs: &[f32], pref: &[f32], out: &mut [f32]) -> Result<(), Error> {
        let pref = Preference::for_dim(pref, self.pref_dim())?;
        self.act_with(&mut Scratch::new(), obs, &pref, out)
    }

    /// [`act`](Self::act) with an already checked preference and the
    /// caller's scratch space: the fastest path, for control loops.
    pub fn act_with(
        &self,
        scratch: &mut Scratch,
        obs: &[f32],
        pref: &Preference,
        out: &mut [f32],
    ) -> Result<(), Error> {
        self.check_action_len(out)?;
        match self.layout.action() {
            ActionSpace::Continuous { squash, .. } => {
                // Staged in scratch so that `out` is written only on success.
                let mean = &mut scratch.logits[..out.len()];
                self.run(&mut scratch.chunk, &mut scratch.hidden, obs, pref, mean)?;
                self.squash(squash, mean);
                out.copy_from_slice(mean);
            }
            ActionSpace::Discrete { .. } => {
                out[0] = self.discrete_with(scratch, obs, pref, None)? as f32;
            }
        }
        Ok(())
    }

    /// Deterministic action index of a discrete model.
    pub fn act_discrete(&self, obs: &[f32], pref: &[f32]) -> Result<usize, Error> {
        let pref = Preference::for_dim(pref, self.pref_dim())?;
        self.discrete_with(&mut Scratch::new(), obs, &pref, None)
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
        self.sample_with(&mut Scratch::new(), obs, &pref, noise, out)
    }

    /// [`sample`](Self::sample) with a checked preference and caller scratch.
    pub fn sample_with(
        &self,
        scratch: &mut Scratch,
        obs: &[f32],
        pref: &Preference,
        noise: &[f32],
        out: &mut [f32],
    ) -> Result<(), Error> {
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
                let a = &mut scratch.logits[..out.len()];
                self.run(&mut scratch.chunk, &mut scratch.hidden, obs, pref, a)?;
                let log_std = &self.params[self.layout.log_std()];
                for (k, (a, &ls)) in a.iter_mut().zip(log_std).enumerate() {
                    let (z0, z1) = sample::gaussian_pair(noise[k & !1], noise[k | 1]);
                    *a += elementary::exp(ls) * if k % 2 == 0 { z0 } else { z1 };
                }
                self.squash(squash, a);
                out.copy_from_slice(a);
            }
            ActionSpace::Discrete { .. } => {
                out[0] = self.discrete_with(scratch, obs, pref, Some(noise[0]))? as f32;
            }
        }
        Ok(())
    }

    /// Argmax (`u = None`) or softmax draw at `u` of a discrete model.
    fn discrete_with(
        &self,
        scratch: &mut Scratch,
        obs: &[f32],
        pref: &Preference,
        u: Option<f32>,
    ) -> Result<usize, Error> {
        let ActionSpace::Discrete { n } = self.layout.action() else {
            return Err(Error::WrongActionKind);
        };
        let logits = &mut scratch.logits[..n as usize];
        self.run(&mut scratch.chunk, &mut scratch.hidden, obs, pref, logits)?;
        Ok(match u {
            None => sample::argmax(logits),
            Some(u) => sample::categorical(logits, u),
        })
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
                Squash::Identity => *a,
            };
        }
    }
}

fn activate(activation: Activation, h: &mut [f32]) {
    match activation {
        Activation::Tanh => tanh::tanh_in_place(h),
        Activation::Relu => h.iter_mut().for_each(|v| *v = v.max(0.0)),
    }
}
