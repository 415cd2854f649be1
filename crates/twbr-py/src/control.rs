//! `twbr.trim`, `twbr.lqr` and `twbr.kalman`: twbr-control's designs, as the CLI runs them
//! (`twbr trim`, `twbr lqr [--dt]`, `twbr kalman`), with the fields of its JSON as Python
//! objects holding numpy arrays.

use crate::batch;
use crate::errors::ModelError;
use crate::model::{names, Model};
use crate::params;
use nalgebra::{Complex, DMatrix};
use numpy::{Complex64, IntoPyArray, PyArrayDyn};
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList};
use twbr_control::design::{state_names, DesignModel, OperatingPoint};
use twbr_control::kalman::{self, NoiseSpec};
use twbr_control::lqr::Weights;
use twbr_control::trim::{self, TrimOptions, TrimSpec};
use twbr_control::{dlqr, lqr, ControlError};
use twbr_model::DynModel;

/// A numpy array held by a result object.
type Array = Py<PyArrayDyn<f64>>;

/// A control-design error: the caller's (ValueError) or a numerical failure (ModelError),
/// as the CLI's exit codes 2 and 1.
pub fn control_error(e: ControlError) -> PyErr {
    if e.is_user_error() {
        PyValueError::new_err(e.to_string())
    } else {
        ModelError::new_err(e.to_string())
    }
}

fn vec1(py: Python<'_>, v: &[f64]) -> PyResult<Py<PyArrayDyn<f64>>> {
    Ok(batch::array(py, v.to_vec(), &[], &[v.len()])?.unbind())
}

fn mat(py: Python<'_>, m: &DMatrix<f64>) -> PyResult<Py<PyArrayDyn<f64>>> {
    let mut out = vec![0.0; m.nrows() * m.ncols()];
    crate::model::put(m, &mut out);
    Ok(batch::array(py, out, &[], &[m.nrows(), m.ncols()])?.unbind())
}

/// Eigenvalues sorted by decreasing real part, then imaginary part (the CLI's order).
fn eigenvalues(py: Python<'_>, e: &[Complex<f64>]) -> Py<PyArrayDyn<Complex64>> {
    let mut e = e.to_vec();
    e.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    let v: Vec<Complex64> = e.iter().map(|z| Complex64::new(z.re, z.im)).collect();
    let n = v.len();
    numpy::ndarray::ArrayD::from_shape_vec(numpy::IxDyn(&[n]), v)
        .map(|a| a.into_pyarray(py).unbind())
        .unwrap_or_else(|_| {
            numpy::ndarray::ArrayD::zeros(numpy::IxDyn(&[0]))
                .into_pyarray(py)
                .unbind()
        })
}

fn point_dict<'py>(py: Python<'py>, op: &OperatingPoint) -> PyResult<Py<PyDict>> {
    let d = PyDict::new(py);
    d.set_item("q", vec1(py, &op.q)?)?;
    d.set_item("qr_dot", vec1(py, &op.qr_dot)?)?;
    d.set_item("u", vec1(py, &op.u)?)?;
    Ok(d.unbind())
}

/// A trimmed operating point (`twbr trim`).
#[pyclass(module = "twbr", frozen)]
pub struct Trim {
    #[pyo3(get)]
    pub model: &'static str,
    #[pyo3(get)]
    pub q: Py<PyArrayDyn<f64>>,
    #[pyo3(get)]
    pub qr_dot: Py<PyArrayDyn<f64>>,
    #[pyo3(get)]
    pub u: Py<PyArrayDyn<f64>>,
    /// The state x = [q, q̇r].
    #[pyo3(get)]
    pub x: Py<PyArrayDyn<f64>>,
    /// max |q̈r_i| at the point.
    #[pyo3(get)]
    pub residual: f64,
    /// The names of q, qr_dot and u.
    #[pyo3(get)]
    pub names: Py<PyDict>,
    #[pyo3(get)]
    pub free: Vec<&'static str>,
    #[pyo3(get)]
    pub iterations: usize,
    point: OperatingPoint,
}

#[pymethods]
impl Trim {
    fn __repr__(&self) -> String {
        format!(
            "twbr.Trim(model={:?}, free={:?}, residual={:e})",
            self.model, self.free, self.residual
        )
    }
}

