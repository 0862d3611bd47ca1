//! Conversions at the border: numpy arrays in and out, Python objects to and from JSON
//! values (with the field path of any number that JSON cannot hold).

use numpy::ndarray::{Array1, Array2, Array3};
use numpy::{
    AllowTypeChange, IntoPyArray, PyArray1, PyArray2, PyArray3, PyArrayLike1, PyArrayLike2,
};
use pyo3::prelude::*;
use pyo3::types::{PyBool, PyDict, PyFloat, PyInt, PyList, PyString, PyTuple};
use serde_json::{Map, Number, Value};

use crate::errors::argument_error;
use bumpsurf::Error;

/// A 2-D float array argument (any array-like, converted to float64).
pub type Matrix<'py> = PyArrayLike2<'py, f64, AllowTypeChange>;
/// A 1-D float array argument.
pub type Vector<'py> = PyArrayLike1<'py, f64, AllowTypeChange>;

/// A 2-D float array argument from any Python object, or an [`Error::Argument`] naming
/// the argument and saying what it got (a 1-D array, say) instead of numpy's bare
/// "dimensionality mismatch".
pub fn matrix<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Matrix<'py>> {
    obj.extract::<Matrix<'py>>().map_err(|_| {
        argument_error(
            name,
            format!("expected a 2-D array of numbers, got {}", describe(obj)),
        )
    })
}

/// A 1-D float array argument from any Python object (see [`matrix`]).
pub fn vector<'py>(name: &str, obj: &Bound<'py, PyAny>) -> PyResult<Vector<'py>> {
    obj.extract::<Vector<'py>>().map_err(|_| {
        argument_error(
            name,
            format!("expected a 1-D array of numbers, got {}", describe(obj)),
        )
    })
}

/// What an argument is, for an error: its shape where it has one, else its type.
fn describe(obj: &Bound<'_, PyAny>) -> String {
    let shape = obj
        .py()
        .import("numpy")
        .and_then(|np| np.call_method1("shape", (obj,)))
        .and_then(|shape| shape.extract::<Vec<usize>>());
    match shape {
        Ok(shape) => format!(
            "an array of shape ({})",
            shape
                .iter()
                .map(usize::to_string)
                .collect::<Vec<_>>()
                .join(", ")
                + if shape.len() == 1 { "," } else { "" }
        ),
        Err(_) => format!(
            "a {}",
            obj.get_type()
                .name()
                .map_or_else(|_| "value".to_string(), |n| n.to_string())
        ),
    }
}

/// The rows of an `(N, columns)` array, checked.
pub fn rows(name: &str, array: &Matrix<'_>, columns: usize) -> PyResult<Vec<Vec<f64>>> {
    let view = array.as_array();
    let (n, c) = view.dim();
    if c != columns {
        return Err(argument_error(
            name,
            format!("expected an array of shape (N, {columns}), got ({n}, {c})"),
        ));
    }
    let mut out = Vec::with_capacity(n);
    for (i, row) in view.outer_iter().enumerate() {
        let row: Vec<f64> = row.iter().copied().collect();
        if let Some(v) = row.iter().find(|v| !v.is_finite()) {
            return Err(argument_error(
                &format!("{name}[{i}]"),
                format!("must be finite, got {v}"),
            ));
        }
        out.push(row);
    }
    Ok(out)
}

/// The values of a 1-D array, checked finite.
pub fn values(name: &str, array: &Vector<'_>) -> PyResult<Vec<f64>> {
    let out: Vec<f64> = array.as_array().iter().copied().collect();
    if let Some((i, v)) = out.iter().enumerate().find(|(_, v)| !v.is_finite()) {
        return Err(argument_error(
            &format!("{name}[{i}]"),
            format!("must be finite, got {v}"),
        ));
    }
    Ok(out)
}

/// An `(N,)` array.
pub fn array1<'py>(py: Python<'py>, values: Vec<f64>) -> Bound<'py, PyArray1<f64>> {
    Array1::from_vec(values).into_pyarray(py)
}

/// An `(N, C)` array from rows of equal length `columns`.
pub fn array2<'py>(py: Python<'py>, flat: Vec<f64>, columns: usize) -> Bound<'py, PyArray2<f64>> {
    let n = flat.len() / columns;
    Array2::from_shape_vec((n, columns), flat)
        .expect("rows have the declared length")
        .into_pyarray(py)
}

/// An `(A, B, C)` array from row-major values.
pub fn array3<'py>(
    py: Python<'py>,
    flat: Vec<f64>,
    shape: (usize, usize, usize),
) -> Bound<'py, PyArray3<f64>> {
    Array3::from_shape_vec(shape, flat)
        .expect("values fill the declared shape")
        .into_pyarray(py)
}

