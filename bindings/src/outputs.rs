//! The NumPy arrays a fused step (`BatchEnv.step_autoreset`) writes into, with no Rust-side
//! buffer between: fresh ones, or the caller's own, reused step after step (the vector env's
//! `copy=False`: no allocation at all).

use crate::errors::{err, Kind, VbsResult};
use env_core::batch::{StepBuffers, Width, INFO_KEYS, INFO_WIDTHS};
use numpy::{
    PyArray1, PyArray2, PyArrayDyn, PyArrayMethods, PyReadwriteArray1, PyReadwriteArray2, PyReadwriteArrayDyn,
    PyUntypedArrayMethods,
};
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyTuple};

/// One step's output arrays, in the order of the tuple the step returns.
pub struct Outputs<'py> {
    obs: Bound<'py, PyArray2<f32>>,
    reward: Bound<'py, PyArray1<f64>>,
    terminated: Bound<'py, PyArray1<bool>>,
    truncated: Bound<'py, PyArray1<bool>>,
    /// In [`INFO_KEYS`] order; (n,) or (n, tanks) as [`INFO_WIDTHS`] says.
    info: Vec<Bound<'py, PyArrayDyn<f64>>>,
}

/// Exclusive borrows of every output array (numpy's borrow checker refuses arrays that are
/// read-only or overlap one another), held while the step writes through them.
pub struct Borrowed<'py> {
    obs: PyReadwriteArray2<'py, f32>,
    reward: PyReadwriteArray1<'py, f64>,
    terminated: PyReadwriteArray1<'py, bool>,
    truncated: PyReadwriteArray1<'py, bool>,
    info: Vec<PyReadwriteArrayDyn<'py, f64>>,
}

fn info_shape(width: Width, n: usize, tanks: usize) -> Vec<usize> {
    match width {
        Width::Tank => vec![n, tanks],
        Width::Objective => vec![n, env_core::objectives::COUNT],
        _ => vec![n],
    }
}

impl<'py> Outputs<'py> {
    /// Fresh arrays, zero-filled (calloc: often pages the kernel zeroes anyway). Rust must not
    /// hold references to uninitialised memory, so they are not left uninitialised.
    pub fn fresh(py: Python<'py>, n: usize, obs_dim: usize, tanks: usize) -> Self {
        Outputs {
            obs: PyArray2::zeros(py, [n, obs_dim], false),
            reward: PyArray1::zeros(py, n, false),
            terminated: PyArray1::zeros(py, n, false),
            truncated: PyArray1::zeros(py, n, false),
            info: INFO_WIDTHS
                .iter()
                .map(|&w| PyArrayDyn::zeros(py, info_shape(w, n, tanks), false))
                .collect(),
        }
    }

    /// The caller's arrays, `(obs, reward, terminated, truncated, info)` as a step returned
    /// them: each of its dtype and shape, C-contiguous and writeable, none overlapping another.
    pub fn given(out: &Bound<'py, PyAny>, n: usize, obs_dim: usize, tanks: usize) -> VbsResult<Self> {
        let what = "out must be the (obs, reward, terminated, truncated, info) of an earlier step of this batch";
        let items = out
            .cast::<PyTuple>()
            .map_err(|_| err(Kind::DType, format!("{what}, got {}", type_name(out))))?;
        if items.len() != 5 {
            return Err(err(Kind::Shape, format!("{what}: a tuple of 5, got {}", items.len())));
        }
        let info = items.get_item(4)?;
        let info = info
            .cast::<PyDict>()
            .map_err(|_| err(Kind::DType, format!("{what}: its info must be a dict")))?;
        let mut columns = Vec::with_capacity(INFO_KEYS.len());
        for (key, width) in INFO_KEYS.iter().zip(INFO_WIDTHS) {
            let v = info
                .get_item(key)?
                .ok_or_else(|| err(Kind::Shape, format!("{what}: its info has no {key:?}")))?;
            columns.push(array(&v, key, &info_shape(width, n, tanks))?);
        }
        Ok(Outputs {
            obs: array(&items.get_item(0)?, "obs", &[n, obs_dim])?,
            reward: array(&items.get_item(1)?, "reward", &[n])?,
            terminated: array(&items.get_item(2)?, "terminated", &[n])?,
            truncated: array(&items.get_item(3)?, "truncated", &[n])?,
            info: columns,
        })
    }

