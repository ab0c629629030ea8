//! `d3po.Policy`: a model file loaded by d3po-infer, evaluated on NumPy
//! arrays. The same code as the C ABI's `d3po_policy_act`, so the actions
//! are bit-identical to a controller's.

use d3po_infer::{ActionSpace, Activation, OwnedPolicy, Preference, Scratch, Squash};
use numpy::{PyArray1, PyArray2, PyArrayMethods, PyReadonlyArray2, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};

use crate::D3poError;

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_class::<Policy>()
}

/// A preference-conditioned policy π(a | s, ω) from a `.d3po` model file.
#[pyclass(frozen, module = "d3po._native")]
pub struct Policy {
    inner: OwnedPolicy,
}

impl Policy {
    /// Rows of `(n, width)` arrays as f32 slices, checked against the model.
    fn check_batch(
        &self,
        obs: &PyReadonlyArray2<'_, f32>,
        omega: &PyReadonlyArray2<'_, f32>,
    ) -> PyResult<usize> {
        let p = self.inner.policy();
        let (n, d) = (obs.shape()[0], obs.shape()[1]);
        if d != p.obs_dim() {
            return Err(PyValueError::new_err(format!(
                "obs has {d} columns; the model's observation has {}",
                p.obs_dim()
            )));
        }
        if omega.shape()[0] != n {
            return Err(PyValueError::new_err(format!(
                "omega has {} rows and obs {n}: one preference per observation",
                omega.shape()[0]
            )));
        }
        if omega.shape()[1] != p.pref_dim() {
            return Err(PyValueError::new_err(format!(
                "omega has {} columns; the model has {} objectives",
                omega.shape()[1],
                p.pref_dim()
            )));
        }
        Ok(n)
    }

    /// Row `i` of a batch error, so a user can find the bad input.
    fn row_error(i: usize, e: d3po_infer::Error) -> PyErr {
        PyValueError::new_err(format!("row {i}: {e}"))
    }
}

#[pymethods]
impl Policy {
    /// Parses and checks a model file's bytes.
    #[staticmethod]
    fn from_bytes(bytes: &[u8]) -> PyResult<Self> {
        let inner = OwnedPolicy::from_bytes(bytes)
            .map_err(|e| D3poError::new_err(format!("not a usable d3po model: {e}")))?;
        Ok(Policy { inner })
    }

    /// Observation dimension.
    #[getter]
    fn obs_dim(&self) -> usize {
        self.inner.policy().obs_dim()
    }

    /// Number of objectives (the length of ω).
    #[getter]
    fn pref_dim(&self) -> usize {
        self.inner.policy().pref_dim()
    }

    /// Length of one action: the action dimension, or 1 for a discrete model.
    #[getter]
    fn action_len(&self) -> usize {
        self.inner.policy().action_len()
    }

    /// Length of the uniform noise one `sample` needs.
    #[getter]
    fn noise_len(&self) -> usize {
        self.inner.policy().noise_len()
    }

    /// Number of actions of a discrete model, None for a continuous one.
    #[getter]
    fn n_actions(&self) -> Option<u32> {
        match self.inner.policy().layout().action() {
            ActionSpace::Discrete { n } => Some(n),
            ActionSpace::Continuous { .. } => None,
        }
    }

    /// Deterministic actions for `n` observations and preferences, into
    /// `out` (`(n, action_len)` float32). The GIL is released.
    fn act_into(
        &self,
        py: Python<'_>,
        obs: PyReadonlyArray2<'_, f32>,
        omega: PyReadonlyArray2<'_, f32>,
        out: &Bound<'_, PyArray2<f32>>,
    ) -> PyResult<()> {
        self.batch(py, obs, omega, None, out)
    }

