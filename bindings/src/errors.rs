//! The exception tree, created once at import, and [`VbsErr`], the one conversion of every
//! error (core, baselines, panic) into it:
//!
//! ```text
//! VBSGymError(Exception)
//! ├── ParameterError(VBSGymError, ValueError)      invalid or unknown parameter, bad file
//! ├── ActionError(VBSGymError, ValueError)         NaN or infinite action
//! ├── ShapeError(VBSGymError, ValueError)          wrong shape or length of an input
//! ├── OptionError(VBSGymError, ValueError)         bad call option (threads, mask, seed, state...)
//! ├── SnapshotError(VBSGymError, ValueError)       a pickled state that cannot be restored
//! ├── ResetNeeded(VBSGymError, gymnasium.error.ResetNeeded, RuntimeError) stepping an environment that must be reset
//! ├── NonFinitePhysicsError(VBSGymError, RuntimeError) the physics went non-finite (on_non_finite="raise")
//! ├── ConcurrentUseError(VBSGymError, RuntimeError) one environment used from two threads at once
//! ├── DTypeError(VBSGymError, TypeError)           wrong dtype (int, bool, object, complex...)
//! └── UnknownArgumentError(VBSGymError, TypeError) unknown keyword argument
//! ```

use pyo3::exceptions::{PyException, PyRuntimeError, PyTypeError, PyValueError};
use pyo3::prelude::*;
use pyo3::sync::PyOnceLock;
use pyo3::types::{PyDict, PyTuple, PyType};

macro_rules! exceptions {
    ($($static:ident => $name:literal),* $(,)?) => {
        $(static $static: PyOnceLock<Py<PyType>> = PyOnceLock::new();)*
    };
}

exceptions!(
    ROOT => "VBSGymError",
    PARAMETER => "ParameterError",
    ACTION => "ActionError",
    SHAPE => "ShapeError",
    OPTION => "OptionError",
    SNAPSHOT => "SnapshotError",
    RESET => "ResetNeeded",
    NON_FINITE => "NonFinitePhysicsError",
    BUSY => "ConcurrentUseError",
    DTYPE => "DTypeError",
    ARGUMENT => "UnknownArgumentError",
);

/// Which exception to raise.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Kind {
    Root,
    Parameter,
    Action,
    Shape,
    Option,
    Snapshot,
    Reset,
    NonFinite,
    Busy,
    DType,
    Argument,
}

fn cell(kind: Kind) -> &'static PyOnceLock<Py<PyType>> {
    match kind {
        Kind::Root => &ROOT,
        Kind::Parameter => &PARAMETER,
        Kind::Action => &ACTION,
        Kind::Shape => &SHAPE,
        Kind::Option => &OPTION,
        Kind::Snapshot => &SNAPSHOT,
        Kind::Reset => &RESET,
        Kind::NonFinite => &NON_FINITE,
        Kind::Busy => &BUSY,
        Kind::DType => &DTYPE,
        Kind::Argument => &ARGUMENT,
    }
}

const DOCS: [(Kind, &str, &str); 11] = [
    (
        Kind::Root,
        "VBSGymError",
        "Base class of every error raised by vbs_gym.",
    ),
    (
        Kind::Parameter,
        "ParameterError",
        "A parameter is unknown, has the wrong type or breaks a rule (the message names the field).",
    ),
    (
        Kind::Action,
        "ActionError",
        "An action is NaN or infinite (actions must be finite; values outside [-1, 1] are clipped).",
    ),
    (
        Kind::Shape,
        "ShapeError",
        "An input array or list has the wrong shape or length.",
    ),
    (
        Kind::Option,
        "OptionError",
        "A call option is out of range (threads, reset mask, seeds, state, environment index...).",
    ),
    (
        Kind::Snapshot,
        "SnapshotError",
        "A saved (pickled) state cannot be restored.",
    ),
    (
        Kind::Reset,
        "ResetNeeded",
        "An environment was stepped when it must be reset first.",
    ),
    (
        Kind::NonFinite,
        "NonFinitePhysicsError",
        "The physics of an environment went non-finite (NaN or infinite) in a step, raised after \
         the step with on_non_finite=\"raise\". The environment kept its last finite state and its \
         episode terminated; the parameters (often a physics_step too large for them) are the \
         usual cause.",
    ),
    (
        Kind::Busy,
        "ConcurrentUseError",
        "An environment was used from two threads at once (one thread was inside a step or reset). \
         Give each thread its own environment, or serialise the calls with a lock.",
    ),
    (
        Kind::DType,
        "DTypeError",
        "An input has the wrong dtype or element type (actions must be float32 or float64).",
    ),
    (
        Kind::Argument,
        "UnknownArgumentError",
        "An unknown keyword argument was passed to an environment.",
    ),
];

