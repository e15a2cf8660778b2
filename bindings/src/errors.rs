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

/// The Python base classes of an exception besides `VBSGymError` (the root has none: it is an
/// `Exception`).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Base {
    Exception,
    Value,
    Runtime,
    Type,
    /// `RuntimeError` and Gymnasium's `ResetNeeded`, so that one `except` catches a step before
    /// reset whichever layer (the env or a Gymnasium wrapper) saw it first.
    Reset,
}

/// The exception tree, written once: each line gives the [`Kind`] variant, the class name, its
/// base and its docstring. The enum, the type cells, the module's classes and its list
/// `EXCEPTIONS` (which `vbs_gym/__init__.py` exports) are all generated from it.
macro_rules! exceptions {
    ($($kind:ident => $name:literal, $base:ident, $doc:expr;)*) => {
        /// Which exception to raise.
        #[derive(Debug, Clone, Copy, PartialEq, Eq)]
        pub enum Kind {
            $($kind,)*
        }

        /// (kind, class name, base, docstring) of every exception, the root first.
        const TREE: &[(Kind, &str, Base, &str)] = &[$((Kind::$kind, $name, Base::$base, $doc),)*];

        fn cell(kind: Kind) -> &'static PyOnceLock<Py<PyType>> {
            #[allow(non_upper_case_globals)]
            mod cells {
                use super::*;
                $(pub static $kind: PyOnceLock<Py<PyType>> = PyOnceLock::new();)*
            }
            match kind {
                $(Kind::$kind => &cells::$kind,)*
            }
        }
    };
}

exceptions! {
    Root => "VBSGymError", Exception,
        "Base class of every error raised by vbs_gym.";
    Parameter => "ParameterError", Value,
        "A parameter is unknown, has the wrong type or breaks a rule (the message names the field).";
    Action => "ActionError", Value,
        "An action is NaN or infinite (actions must be finite; values outside [-1, 1] are clipped).";
    Shape => "ShapeError", Value,
        "An input array or list has the wrong shape or length.";
    Option => "OptionError", Value,
        "A call option is out of range (threads, reset mask, seeds, state, environment index...).";
    Snapshot => "SnapshotError", Value,
        "A saved (pickled) state cannot be restored.";
    Reset => "ResetNeeded", Reset,
        "An environment was stepped when it must be reset first (also Gymnasium's ResetNeeded).";
    NonFinite => "NonFinitePhysicsError", Runtime,
        "The physics of an environment went non-finite (NaN or infinite) in a step, raised after \
         the step with on_non_finite=\"raise\". The environment kept its last finite state and its \
         episode terminated; the parameters (often a physics_step too large for them) are the \
         usual cause.";
    Busy => "ConcurrentUseError", Runtime,
        "An environment was used from two threads at once (one thread was inside a step or reset). \
         Give each thread its own environment, or serialise the calls with a lock.";
    DType => "DTypeError", Type,
        "An input has the wrong dtype or element type (actions must be float32 or float64).";
    Argument => "UnknownArgumentError", Type,
        "An unknown keyword argument was passed to an environment.";
}

/// Create the classes (with `__module__ = "vbs_gym"`) and add them to the module, with their
/// names in `EXCEPTIONS`.
pub fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    let py = m.py();
    let builtins = py.import("builtins")?;
    let type_ = builtins.getattr("type")?;
    for &(kind, name, base, doc) in TREE {
        let mut bases: Vec<Bound<'_, PyAny>> = Vec::with_capacity(3);
        if kind != Kind::Root {
            bases.push(root(py)?.into_any());
        }
        match base {
            Base::Exception => bases.push(py.get_type::<PyException>().into_any()),
            Base::Value => bases.push(py.get_type::<PyValueError>().into_any()),
            Base::Runtime => bases.push(py.get_type::<PyRuntimeError>().into_any()),
            Base::Type => bases.push(py.get_type::<PyTypeError>().into_any()),
            Base::Reset => {
                // Gymnasium's ResetNeeded too, where Gymnasium is installed (it is a dependency).
                if let Ok(gym) = py.import("gymnasium.error").and_then(|e| e.getattr("ResetNeeded")) {
                    bases.push(gym);
                }
                bases.push(py.get_type::<PyRuntimeError>().into_any());
            }
        }
        let dict = PyDict::new(py);
        dict.set_item("__module__", "vbs_gym")?;
        dict.set_item("__doc__", doc)?;
        let cls = type_
            .call1((name, PyTuple::new(py, bases)?, dict))?
            .cast_into::<PyType>()?;
        m.add(name, &cls)?;
        let _ = cell(kind).set(py, cls.unbind());
    }
    let names: Vec<&str> = TREE.iter().map(|t| t.1).collect();
    m.add("EXCEPTIONS", PyTuple::new(py, names)?)?;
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
