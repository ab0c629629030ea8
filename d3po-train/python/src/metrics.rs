//! The metrics of `d3po-train metrics`, on NumPy arrays (`d3po.metrics`
//! documents them for Python users). Fronts arrive as C-contiguous
//! `float64 (n, d)` arrays; the Python wrapper made them so.

use d3po_train::eval::hypervolume::{self, ExactAlgorithm, HvMethod, HvOptions, HvStrategy};
use d3po_train::eval::{MetricError, pareto, sparsity, utility, weights};
use numpy::{PyArray1, PyArray2, PyReadonlyArray1, PyReadonlyArray2};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(hypervolume_details, m)?)?;
    m.add_function(wrap_pyfunction!(expected_utility, m)?)?;
    m.add_function(wrap_pyfunction!(maximum_utility_loss, m)?)?;
    m.add_function(wrap_pyfunction!(sparsity_of, m)?)?;
    m.add_function(wrap_pyfunction!(igd, m)?)?;
    m.add_function(wrap_pyfunction!(pareto_indices, m)?)?;
    m.add_function(wrap_pyfunction!(weight_set, m)?)?;
    Ok(())
}

fn value_error(e: MetricError) -> PyErr {
    PyValueError::new_err(e.to_string())
}

/// Rows of a `(n, d)` array (the library takes slices of points).
fn rows(a: &PyReadonlyArray2<'_, f64>) -> Vec<Vec<f64>> {
    a.as_array().outer_iter().map(|r| r.to_vec()).collect()
}

fn matrix<'py>(
    py: Python<'py>,
    rows: &[Vec<f64>],
    dim: usize,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    if rows.is_empty() {
        // `from_vec2` cannot know the width of no rows.
        return Ok(PyArray2::zeros(py, [0, dim], false));
    }
    PyArray2::from_vec2(py, rows).map_err(|e| PyValueError::new_err(e.to_string()))
}

/// Hypervolume of `points` (maximisation) w.r.t. `reference`, as a dict:
/// `value`, `exact`, `method`, `points_used`, and for Monte-Carlo `samples`,
/// `seed`, `ci95`, `reason`. `method` is "auto", "exact" or "mc".
#[pyfunction]
#[pyo3(signature = (points, reference, method, samples, seed, work_budget, threads))]
#[allow(clippy::too_many_arguments)]
fn hypervolume_details<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
    reference: PyReadonlyArray1<'py, f64>,
    method: &str,
    samples: u64,
    seed: u64,
    work_budget: u64,
    threads: usize,
) -> PyResult<Bound<'py, PyDict>> {
    let strategy = match method {
        "auto" => HvStrategy::Auto { work_budget },
        "exact" => HvStrategy::Exact,
        "mc" => HvStrategy::MonteCarlo,
        other => {
            return Err(PyValueError::new_err(format!(
                "method must be \"auto\", \"exact\" or \"mc\", not {other:?}"
            )));
        }
    };
    let options = HvOptions {
        strategy,
        samples,
        seed,
        threads: threads.max(1),
        non_dominated: false,
    };
    // Borrowed rows of the array, no copy: the library reads each point once
    // while shifting it (a `Vec` per row cost more than the 2-d sweep itself
    // at a few hundred points).
    let (n, d) = points.as_array().dim();
    let flat = points
        .as_slice()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let rows: Vec<&[f64]> = (0..n).map(|i| &flat[i * d..(i + 1) * d]).collect();
    let reference = reference
        .as_slice()
        .map_err(|e| PyValueError::new_err(e.to_string()))?;
    let result = py
        .detach(|| hypervolume::hypervolume_with(&rows, reference, &options))
        .map_err(value_error)?;
    let out = PyDict::new(py);
    out.set_item("value", result.value)?;
    out.set_item("exact", result.is_exact())?;
    out.set_item("points_used", result.points_used)?;
    match result.method {
        HvMethod::Exact { algorithm } => {
            // The names of the CLI's JSON (`ExactAlgorithm`'s serde form).
            let name = match algorithm {
                ExactAlgorithm::Trivial => "trivial",
                ExactAlgorithm::Sweep2d => "sweep2d",
                ExactAlgorithm::Sweep3d => "sweep3d",
                ExactAlgorithm::Sweep4d => "sweep4d",
                ExactAlgorithm::Wfg => "wfg",
            };
            out.set_item("method", name)?;
        }
        HvMethod::MonteCarlo {
            samples,
            seed,
            ci95,
            reason,
        } => {
            out.set_item("method", "monte-carlo")?;
            out.set_item("samples", samples)?;
            out.set_item("seed", seed)?;
            out.set_item("ci95", (ci95[0], ci95[1]))?;
            out.set_item("reason", reason)?;
        }
    }
    Ok(out)
}