/// A `{name: value}` dict as pairs (names must be strings).
fn pairs(what: &str, d: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, f64)>> {
    let Some(d) = d else { return Ok(Vec::new()) };
    d.iter()
        .map(|(k, v)| {
            let name: String = k
                .extract()
                .map_err(|_| PyValueError::new_err(format!("{what}: names must be strings")))?;
            let value: f64 = v.extract().map_err(|_| {
                PyValueError::new_err(format!("{what} {name}: the value must be a number"))
            })?;
            if !value.is_finite() {
                return Err(PyValueError::new_err(format!(
                    "{what} {name}: {value} is not a finite number"
                )));
            }
            Ok((name, value))
        })
        .collect()
}

fn trim_solve(
    model: &'static dyn DynModel,
    p: &[f64],
    fix: &[(String, f64)],
    free: &[(String, Option<f64>)],
    tol: Option<f64>,
) -> PyResult<trim::Trim> {
    let mut spec = TrimSpec::defaults(model, p).map_err(control_error)?;
    let mut seen: Vec<&str> = Vec::new();
    for (name, _) in fix
        .iter()
        .map(|(n, v)| (n, Some(*v)))
        .chain(free.iter().map(|(n, g)| (n, *g)))
    {
        if seen.contains(&name.as_str()) {
            return Err(PyValueError::new_err(format!(
                "{name} is already fixed or freed by another entry"
            )));
        }
        seen.push(name);
    }
    for (name, v) in fix {
        spec.fix(model, name, *v)
            .map_err(|e| PyValueError::new_err(format!("fix: {e}")))?;
    }
    for (name, guess) in free {
        spec.release(model, name, *guess)
            .map_err(|e| PyValueError::new_err(format!("free: {e}")))?;
    }
    let mut opts = TrimOptions::default();
    if let Some(t) = tol {
        if !(t.is_finite() && t > 0.0) {
            return Err(PyValueError::new_err(format!(
                "tol must be positive, got {t}"
            )));
        }
        opts.tol = t;
    }
    trim::trim(model, p, &spec, opts).map_err(control_error)
}

fn model_of(model: &Bound<'_, PyAny>) -> PyResult<&'static dyn DynModel> {
    if let Ok(m) = model.cast::<Model>() {
        return Ok(m.get().model);
    }
    let name: String = model
        .extract()
        .map_err(|_| PyValueError::new_err("model: a twbr.Model or a model name"))?;
    crate::model::find(&name)
}

fn trim_object(py: Python<'_>, model: &'static dyn DynModel, t: trim::Trim) -> PyResult<Trim> {
    let info = model.info();
    let n = PyDict::new(py);
    n.set_item("q", names(info.coordinates))?;
    n.set_item("qr_dot", names(info.quasi_velocities))?;
    n.set_item("u", names(info.inputs))?;
    Ok(Trim {
        model: info.name,
        q: vec1(py, &t.point.q)?,
        qr_dot: vec1(py, &t.point.qr_dot)?,
        u: vec1(py, &t.point.u)?,
        x: vec1(py, &t.point.x())?,
        residual: t.residual,
        names: n.unbind(),
        free: t.free,
        iterations: t.iterations,
        point: t.point,
    })
}

/// `twbr trim`: an operating point with q̈r = 0 (see the stub).
#[pyfunction]
#[pyo3(name = "trim", signature = (model, *, params = None, fix = None, free = None, tol = None))]
pub fn trim_py(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    params: Option<&Bound<'_, PyAny>>,
    fix: Option<&Bound<'_, PyDict>>,
    free: Option<&Bound<'_, PyAny>>,
    tol: Option<f64>,
) -> PyResult<Trim> {
    let model = model_of(model)?;
    let p = params::single(model.info(), params)?;
    let fix = pairs("fix", fix)?;
    let free: Vec<(String, Option<f64>)> = match free.filter(|f| !f.is_none()) {
        None => Vec::new(),
        Some(f) => {
            if let Ok(d) = f.cast::<PyDict>() {
                d.iter()
                    .map(|(k, v)| {
                        let name: String = k.extract()?;
                        let guess: Option<f64> = v.extract()?;
                        Ok((name, guess))
                    })
                    .collect::<PyResult<_>>()?
            } else {
                let list: Vec<String> = f.extract().map_err(|_| {
                    PyValueError::new_err("free: a list of names or a dict name -> guess")
                })?;
                list.into_iter().map(|n| (n, None)).collect()
            }
        }
    };
    let t = py.detach(|| trim_solve(model, &p, &fix, &free, tol))?;
    trim_object(py, model, t)
}

/// The design point: a `Trim`, a dict with q, qr_dot (and u), or None for the point
/// `twbr trim` finds with its defaults (`--trimmed`).
fn point_of(
    py: Python<'_>,
    model: &'static dyn DynModel,
    p: &[f64],
    point: Option<&Bound<'_, PyAny>>,
) -> PyResult<OperatingPoint> {
    let info = model.info();
    let Some(point) = point.filter(|x| !x.is_none()) else {
        return Ok(py.detach(|| trim_solve(model, p, &[], &[], None))?.point);
    };
    if let Ok(t) = point.cast::<Trim>() {
        let t = t.get();
        if t.model != info.name {
            return Err(PyValueError::new_err(format!(
                "point: a trim of model {}, not {}",
                t.model, info.name
            )));
        }
        return Ok(t.point.clone());
    }
    let d = point
        .cast::<PyDict>()
        .map_err(|_| PyValueError::new_err("point: a twbr.Trim or a dict with q, qr_dot, u"))?;
    let get = |key: &'static str, names: Vec<&str>, required: bool| -> PyResult<Vec<f64>> {
        match d.get_item(key)? {
            Some(v) => {
                let a = batch::Arg::new(key, &v, &names)?;
                if !a.batch.is_empty() {
                    return Err(PyValueError::new_err(format!(
                        "point: {key} must be one row"
                    )));
                }
                let v = a.data().to_vec();
                batch::finite_input(key, &v).map_err(|f| f.into_err("point", ""))?;
                Ok(v)
            }
            None if required => Err(PyValueError::new_err(format!("point: {key} is required"))),
            None => Ok(vec![0.0; names.len()]),
        }
    };
    for key in d.keys() {
        let k: String = key.extract()?;
        if !matches!(k.as_str(), "q" | "qr_dot" | "u") {
            return Err(PyValueError::new_err(format!(
                "point: unknown field '{k}' (expected q, qr_dot, u)"
            )));
        }
    }
    Ok(OperatingPoint {
        q: get("q", names(info.coordinates), true)?,
        qr_dot: get("qr_dot", names(info.quasi_velocities), true)?,
        u: get("u", names(info.inputs), false)?,
    })
}

