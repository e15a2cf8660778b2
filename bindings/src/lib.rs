//! `vbs_gym._core`: the PyO3 bindings of env-core.
//!
//! Thin by design: inputs are checked and converted first (shape, dtype, element type), the
//! core then runs without the GIL (`Python::detach`), and results come back as fresh NumPy
//! arrays. Every core error maps once to the exception tree of [`errors`]; a Rust panic is
//! caught and raised as `VBSGymError`, never as a `PanicException`.

mod baselines;
mod batch;
mod convert;
mod errors;
mod outputs;

use batch::{params_from, BatchEnv};
use env_core::observation;
use errors::{catch, VbsErr, VbsResult};
use numpy::ndarray::Array2;
use numpy::PyArray2;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// The whole default parameter tree of `base` ("auv", "buoy" or "buoy_sea") as JSON text.
#[pyfunction]
#[pyo3(signature = (base="auv"))]
fn default_params(base: &str) -> VbsResult<String> {
    Ok(batch::base_params(base)?.to_json())
}

/// Read a whole or partial parameter document (JSON text) over the defaults of `base`,
/// validate it and return the whole tree as JSON text.
#[pyfunction]
#[pyo3(signature = (params_json=None, base="auv"))]
fn resolve_params(params_json: Option<&str>, base: &str) -> VbsResult<String> {
    Ok(params_from(params_json, base)?.to_json())
}

/// Linearisation of the AUV about neutral hover at `target_depth`: `(A, B)` with A 6x6 and
/// B 6x2, state order [w, q, theta, z, m1, m2], inputs the two ballast rates (kg/s).
#[pyfunction]
#[pyo3(signature = (params_json=None, target_depth=60.0, base="auv"))]
#[allow(clippy::type_complexity)]
fn linearize<'py>(
    py: Python<'py>,
    params_json: Option<&str>,
    target_depth: f64,
    base: &str,
) -> VbsResult<(Bound<'py, PyArray2<f64>>, Bound<'py, PyArray2<f64>>)> {
    let params = params_from(params_json, base)?;
    let lin = catch(|| env_core::linearize(&params, target_depth))?;
    let a = Array2::from_shape_fn((6, 6), |(i, j)| lin.a[i][j]);
    let b = Array2::from_shape_fn((6, 2), |(i, j)| lin.b[i][j]);
    Ok((PyArray2::from_owned_array(py, a), PyArray2::from_owned_array(py, b)))
}

/// Environment-steps per second of the core's batched stepper with no Python in the loop: one
/// warm-up step, then `repeats` timed runs of `steps` steps of `num_envs` environments of
/// `base` (over `params_json`) on `threads` threads, the GIL released. Returns
/// `(rates, simd)`: one rate per run and the vector extension the kernel used.
#[pyfunction]
#[pyo3(signature = (num_envs, steps, threads=1, repeats=1, params_json=None, base="auv"))]
fn rust_throughput(
    py: Python<'_>,
    num_envs: usize,
    steps: usize,
    threads: usize,
    repeats: usize,
    params_json: Option<&str>,
    base: &str,
) -> VbsResult<(Vec<f64>, String)> {
    if num_envs == 0 || steps == 0 || repeats == 0 {
        return Err(VbsErr::Raise(
            errors::Kind::Option,
            format!("num_envs, steps and repeats must be at least 1, got {num_envs}, {steps}, {repeats}"),
        ));
    }
    let params = params_from(params_json, base)?;
    let rates = py.detach(|| catch(|| env_core::throughput::measure(params, num_envs, steps, threads, repeats)))?;
    Ok((rates, format!("{:?}", env_core::batch::simd())))
}