/// `(1/|W|) Σ_w max_v w·v` (morl-baselines `expected_utility`).
#[pyfunction]
fn expected_utility(
    front: PyReadonlyArray2<'_, f64>,
    weights: PyReadonlyArray2<'_, f64>,
) -> PyResult<f64> {
    utility::expected_utility(&rows(&front), &rows(&weights)).map_err(value_error)
}

/// `max_w (max_{r∈R} w·r − max_{v} w·v)` (morl-baselines `maximum_utility_loss`).
#[pyfunction]
fn maximum_utility_loss(
    front: PyReadonlyArray2<'_, f64>,
    reference_front: PyReadonlyArray2<'_, f64>,
    weights: PyReadonlyArray2<'_, f64>,
) -> PyResult<f64> {
    utility::maximum_utility_loss(&rows(&front), &rows(&reference_front), &rows(&weights))
        .map_err(value_error)
}

/// Sparsity, `form` "morl" (morl-baselines) or "paper" (App. B).
#[pyfunction]
fn sparsity_of(front: PyReadonlyArray2<'_, f64>, form: &str) -> PyResult<f64> {
    let front = rows(&front);
    match form {
        "morl" => sparsity::sparsity_morl(&front),
        "paper" => sparsity::sparsity_paper(&front),
        other => {
            return Err(PyValueError::new_err(format!(
                "form must be \"morl\" or \"paper\", not {other:?}"
            )));
        }
    }
    .map_err(value_error)
}

/// Inverted generational distance (pymoo `IGD(known_front)(estimate)`).
#[pyfunction]
fn igd(
    known_front: PyReadonlyArray2<'_, f64>,
    estimate: PyReadonlyArray2<'_, f64>,
) -> PyResult<f64> {
    utility::igd(&rows(&known_front), &rows(&estimate)).map_err(value_error)
}

/// Indices (ascending) of the non-dominated rows, duplicates kept once.
#[pyfunction]
fn pareto_indices<'py>(
    py: Python<'py>,
    points: PyReadonlyArray2<'py, f64>,
) -> PyResult<Bound<'py, PyArray1<u64>>> {
    let points = rows(&points);
    let mut keep = py
        .detach(|| pareto::non_dominated_indices(&points))
        .map_err(value_error)?;
    keep.sort_unstable();
    let keep: Vec<u64> = keep.into_iter().map(|i| i as u64).collect();
    Ok(PyArray1::from_vec(py, keep))
}

/// A weight set on the simplex: `kind` "energy" (morl-baselines
/// `equally_spaced_weights`), "dirichlet" (`random_weights`) or
/// "das-dennis" (`count` is then the number of partitions).
#[pyfunction]
fn weight_set<'py>(
    py: Python<'py>,
    kind: &str,
    dim: usize,
    count: usize,
    seed: u64,
) -> PyResult<Bound<'py, PyArray2<f64>>> {
    let set = match kind {
        "energy" => weights::PreferenceSet::Energy { count, seed },
        "dirichlet" => weights::PreferenceSet::Dirichlet { count, seed },
        "das-dennis" => weights::PreferenceSet::DasDennis { partitions: count },
        other => {
            return Err(PyValueError::new_err(format!(
                "unknown weight set {other:?} (energy, dirichlet, das-dennis)"
            )));
        }
    };
    let w = py.detach(|| set.generate(dim)).map_err(value_error)?;
    matrix(py, &w, dim)
}