/// The coordinate indices of `keep` names (the CLI's `--keep`).
fn keep_indices(model: &dyn DynModel, keep: Option<Vec<String>>) -> PyResult<Vec<usize>> {
    let info = model.info();
    keep.unwrap_or_default()
        .iter()
        .map(|n| {
            info.coordinates
                .iter()
                .position(|s| s.name == n)
                .ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "keep {n}: not a coordinate of model {}; coordinates: {}",
                        info.name,
                        names(info.coordinates).join(", ")
                    ))
                })
        })
        .collect()
}

fn positive_pairs(what: &str, d: Option<&Bound<'_, PyDict>>) -> PyResult<Vec<(String, f64)>> {
    let v = pairs(what, d)?;
    if let Some((name, x)) = v.iter().find(|(_, x)| *x <= 0.0) {
        return Err(PyValueError::new_err(format!(
            "{what} {name}: must be positive, got {x}"
        )));
    }
    Ok(v)
}

/// A design's common fields.
fn design_fields(
    py: Python<'_>,
    model: &dyn DynModel,
    dm: &DesignModel,
    point: &OperatingPoint,
    k: &DMatrix<f64>,
) -> PyResult<(Vec<&'static str>, Array, Array)> {
    let info = model.info();
    let dropped = dm
        .dropped
        .iter()
        .map(|&i| info.coordinates[i].name)
        .collect();
    // The gain on the whole state x = [q, q̇r]: zero columns for the dropped coordinates.
    let nx = state_names(model).len();
    let mut full = DMatrix::zeros(k.nrows(), nx);
    for (c, &i) in dm.kept.iter().enumerate() {
        full.set_column(i, &k.column(c));
    }
    Ok((dropped, mat(py, &full)?, vec1(py, &point.x())?))
}