/// The divisor of each observation entry of `base` (over `params_json`), by entry name, in SI
/// units: the env divides each reading by it and clips to [-1, 1].
#[pyfunction]
#[pyo3(signature = (params_json=None, base="auv"))]
fn observation_scales<'py>(py: Python<'py>, params_json: Option<&str>, base: &str) -> VbsResult<Bound<'py, PyDict>> {
    let params = params_from(params_json, base)?;
    let scales = observation::Scales::new(&params);
    let d = PyDict::new(py);
    for &e in observation::layout(params.vehicle) {
        d.set_item(e.name(), scales.of(e))?;
    }
    Ok(d)
}

/// The objectives of `base` (over `params_json`), docs/model.md section 12: a dict with, per
/// objective in `OBJECTIVE_NAMES` order, its `scales`, its largest per-step cost on a surviving
/// step (`bounds`) and its cost on a terminating step (`termination_costs`), all in SI units,
/// and the `weights` and `preference` of the parameters.
#[pyfunction]
#[pyo3(signature = (params_json=None, base="auv"))]
fn objective_params<'py>(py: Python<'py>, params_json: Option<&str>, base: &str) -> VbsResult<Bound<'py, PyDict>> {
    let params = params_from(params_json, base)?;
    let d = PyDict::new(py);
    d.set_item("scales", params.objective_scales())?;
    d.set_item("bounds", params.objective_bounds())?;
    d.set_item("termination_costs", params.termination_costs())?;
    d.set_item("weights", params.reward.weights)?;
    d.set_item("arrival_band", params.reward.arrival_band)?;
    d.set_item("observed_weights", observation::observes_weights(&params))?;
    Ok(d)
}

/// The names of the observation's entries of `base` (over `params_json`), in row order (the
/// vehicle's layout, then the objective weights when preference-conditioned).
#[pyfunction]
#[pyo3(signature = (params_json=None, base="auv"))]
fn observation_names(params_json: Option<&str>, base: &str) -> VbsResult<Vec<&'static str>> {
    Ok(observation::names(&params_from(params_json, base)?))
}

fn obs_names(layout: &[observation::Entry]) -> Vec<&'static str> {
    layout.iter().map(|e| e.name()).collect()
}

#[pymodule]
fn _core(m: &Bound<'_, PyModule>) -> PyResult<()> {
    errors::register(m)?;
    m.add_class::<BatchEnv>()?;
    m.add_function(wrap_pyfunction!(default_params, m)?)?;
    m.add_function(wrap_pyfunction!(resolve_params, m)?)?;
    m.add_function(wrap_pyfunction!(linearize, m)?)?;
    m.add_function(wrap_pyfunction!(rust_throughput, m)?)?;
    m.add_function(wrap_pyfunction!(observation_scales, m)?)?;
    m.add_function(wrap_pyfunction!(objective_params, m)?)?;
    m.add_function(wrap_pyfunction!(observation_names, m)?)?;
    m.add("AUV_OBS_DIM", env_core::AUV_OBS_DIM)?;
    m.add("BUOY_OBS_DIM", env_core::BUOY_OBS_DIM)?;
    m.add("AUV_OBS_NAMES", PyTuple::new(m.py(), obs_names(&observation::AUV))?)?;
    m.add("BUOY_OBS_NAMES", PyTuple::new(m.py(), obs_names(&observation::BUOY))?)?;
    m.add("INFO_KEYS", PyTuple::new(m.py(), env_core::INFO_KEYS)?)?;
    m.add("PER_TANK_KEYS", PyTuple::new(m.py(), env_core::PER_TANK_KEYS)?)?;
    m.add(
        "PER_OBJECTIVE_KEYS",
        PyTuple::new(m.py(), env_core::PER_OBJECTIVE_KEYS)?,
    )?;
    m.add("OBJECTIVE_NAMES", PyTuple::new(m.py(), env_core::objectives::NAMES)?)?;
    m.add("OBJECTIVE_UNITS", PyTuple::new(m.py(), env_core::objectives::UNITS)?)?;
    m.add("__version__", env!("CARGO_PKG_VERSION"))?;
    baselines::register(m)?;
    Ok(())
}
