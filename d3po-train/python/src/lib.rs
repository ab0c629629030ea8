//! `d3po._native`: the Rust side of the Python package `d3po`.
//!
//! Thin by design: every computation is d3po-train's or d3po-infer's own
//! code, so the package gives exactly the CLI's and the C ABI's numbers.
//! The Python modules (`d3po/*.py`) turn array-likes into contiguous NumPy
//! arrays of the right dtype and check shapes; this side checks values
//! (the libraries' own checks) and releases the GIL around anything that
//! can take long.
//!
//! * [`metrics`] — hypervolume, EU, sparsity, IGD, Pareto filter, weights.
//! * [`policy`] — `Policy`, a d3po-infer model owned by Python.
//! * [`command`] — the `d3po-train` command line run in-process
//!   (`python -m d3po`, `d3po.train`, `d3po.evaluate`).

mod command;
mod metrics;
mod policy;

use pyo3::prelude::*;

pyo3::create_exception!(
    _native,
    D3poError,
    pyo3::exceptions::PyRuntimeError,
    "A d3po command failed (training, evaluation, a model file); the message is the CLI's."
);

#[pymodule]
fn _native(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("D3poError", m.py().get_type::<D3poError>())?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    m.add("MAX_MODEL_BYTES", d3po_infer::limits::MAX_FILE_LEN)?;
    metrics::register(m)?;
    policy::register(m)?;
    command::register(m)?;
    Ok(())
}