/// An LQR design (`twbr lqr`, or `twbr lqr --dt` when `dt` is given).
#[pyclass(module = "twbr", frozen, get_all)]
pub struct Lqr {
    pub model: &'static str,
    /// The design state (the cyclic coordinates dropped).
    pub state: Vec<&'static str>,
    pub dropped: Vec<&'static str>,
    pub inputs: Vec<&'static str>,
    /// Indices of the design state in x = [q, q̇r].
    pub kept: Vec<usize>,
    /// The operating point: q, qr_dot, u.
    pub point: Py<PyDict>,
    /// The gain on the design state, NU × len(state): u = u* − K (x_d − x_d*).
    pub k: Py<PyArrayDyn<f64>>,
    /// The same gain on the whole state x (zero columns for the dropped coordinates).
    pub gain: Py<PyArrayDyn<f64>>,
    /// The operating point's x = [q, q̇r] and u.
    pub x_star: Py<PyArrayDyn<f64>>,
    pub u_star: Py<PyArrayDyn<f64>>,
    pub closed_loop_eigenvalues: Py<PyArrayDyn<Complex64>>,
    pub riccati_residual: f64,
    pub q_weights: Py<PyArrayDyn<f64>>,
    pub r_weights: Py<PyArrayDyn<f64>>,
    /// The design model (continuous).
    pub a: Py<PyArrayDyn<f64>>,
    pub b: Py<PyArrayDyn<f64>>,
    /// The sampling period, and the discrete model and |eigenvalues| (None without dt).
    pub dt: Option<f64>,
    pub a_d: Option<Py<PyArrayDyn<f64>>>,
    pub b_d: Option<Py<PyArrayDyn<f64>>>,
    pub closed_loop_magnitudes: Option<Py<PyArrayDyn<f64>>>,
}

/// `twbr lqr`: the LQR gain at an operating point (see the stub).
#[pyfunction]
#[pyo3(name = "lqr", signature = (model, point = None, *, params = None, weights_state = None,
                    weights_input = None, keep = None, dt = None))]
#[allow(clippy::too_many_arguments)]
pub fn lqr_py(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    point: Option<&Bound<'_, PyAny>>,
    params: Option<&Bound<'_, PyAny>>,
    weights_state: Option<&Bound<'_, PyDict>>,
    weights_input: Option<&Bound<'_, PyDict>>,
    keep: Option<Vec<String>>,
    dt: Option<f64>,
) -> PyResult<Lqr> {
    let model = model_of(model)?;
    let p = params::single(model.info(), params)?;
    let w = Weights {
        state: positive_pairs("weights_state", weights_state)?,
        input: positive_pairs("weights_input", weights_input)?,
    };
    let keep = keep_indices(model, keep)?;
    let op = point_of(py, model, &p, point)?;
    let info = model.info();
    match dt {
        None => {
            let d = py
                .detach(|| lqr::design(model, &p, &op, &w, &keep))
                .map_err(control_error)?;
            let (dropped, gain, x_star) = design_fields(py, model, &d.model, &d.point, &d.k)?;
            Ok(Lqr {
                model: info.name,
                state: d.model.names.clone(),
                dropped,
                inputs: d.inputs.clone(),
                kept: d.model.kept.clone(),
                point: point_dict(py, &d.point)?,
                k: mat(py, &d.k)?,
                gain,
                x_star,
                u_star: vec1(py, &d.point.u)?,
                closed_loop_eigenvalues: eigenvalues(py, d.closed_loop()),
                riccati_residual: d.care.residual,
                q_weights: vec1(py, d.q.diagonal().as_slice())?,
                r_weights: vec1(py, d.r.diagonal().as_slice())?,
                a: mat(py, &d.model.a)?,
                b: mat(py, &d.model.b)?,
                dt: None,
                a_d: None,
                b_d: None,
                closed_loop_magnitudes: None,
            })
        }
        Some(dt) => {
            if !(dt.is_finite() && dt > 0.0) {
                return Err(PyValueError::new_err(format!(
                    "dt {dt}: the sampling period must be a positive finite number of seconds"
                )));
            }
            let d = py
                .detach(|| dlqr::design(model, &p, &op, &w, &keep, dt))
                .map_err(control_error)?;
            let (dropped, gain, x_star) = design_fields(py, model, &d.model, &d.point, d.k())?;
            let mut cl = d.closed_loop().to_vec();
            cl.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
            let mags: Vec<f64> = cl.iter().map(|z| z.norm()).collect();
            Ok(Lqr {
                model: info.name,
                state: d.model.names.clone(),
                dropped,
                inputs: d.inputs.clone(),
                kept: d.model.kept.clone(),
                point: point_dict(py, &d.point)?,
                k: mat(py, d.k())?,
                gain,
                x_star,
                u_star: vec1(py, &d.point.u)?,
                closed_loop_eigenvalues: eigenvalues(py, d.closed_loop()),
                riccati_residual: d.dare.residual,
                q_weights: vec1(py, d.q.diagonal().as_slice())?,
                r_weights: vec1(py, d.r.diagonal().as_slice())?,
                a: mat(py, &d.model.a)?,
                b: mat(py, &d.model.b)?,
                dt: Some(d.dt),
                a_d: Some(mat(py, &d.a_d)?),
                b_d: Some(mat(py, &d.b_d)?),
                closed_loop_magnitudes: Some(vec1(py, &mags)?),
            })
        }
    }
}