    /// Borrow every array for writing.
    pub fn borrow(&self) -> VbsResult<Borrowed<'py>> {
        let refused = |e: numpy::BorrowError| {
            err(
                Kind::Option,
                format!(
                    "the output arrays must be writeable and must not overlap one another, nor be in use \
                     elsewhere ({e})"
                ),
            )
        };
        Ok(Borrowed {
            obs: self.obs.try_readwrite().map_err(refused)?,
            reward: self.reward.try_readwrite().map_err(refused)?,
            terminated: self.terminated.try_readwrite().map_err(refused)?,
            truncated: self.truncated.try_readwrite().map_err(refused)?,
            info: self
                .info
                .iter()
                .map(|a| a.try_readwrite().map_err(refused))
                .collect::<VbsResult<_>>()?,
        })
    }

    /// `(obs, reward, terminated, truncated, info, *extra)`, the info as a dict by key.
    pub fn into_tuple(self, py: Python<'py>, extra: Vec<Bound<'py, PyAny>>) -> VbsResult<Bound<'py, PyTuple>> {
        let info = PyDict::new(py);
        for (key, column) in INFO_KEYS.iter().zip(self.info) {
            info.set_item(key, column)?;
        }
        let mut items: Vec<Bound<'py, PyAny>> = vec![
            self.obs.into_any(),
            self.reward.into_any(),
            self.terminated.into_any(),
            self.truncated.into_any(),
            info.into_any(),
        ];
        items.extend(extra);
        Ok(PyTuple::new(py, items)?)
    }
}

impl Borrowed<'_> {
    /// The core's view of the borrowed arrays.
    pub fn buffers(&mut self) -> StepBuffers<'_> {
        let contiguous = "contiguous by construction or by check";
        let mut info = self.info.iter_mut().map(|a| a.as_slice_mut().expect(contiguous));
        let info: [&mut [f64]; INFO_KEYS.len()] = std::array::from_fn(|_| info.next().expect("one per key"));
        StepBuffers::from_parts(
            self.obs.as_slice_mut().expect(contiguous),
            self.reward.as_slice_mut().expect(contiguous),
            self.terminated.as_slice_mut().expect(contiguous),
            self.truncated.as_slice_mut().expect(contiguous),
            info,
        )
    }

    /// The observations written.
    pub fn obs(&self) -> &[f32] {
        self.obs.as_slice().expect("contiguous")
    }
}

fn type_name(obj: &Bound<'_, PyAny>) -> String {
    obj.get_type()
        .name()
        .map(|n| n.to_string())
        .unwrap_or_else(|_| "?".into())
}

/// `obj` as a C-contiguous array of element type T and exactly `shape`.
fn array<'py, T: numpy::Element, D: numpy::ndarray::Dimension>(
    obj: &Bound<'py, PyAny>,
    name: &str,
    shape: &[usize],
) -> VbsResult<Bound<'py, numpy::PyArray<T, D>>> {
    let expected = || {
        format!(
            "({})",
            shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")
        )
    };
    let arr = obj.cast::<numpy::PyArray<T, D>>().map_err(|_| {
        err(
            Kind::DType,
            format!(
                "out's {name} must be a NumPy array of dtype {} and shape {}, got {}",
                std::any::type_name::<T>(),
                expected(),
                type_name(obj)
            ),
        )
    })?;
    if arr.shape() != shape || !arr.is_c_contiguous() {
        return Err(err(
            Kind::Shape,
            format!(
                "out's {name} must be C-contiguous of shape {}, got shape {:?}",
                expected(),
                arr.shape()
            ),
        ));
    }
    Ok(arr.clone())
}