/// How deep a Python object given as a scenario may nest: a scenario needs five levels,
/// and a dict or list that contains itself would otherwise recurse until the stack
/// overflows.
pub const MAX_NESTING: usize = 64;

/// A Python object (dict, list, str, int, float, bool, None, numpy scalars and arrays
/// through `tolist`) as a JSON value; `path` names where a bad value sits. Nesting deeper
/// than [`MAX_NESTING`] (a container that contains itself, say) is a scenario error.
pub fn to_json(obj: &Bound<'_, PyAny>, path: &str) -> PyResult<Value> {
    to_json_at(obj, path, 0)
}

fn to_json_at(obj: &Bound<'_, PyAny>, path: &str, depth: usize) -> PyResult<Value> {
    if depth > MAX_NESTING {
        return Err(scenario_error(
            path,
            format!(
                "nested deeper than {MAX_NESTING} levels (a dict or list that contains itself?)"
            ),
        ));
    }
    if obj.is_none() {
        return Ok(Value::Null);
    }
    if let Ok(b) = obj.cast::<PyBool>() {
        return Ok(Value::Bool(b.is_true()));
    }
    if let Ok(i) = obj.cast::<PyInt>() {
        if let Ok(v) = i.extract::<i64>() {
            return Ok(Value::from(v));
        }
        if let Ok(v) = i.extract::<u64>() {
            return Ok(Value::from(v));
        }
        // Beyond 64 bits JSON text reads a number as a float; so does this, so that the
        // same value means the same from a dict and from a file.
        if let Ok(v) = i.extract::<f64>() {
            return float(v, path);
        }
        return Err(scenario_error(
            path,
            format!("integer out of range, got {i}"),
        ));
    }
    if let Ok(f) = obj.cast::<PyFloat>() {
        return float(f.value(), path);
    }
    if let Ok(s) = obj.cast::<PyString>() {
        return Ok(Value::String(s.to_str()?.to_string()));
    }
    if let Ok(d) = obj.cast::<PyDict>() {
        let mut map = Map::new();
        for (k, v) in d.iter() {
            let key: String = k
                .extract()
                .map_err(|_| scenario_error(path, format!("keys must be strings, got {k}")))?;
            let child = if path.is_empty() {
                key.clone()
            } else {
                format!("{path}.{key}")
            };
            map.insert(key, to_json_at(&v, &child, depth + 1)?);
        }
        return Ok(Value::Object(map));
    }
    if obj.cast::<PyList>().is_ok() || obj.cast::<PyTuple>().is_ok() {
        let mut items = Vec::new();
        for (i, item) in obj.try_iter()?.enumerate() {
            items.push(to_json_at(&item?, &format!("{path}[{i}]"), depth + 1)?);
        }
        return Ok(Value::Array(items));
    }
    if obj.hasattr("tolist")? {
        // numpy arrays and scalars
        return to_json_at(&obj.call_method0("tolist")?, path, depth + 1);
    }
    let type_name = obj.get_type().name()?;
    Err(scenario_error(
        path,
        format!("unsupported value of type {type_name}"),
    ))
}

fn float(v: f64, path: &str) -> PyResult<Value> {
    Number::from_f64(v)
        .map(Value::Number)
        .ok_or_else(|| scenario_error(path, format!("must be a finite number, got {v}")))
}

fn scenario_error(path: &str, message: String) -> PyErr {
    let path = if path.is_empty() { "<root>" } else { path };
    crate::errors::py_error(Error::scenario(path, message))
}

/// A JSON value as plain Python objects.
pub fn from_json<'py>(py: Python<'py>, value: &Value) -> PyResult<Bound<'py, PyAny>> {
    Ok(match value {
        Value::Null => py.None().into_bound(py),
        Value::Bool(b) => PyBool::new(py, *b).to_owned().into_any(),
        Value::Number(n) => {
            if let Some(i) = n.as_i64() {
                i.into_pyobject(py)?.into_any()
            } else if let Some(u) = n.as_u64() {
                u.into_pyobject(py)?.into_any()
            } else {
                n.as_f64().unwrap_or(f64::NAN).into_pyobject(py)?.into_any()
            }
        }
        Value::String(s) => PyString::new(py, s).into_any(),
        Value::Array(items) => {
            let list = PyList::empty(py);
            for item in items {
                list.append(from_json(py, item)?)?;
            }
            list.into_any()
        }
        Value::Object(map) => {
            let dict = PyDict::new(py);
            for (k, v) in map {
                dict.set_item(k, from_json(py, v)?)?;
            }
            dict.into_any()
        }
    })
}
