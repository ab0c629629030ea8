//! The `d3po-train` command line in-process: `python -m d3po ARGS` is the
//! binary, and `d3po.train`/`d3po.evaluate` build an argument list and call
//! [`run`]. Same code, same run directories, same progress on stderr.

use std::ffi::OsString;

use d3po_train::cli;
use pyo3::exceptions::{PyKeyboardInterrupt, PyValueError};
use pyo3::prelude::*;

use crate::D3poError;

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(main, m)?)?;
    m.add_function(wrap_pyfunction!(run, m)?)?;
    Ok(())
}

/// The CLI with `argv` (program name first), exactly as the binary:
/// messages on stderr, and the exit code returned (0, 1, 2 for bad
/// arguments, 130 after an interrupted `train`). The GIL is released.
#[pyfunction]
fn main(py: Python<'_>, argv: Vec<OsString>) -> u8 {
    py.detach(|| cli::main_code(argv))
}

/// One CLI command (`argv` without the program name) for the Python API:
/// returns on success; raises ValueError for arguments the CLI rejects,
/// D3poError with the CLI's message when the command fails, and
/// KeyboardInterrupt after Ctrl-C (the run committed its last update and
/// said how to resume). The GIL is released while it runs.
#[pyfunction]
fn run(py: Python<'_>, argv: Vec<OsString>) -> PyResult<()> {
    let args = std::iter::once(OsString::from("d3po")).chain(argv);
    match py.detach(|| cli::execute(args)) {
        Ok(()) => Ok(()),
        Err(cli::Failure::Usage(e)) => Err(PyValueError::new_err(e.render().to_string())),
        Err(cli::Failure::Command(e)) if cli::is_interrupted(&e) => {
            // The signal also reached Python's own handler (signal-hook
            // chains to it): let it raise its KeyboardInterrupt now.
            py.check_signals()?;
            Err(PyKeyboardInterrupt::new_err(
                "interrupted (the checkpoint is saved)",
            ))
        }
        Err(cli::Failure::Command(e)) => Err(D3poError::new_err(format!("{e:#}"))),
    }
}
