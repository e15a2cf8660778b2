//! Input conversion and validation, done before anything reaches the core: shape, dtype and
//! element type. (Finiteness of actions is checked by the core before it changes anything.)

use crate::errors::{err, Kind, VbsResult};
use numpy::{PyArrayDescrMethods, PyArrayDyn, PyArrayMethods, PyUntypedArray, PyUntypedArrayMethods};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyFloat, PyInt, PyList, PyTuple};

fn shape_str(shape: &[usize]) -> String {
    match shape.len() {
        1 => format!("({},)", shape[0]),
        _ => format!(
            "({})",
            shape.iter().map(|d| d.to_string()).collect::<Vec<_>>().join(", ")
        ),
    }
}

fn expected_shapes(n: usize, tanks: usize) -> String {
    if n == 1 {
        format!("({tanks},) or (1, {tanks})")
    } else {
        format!("({n}, {tanks})")
    }
}

fn shape_ok(shape: &[usize], n: usize, tanks: usize) -> bool {
    shape == [n, tanks] || (n == 1 && shape == [tanks])
}

fn numpy_dtype_name(arr: &Bound<'_, PyUntypedArray>) -> String {
    arr.dtype().str().map(|s| s.to_string()).unwrap_or_else(|_| "?".into())
}

/// Pump commands as a flat `n * tanks` vector: a float32 or float64 NumPy array of shape
/// `(n, tanks)` (or `(tanks,)` when n = 1), or a (nested) list or tuple of real numbers.
pub fn actions(obj: &Bound<'_, PyAny>, n: usize, tanks: usize) -> VbsResult<Vec<f64>> {
    if let Ok(arr) = obj.cast::<PyUntypedArray>() {
        let dtype = arr.dtype();
        let kind = dtype.kind();
        let size = dtype.itemsize();
        if kind != b'f' || !(size == 4 || size == 8) || dtype.is_native_byteorder() == Some(false) {
            return Err(err(
                Kind::DType,
                format!(
                    "actions must be a float32 or float64 array, got dtype {}; convert with \
                     np.asarray(action, dtype=np.float32)",
                    numpy_dtype_name(arr)
                ),
            ));
        }
        if !shape_ok(arr.shape(), n, tanks) {
            return Err(err(
                Kind::Shape,
                format!(
                    "actions must have shape {} (one command per pump{}), got {}",
                    expected_shapes(n, tanks),
                    if n > 1 { " per environment" } else { "" },
                    shape_str(arr.shape())
                ),
            ));
        }
        return if size == 4 {
            let a = arr.cast::<PyArrayDyn<f32>>()?.readonly();
            Ok(a.as_array().iter().map(|&x| x as f64).collect())
        } else {
            let a = arr.cast::<PyArrayDyn<f64>>()?.readonly();
            Ok(a.as_array().iter().copied().collect())
        };
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let mut out = Vec::with_capacity(n * tanks);
        let mut shape = Vec::new();
        flatten(obj, 0, &mut shape, &mut out)?;
        if out.len() != shape.iter().product::<usize>() {
            return Err(err(
                Kind::Shape,
                "actions given as a ragged list (rows of different lengths)",
            ));
        }
        if !shape_ok(&shape, n, tanks) {
            return Err(err(
                Kind::Shape,
                format!(
                    "actions must have shape {}, got a list of shape {}",
                    expected_shapes(n, tanks),
                    shape_str(&shape)
                ),
            ));
        }
        return Ok(out);
    }
    if obj.cast::<PyFloat>().is_ok() || (obj.cast::<PyInt>().is_ok() && obj.cast::<PyBool>().is_err()) {
        return Err(err(
            Kind::Shape,
            format!(
                "actions must have shape {}, got a scalar; wrap it: [value]",
                expected_shapes(n, tanks)
            ),
        ));
    }
    Err(err(
        Kind::DType,
        format!(
            "actions must be a float32/float64 NumPy array or a list of floats, got {}",
            obj.get_type()
                .name()
                .map(|s| s.to_string())
                .unwrap_or_else(|_| "?".into())
        ),
    ))
}