/// Create the classes (with `__module__ = "vbs_gym"`) and add them to the module.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let builtins = py.import("builtins")?;
    let type_ = builtins.getattr("type")?;
    for (kind, name, doc) in DOCS {
        let bases = match kind {
            Kind::Root => PyTuple::new(py, [py.get_type::<PyException>()])?,
            // Gymnasium's own ResetNeeded too, so that one `except` catches a step before
            // reset whichever layer (the env or a Gymnasium wrapper) saw it first.
            Kind::Reset => match py.import("gymnasium.error").and_then(|m| m.getattr("ResetNeeded")) {
                Ok(gym) => PyTuple::new(py, [root(py)?.into_any(), gym, py.get_type::<PyRuntimeError>().into_any()])?,
                Err(_) => PyTuple::new(py, [root(py)?, py.get_type::<PyRuntimeError>()])?,
            },
            Kind::NonFinite | Kind::Busy => PyTuple::new(py, [root(py)?, py.get_type::<PyRuntimeError>()])?,
            Kind::DType | Kind::Argument => PyTuple::new(py, [root(py)?, py.get_type::<PyTypeError>()])?,
            _ => PyTuple::new(py, [root(py)?, py.get_type::<PyValueError>()])?,
        };
        let dict = PyDict::new(py);
        dict.set_item("__module__", "vbs_gym")?;
        dict.set_item("__doc__", doc)?;
        let cls = type_.call1((name, bases, dict))?.cast_into::<PyType>()?;
        m.add(name, &cls)?;
        let _ = cell(kind).set(py, cls.unbind());
    }
    Ok(())
}

fn root(py: Python<'_>) -> PyResult<Bound<'_, PyType>> {
    get(py, Kind::Root)
}

fn get(py: Python<'_>, kind: Kind) -> PyResult<Bound<'_, PyType>> {
    cell(kind)
        .get(py)
        .map(|t| t.bind(py).clone())
        .ok_or_else(|| PyRuntimeError::new_err("vbs_gym._core exceptions are not initialised"))
}

/// An exception of `kind` with `message`, raised when it reaches Python.
pub fn err(kind: Kind, message: impl Into<String>) -> VbsErr {
    VbsErr::Raise(kind, message.into())
}

/// The Python exception of `kind` with `message`.
fn new_err(kind: Kind, message: String) -> PyErr {
    Python::attach(|py| match get(py, kind) {
        Ok(t) => PyErr::from_type(t, message),
        Err(e) => e,
    })
}

/// Every error on its way to Python: the core's, the baselines', a caught panic, or one the
/// bindings raise themselves. `?` converts each into it (the `From` impls), and PyO3 raises it
/// through the one mapping `From<VbsErr> for PyErr`, so a `#[pymethods]` function returning
/// [`VbsResult`] needs no `map_err` (polars' `PyPolarsErr` is the model).
#[derive(Debug)]
pub enum VbsErr {
    Core(env_core::Error),
    Baselines(vbs_baselines::Error),
    /// A Rust panic, caught by [`catch`]: raised as `VBSGymError`, never as a `PanicException`.
    Panic(String),
    /// An exception of the tree with its message.
    Raise(Kind, String),
    Py(PyErr),
}

pub type VbsResult<T> = Result<T, VbsErr>;

impl From<env_core::Error> for VbsErr {
    fn from(e: env_core::Error) -> Self {
        VbsErr::Core(e)
    }
}

impl From<vbs_baselines::Error> for VbsErr {
    fn from(e: vbs_baselines::Error) -> Self {
        match e {
            vbs_baselines::Error::Core(c) => VbsErr::Core(c),
            e => VbsErr::Baselines(e),
        }
    }
}

impl From<PyErr> for VbsErr {
    fn from(e: PyErr) -> Self {
        VbsErr::Py(e)
    }
}

impl From<pyo3::CastError<'_, '_>> for VbsErr {
    fn from(e: pyo3::CastError<'_, '_>) -> Self {
        VbsErr::Py(e.into())
    }
}

impl From<VbsErr> for PyErr {
    fn from(e: VbsErr) -> PyErr {
        use env_core::Error as E;
        use vbs_baselines::Error as B;
        match e {
            VbsErr::Core(e) => {
                let kind = match &e {
                    E::InvalidParameter { .. } | E::ParameterFormat { .. } => Kind::Parameter,
                    E::Shape { .. } => Kind::Shape,
                    E::NonFiniteAction { .. } => Kind::Action,
                    E::InvalidOption { .. } => Kind::Option,
                    E::Snapshot(_) => Kind::Snapshot,
                };
                new_err(kind, e.to_string())
            }
            VbsErr::Baselines(e) => {
                let kind = match &e {
                    B::Shape { .. } => Kind::Shape,
                    B::InvalidOption { .. } => Kind::Option,
                    B::Core(_) | B::Solver(_) => Kind::Root,
                };
                new_err(kind, e.to_string())
            }
            VbsErr::Panic(message) => new_err(Kind::Root, message),
            VbsErr::Raise(kind, message) => new_err(kind, message),
            VbsErr::Py(e) => e,
        }
    }
}

/// Where an error type comes from, for the message of a panic caught while producing it.
pub trait Origin {
    const ORIGIN: &'static str;
}

impl Origin for env_core::Error {
    const ORIGIN: &'static str = "env-core";
}

impl Origin for vbs_baselines::Error {
    const ORIGIN: &'static str = "the baselines";
}

/// Run `f`, turning a Rust panic into [`VbsErr::Panic`] so that no panic reaches Python.
pub fn catch<T, E: Origin + Into<VbsErr>>(f: impl FnOnce() -> Result<T, E>) -> VbsResult<T> {
    match std::panic::catch_unwind(std::panic::AssertUnwindSafe(f)) {
        Ok(r) => r.map_err(Into::into),
        Err(p) => {
            let what = p
                .downcast_ref::<&str>()
                .map(|s| s.to_string())
                .or_else(|| p.downcast_ref::<String>().cloned())
                .unwrap_or_else(|| "unknown panic".into());
            Err(VbsErr::Panic(format!(
                "internal error in {} ({what}); this is a bug, please report it",
                E::ORIGIN
            )))
        }
    }
}