    /// Stochastic actions from uniform noise in [0, 1) (`(n, noise_len)`).
    fn sample_into(
        &self,
        py: Python<'_>,
        obs: PyReadonlyArray2<'_, f32>,
        omega: PyReadonlyArray2<'_, f32>,
        noise: PyReadonlyArray2<'_, f32>,
        out: &Bound<'_, PyArray2<f32>>,
    ) -> PyResult<()> {
        if noise.shape()[1] != self.noise_len() || noise.shape()[0] != obs.shape()[0] {
            return Err(PyValueError::new_err(format!(
                "noise must have shape ({}, {}), not {:?}",
                obs.shape()[0],
                self.noise_len(),
                noise.shape()
            )));
        }
        self.batch(py, obs, omega, Some(noise), out)
    }

    /// The parameters as NumPy arrays, for inspection or a reimplementation:
    /// `obs_mean`, `obs_var`, `obs_clip`, `obs_epsilon`, `activation`,
    /// `layers` (a list of `(weight (in, out), bias (out,))`; the first
    /// layer's input is `[normalised obs, ω]`), and for continuous models
    /// `action_low`, `action_high`, `log_std`, `squash`.
    fn parameters<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let p = self.inner.policy();
        let (l, params) = (p.layout(), p.params());
        let vec = |r: std::ops::Range<usize>| PyArray1::from_slice(py, &params[r]);
        let d = PyDict::new(py);
        d.set_item("obs_mean", vec(l.obs_mean()))?;
        d.set_item("obs_var", vec(l.obs_var()))?;
        d.set_item("obs_clip", l.obs_clip())?;
        d.set_item("obs_epsilon", l.obs_epsilon())?;
        let activation = match l.activation() {
            Activation::Tanh => "tanh",
            Activation::Relu => "relu",
        };
        d.set_item("activation", activation)?;
        let layers = PyList::empty(py);
        for k in 0..l.num_layers() {
            let (n_in, n_out) = l.layer_dims(k);
            let w = vec(l.weights(k)).reshape([n_in, n_out])?;
            layers.append((w, vec(l.bias(k))))?;
        }
        d.set_item("layers", layers)?;
        if let ActionSpace::Continuous { squash, .. } = l.action() {
            d.set_item("action_low", vec(l.action_low()))?;
            d.set_item("action_high", vec(l.action_high()))?;
            d.set_item("log_std", vec(l.log_std()))?;
            let squash = match squash {
                Squash::Clip => "clip",
                Squash::Tanh => "tanh",
                Squash::Identity => "identity",
            };
            d.set_item("squash", squash)?;
        }
        Ok(d)
    }
}

impl Policy {
    fn batch(
        &self,
        py: Python<'_>,
        obs: PyReadonlyArray2<'_, f32>,
        omega: PyReadonlyArray2<'_, f32>,
        noise: Option<PyReadonlyArray2<'_, f32>>,
        out: &Bound<'_, PyArray2<f32>>,
    ) -> PyResult<()> {
        let n = self.check_batch(&obs, &omega)?;
        let width = self.action_len();
        if out.shape() != [n, width] {
            return Err(PyValueError::new_err(format!(
                "out must have shape ({n}, {width}), not {:?}",
                out.shape()
            )));
        }
        let mut out = out.try_readwrite()?;
        let (obs, omega) = (obs.as_slice()?, omega.as_slice()?);
        let noise = match &noise {
            Some(z) => Some(z.as_slice()?),
            None => None,
        };
        let out = out.as_slice_mut()?;
        let policy = self.inner.policy();
        let (d, k, z) = (policy.obs_dim(), policy.pref_dim(), policy.noise_len());
        py.detach(|| {
            let mut scratch = Scratch::new();
            for (i, action) in out.chunks_exact_mut(width).enumerate() {
                let pref = Preference::for_dim(&omega[i * k..(i + 1) * k], k)
                    .map_err(|e| Self::row_error(i, e))?;
                let o = &obs[i * d..(i + 1) * d];
                match noise {
                    None => policy.act_with(&mut scratch, o, &pref, action),
                    Some(noise) => policy.sample_with(
                        &mut scratch,
                        o,
                        &pref,
                        &noise[i * z..(i + 1) * z],
                        action,
                    ),
                }
                .map_err(|e| Self::row_error(i, e))?;
            }
            Ok(())
        })
    }
}