/// Flatten a nested list/tuple of real numbers, recording a rectangular shape.
fn flatten(obj: &Bound<'_, PyAny>, depth: usize, shape: &mut Vec<usize>, out: &mut Vec<f64>) -> VbsResult<()> {
    if depth > 2 {
        return Err(err(Kind::Shape, "actions may have at most 2 dimensions"));
    }
    let items: Vec<Bound<'_, PyAny>> = if let Ok(l) = obj.cast::<PyList>() {
        l.iter().collect()
    } else if let Ok(t) = obj.cast::<PyTuple>() {
        t.iter().collect()
    } else {
        unreachable!("flatten is called on lists and tuples")
    };
    if shape.len() == depth {
        shape.push(items.len());
    } else if shape[depth] != items.len() {
        return Err(err(
            Kind::Shape,
            "actions given as a ragged list (rows of different lengths)",
        ));
    }
    for item in items {
        if item.cast::<PyList>().is_ok() || item.cast::<PyTuple>().is_ok() {
            flatten(&item, depth + 1, shape, out)?;
        } else {
            if shape.len() > depth + 1 {
                return Err(err(Kind::Shape, "actions given as a ragged list"));
            }
            out.push(real(&item)?);
        }
    }
    Ok(())
}

/// A real number from a list element: a float, an int or a NumPy float/int scalar; bools,
/// complex numbers, strings and other objects are refused.
fn real(item: &Bound<'_, PyAny>) -> VbsResult<f64> {
    let type_name = || {
        item.get_type()
            .name()
            .map(|s| s.to_string())
            .unwrap_or_else(|_| "?".into())
    };
    if item.cast::<PyBool>().is_ok() {
        return Err(err(Kind::DType, "actions must be numbers, got a bool"));
    }
    if item.cast::<PyFloat>().is_ok() || item.cast::<PyInt>().is_ok() {
        return Ok(item.extract::<f64>()?);
    }
    // NumPy scalars: accept real floats and ints.
    let name = type_name();
    let is_numpy = item
        .get_type()
        .module()
        .map(|m| m.to_string().starts_with("numpy"))
        .unwrap_or(false);
    if is_numpy && (name.starts_with("float") || name.starts_with("int") || name.starts_with("uint")) {
        return Ok(item.extract::<f64>()?);
    }
    Err(err(
        Kind::DType,
        format!("actions must be real numbers (float), got an element of type {name}"),
    ))
}

/// A reset mask: a NumPy bool array of shape (n,) or a list of bools; `None` is all true.
/// At least one must be true.
pub fn mask(obj: Option<&Bound<'_, PyAny>>, n: usize) -> VbsResult<Vec<bool>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(vec![true; n]);
    };
    let mask = flags(obj, n, "reset_mask")?;
    if !mask.iter().any(|&m| m) {
        return Err(err(
            Kind::Option,
            "reset_mask is all False: it must select at least one environment to reset",
        ));
    }
    Ok(mask)
}

/// The environments a step advances (any pattern, all False included).
pub fn active(obj: &Bound<'_, PyAny>, n: usize) -> VbsResult<Vec<bool>> {
    flags(obj, n, "active")
}

/// The environments a next-step autoreset starts anew (any pattern, all False included).
pub fn autoreset(obj: &Bound<'_, PyAny>, n: usize) -> VbsResult<Vec<bool>> {
    flags(obj, n, "reset")
}

fn flags(obj: &Bound<'_, PyAny>, n: usize, what: &str) -> VbsResult<Vec<bool>> {
    let mask: Vec<bool> = if let Ok(arr) = obj.cast::<PyUntypedArray>() {
        if arr.dtype().kind() != b'b' {
            return Err(err(
                Kind::DType,
                format!(
                    "{what} must be a bool array (dtype=np.bool_), got dtype {}",
                    numpy_dtype_name(arr)
                ),
            ));
        }
        if arr.shape() != [n] {
            return Err(err(
                Kind::Shape,
                format!(
                    "{what} must have shape ({n},), one flag per environment, got {}",
                    shape_str(arr.shape())
                ),
            ));
        }
        let a = arr.cast::<PyArrayDyn<bool>>()?.readonly();
        a.as_array().iter().copied().collect()
    } else if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let mut v = Vec::new();
        for item in obj.try_iter()? {
            let item = item?;
            if item.cast::<PyBool>().is_err() {
                return Err(err(Kind::DType, format!("{what} must hold bools")));
            }
            v.push(item.extract::<bool>()?);
        }
        if v.len() != n {
            return Err(err(
                Kind::Shape,
                format!("{what} must have length {n}, one flag per environment, got {}", v.len()),
            ));
        }
        v
    } else {
        return Err(err(
            Kind::DType,
            format!("{what} must be a NumPy bool array of shape ({n},)"),
        ));
    };
    Ok(mask)
}