/// A steady-state discrete Kalman filter (`twbr kalman`).
#[pyclass(module = "twbr", frozen, get_all)]
pub struct Kalman {
    pub model: &'static str,
    pub state: Vec<&'static str>,
    pub dropped: Vec<&'static str>,
    pub inputs: Vec<&'static str>,
    pub point: Py<PyDict>,
    pub dt: f64,
    pub measured: Vec<&'static str>,
    pub a: Py<PyArrayDyn<f64>>,
    pub b: Py<PyArrayDyn<f64>>,
    pub a_d: Py<PyArrayDyn<f64>>,
    pub b_d: Py<PyArrayDyn<f64>>,
    pub c: Py<PyArrayDyn<f64>>,
    pub process_noise_covariance: Py<PyArrayDyn<f64>>,
    pub sensor_noise_covariance: Py<PyArrayDyn<f64>>,
    /// The filter gain of the current estimator, and L = A_d M of the predictor.
    pub m: Py<PyArrayDyn<f64>>,
    pub l: Py<PyArrayDyn<f64>>,
    /// The predicted and the filtered error covariance.
    pub p: Py<PyArrayDyn<f64>>,
    pub p_filtered: Py<PyArrayDyn<f64>>,
    pub estimator_eigenvalues: Py<PyArrayDyn<Complex64>>,
    pub estimator_magnitudes: Py<PyArrayDyn<f64>>,
    /// Modes no measurement sees but that decay: (z, the state entries they move).
    pub unobservable_stable_modes: Py<PyList>,
    pub riccati_residual: f64,
}

/// `twbr kalman`: the steady-state Kalman filter from chosen measurements (see the stub).
#[pyfunction]
#[pyo3(name = "kalman", signature = (model, dt, measure, point = None, *, params = None, keep = None,
                    sensor_noise = None, process_noise = None))]
#[allow(clippy::too_many_arguments)]
pub fn kalman_py(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    dt: f64,
    measure: Vec<String>,
    point: Option<&Bound<'_, PyAny>>,
    params: Option<&Bound<'_, PyAny>>,
    keep: Option<Vec<String>>,
    sensor_noise: Option<&Bound<'_, PyDict>>,
    process_noise: Option<&Bound<'_, PyDict>>,
) -> PyResult<Kalman> {
    let model = model_of(model)?;
    let info = model.info();
    let p = params::single(info, params)?;
    let noise = NoiseSpec {
        measure,
        sensor: positive_pairs("sensor_noise", sensor_noise)?,
        process: positive_pairs("process_noise", process_noise)?,
    };
    let keep = keep_indices(model, keep)?;
    let op = point_of(py, model, &p, point)?;
    let d = py
        .detach(|| kalman::design(model, &p, &op, &keep, dt, &noise))
        .map_err(control_error)?;
    let mut e = d.eigenvalues().to_vec();
    e.sort_by(|a, b| b.re.total_cmp(&a.re).then(b.im.total_cmp(&a.im)));
    let mags: Vec<f64> = e.iter().map(|z| z.norm()).collect();
    let modes = PyList::empty(py);
    for (z, moves) in &d.unobservable_stable {
        let m = PyDict::new(py);
        m.set_item("z", pyo3::types::PyComplex::from_doubles(py, z.re, z.im))?;
        m.set_item("moves", moves.clone())?;
        modes.append(m)?;
    }
    Ok(Kalman {
        model: info.name,
        state: d.model.names.clone(),
        dropped: d
            .model
            .dropped
            .iter()
            .map(|&i| info.coordinates[i].name)
            .collect(),
        inputs: d.inputs.clone(),
        point: point_dict(py, &d.point)?,
        dt: d.dt,
        measured: d.measured.clone(),
        a: mat(py, &d.model.a)?,
        b: mat(py, &d.model.b)?,
        a_d: mat(py, &d.a_d)?,
        b_d: mat(py, &d.b_d)?,
        c: mat(py, &d.c)?,
        process_noise_covariance: mat(py, &d.w)?,
        sensor_noise_covariance: mat(py, &d.v)?,
        m: mat(py, &d.m)?,
        l: mat(py, &d.l)?,
        p: mat(py, d.p())?,
        p_filtered: mat(py, &d.p_filtered)?,
        estimator_eigenvalues: eigenvalues(py, d.eigenvalues()),
        estimator_magnitudes: vec1(py, &mags)?,
        unobservable_stable_modes: modes.unbind(),
        riccati_residual: d.dare.residual,
    })
}
