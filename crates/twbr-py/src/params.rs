//! Parameter sets: the model's defaults, a dict of any subset of the names (each value one
//! number or one per batch row), or an array `(*batch, NP)` in the model's order. Names,
//! finiteness and signs are checked as `twbr --set` checks them.

use crate::batch::{shape_text, Arg};
use numpy::{AllowTypeChange, PyArrayLikeDyn, PyUntypedArrayMethods};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyString};
use twbr_model::ModelInfo;

/// Checks one value of parameter `i`: finite, and positive where only positive values are
/// physical; the message is the CLI's.
pub fn check(info: &ModelInfo, i: usize, value: f64) -> PyResult<()> {
    let p = &info.parameters[i];
    if !value.is_finite() {
        return Err(PyValueError::new_err(format!(
            "params: parameter {} = {value} is not finite",
            p.name
        )));
    }
    if p.positive && value <= 0.0 {
        return Err(PyValueError::new_err(format!(
            "params: parameter {} must be positive ({}), got {value}",
            p.name, p.meaning
        )));
    }
    Ok(())
}

/// The index of parameter `name`, or the CLI's message listing the valid names.
pub fn index(info: &ModelInfo, name: &str) -> PyResult<usize> {
    info.param_index(name).ok_or_else(|| {
        PyValueError::new_err(format!(
            "params: unknown parameter '{name}' for model {}; valid names: {}",
            info.name,
            info.param_names()
        ))
    })
}

/// The parameter argument of a call: `None` (the defaults), a dict or an array.
pub fn resolve<'py>(
    info: &'static ModelInfo,
    obj: Option<&Bound<'py, PyAny>>,
) -> PyResult<Arg<'py>> {
    let np = info.parameters.len();
    let Some(obj) = obj.filter(|o| !o.is_none()) else {
        return Ok(Arg::owned("params", info.default_params(), Vec::new(), np));
    };
    if let Ok(dict) = obj.cast::<PyDict>() {
        return from_dict(info, dict);
    }
    let names: Vec<&str> = info.parameters.iter().map(|p| p.name).collect();
    let arg = Arg::new("params", obj, &names)?;
    for row in arg.data().chunks(np.max(1)) {
        for (i, v) in row.iter().enumerate() {
            check(info, i, *v)?;
        }
    }
    Ok(arg)
}

/// A dict `{name: value}`: each value a number or an array of the batch shape.
fn from_dict<'py>(info: &'static ModelInfo, dict: &Bound<'py, PyDict>) -> PyResult<Arg<'py>> {
    let np = info.parameters.len();
    let mut given: Vec<(usize, Vec<usize>, Vec<f64>)> = Vec::new();
    for (key, value) in dict.iter() {
        let name = key
            .cast::<PyString>()
            .map_err(|_| PyValueError::new_err("params: parameter names must be strings"))?
            .to_cow()?
            .into_owned();
        let i = index(info, &name)?;
        let a: PyArrayLikeDyn<'py, f64, AllowTypeChange> = value.extract().map_err(|e| {
            PyValueError::new_err(format!("params: parameter {name} must be a number ({e})"))
        })?;
        let values: Vec<f64> = a.as_array().iter().copied().collect();
        for v in &values {
            check(info, i, *v)?;
        }
        given.push((i, a.shape().to_vec(), values));
    }
    let mut batch: Vec<usize> = Vec::new();
    for (i, shape, _) in &given {
        if shape.is_empty() {
            continue;
        }
        if batch.is_empty() {
            batch = shape.clone();
        } else if &batch != shape {
            return Err(PyValueError::new_err(format!(
                "params: parameter {} has shape {} but another has {}",
                info.parameters[*i].name,
                shape_text(shape),
                shape_text(&batch)
            )));
        }
    }
    let rows: usize = batch.iter().product();
    let mut data = Vec::with_capacity(rows * np);
    let defaults = info.default_params();
    for _ in 0..rows {
        data.extend_from_slice(&defaults);
    }
    for (i, shape, values) in &given {
        for r in 0..rows {
            data[r * np + i] = if shape.is_empty() {
                values[0]
            } else {
                values[r]
            };
        }
    }
    Ok(Arg::owned("params", data, batch, np))
}

/// One parameter set (no batch axes), for the functions that take one: simulate, trim,
/// the designs.
pub fn single(info: &'static ModelInfo, obj: Option<&Bound<'_, PyAny>>) -> PyResult<Vec<f64>> {
    let arg = resolve(info, obj)?;
    if !arg.batch.is_empty() {
        return Err(PyValueError::new_err(format!(
            "params: one parameter set is needed here, got batch shape {}",
            shape_text(&arg.batch)
        )));
    }
    Ok(arg.data().to_vec())
}