/// One seed: a non-negative int below 2**64, or None.
pub fn seed(obj: &Bound<'_, PyAny>) -> VbsResult<Option<u64>> {
    if obj.is_none() {
        return Ok(None);
    }
    if obj.cast::<PyBool>().is_ok() || obj.cast::<PyInt>().is_err() {
        let is_numpy_int = obj
            .get_type()
            .name()
            .map(|s| s.to_string().starts_with("int") || s.to_string().starts_with("uint"))
            .unwrap_or(false);
        if !is_numpy_int || obj.cast::<PyBool>().is_ok() {
            return Err(err(
                Kind::DType,
                format!(
                    "a seed must be an int or None, got {}",
                    obj.get_type().name().map(|s| s.to_string()).unwrap_or_default()
                ),
            ));
        }
    }
    obj.extract::<u64>()
        .map(Some)
        .map_err(|_| err(Kind::Option, format!("a seed must be an int in [0, 2**64), got {obj}")))
}

/// Seeds per environment: None (continue every stream), or a list of n ints or Nones.
pub fn seeds(obj: Option<&Bound<'_, PyAny>>, n: usize) -> VbsResult<Vec<Option<u64>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(vec![None; n]);
    };
    let mut v = Vec::with_capacity(n);
    for item in obj.try_iter()? {
        v.push(seed(&item?)?);
    }
    if v.len() != n {
        return Err(err(
            Kind::Shape,
            format!(
                "seeds must be a list of {n} ints (or None), one per environment, got {}",
                v.len()
            ),
        ));
    }
    Ok(v)
}

/// Target depths per environment for a goal-conditioned reset: None (the episode's own), or a
/// sequence of n floats or Nones (NumPy arrays included). The range is checked by the core.
pub fn targets(obj: Option<&Bound<'_, PyAny>>, n: usize) -> VbsResult<Option<Vec<Option<f64>>>> {
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let mut v = Vec::with_capacity(n);
    for item in obj.try_iter()? {
        let item = item?;
        if item.is_none() {
            v.push(None);
        } else if item.cast::<PyBool>().is_ok() {
            return Err(err(
                Kind::DType,
                "a target depth must be a number (m) or None, got a bool",
            ));
        } else {
            let z: f64 = item.extract().map_err(|_| {
                err(
                    Kind::DType,
                    format!("a target depth must be a number (m) or None, got {item}"),
                )
            })?;
            v.push(Some(z));
        }
    }
    if v.len() != n {
        return Err(err(
            Kind::Shape,
            format!(
                "target_depths must hold {n} values (floats or None), one per environment, got {}",
                v.len()
            ),
        ));
    }
    Ok(Some(v))
}

/// Per-environment objective weights for a reset: None, or `n` items each None or a sequence of
/// [`env_core::objectives::COUNT`] numbers (the core checks their values).
pub fn weights(
    obj: Option<&Bound<'_, PyAny>>,
    n: usize,
) -> VbsResult<Option<Vec<Option<[f64; env_core::objectives::COUNT]>>>> {
    const COUNT: usize = env_core::objectives::COUNT;
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(None);
    };
    let what = format!("weights must hold {n} rows (each None or {COUNT} numbers), one per environment");
    let mut v = Vec::with_capacity(n);
    for item in obj.try_iter()? {
        let item = item?;
        if item.is_none() {
            v.push(None);
            continue;
        }
        let row: Vec<f64> = item
            .extract()
            .map_err(|_| err(Kind::DType, format!("{what}: got {item}, not a sequence of numbers")))?;
        let row: [f64; COUNT] = row
            .try_into()
            .map_err(|r: Vec<f64>| err(Kind::Shape, format!("{what}: a row holds {} numbers", r.len())))?;
        v.push(Some(row));
    }
    if v.len() != n {
        return Err(err(Kind::Shape, format!("{what}, got {}", v.len())));
    }
    Ok(Some(v))
}
