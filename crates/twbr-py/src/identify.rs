//! `twbr.identify`: twbr-control's parameter identification (`twbr identify`) from records
//! given as columns of numpy arrays, with the fields of the CLI's JSON as a Python object.

use crate::batch;
use crate::control::control_error;
use crate::model::{find, Model};
use crate::params;
use crate::sim::Simulation;
use numpy::PyArrayDyn;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::{PyDict, PyList, PyString};
use twbr_control::identify::{identify, Channel, Hold, Recording, Settings};
use twbr_model::DynModel;

/// A parameter identification (`twbr identify`).
#[pyclass(module = "twbr", frozen, get_all)]
pub struct Identification {
    pub model: &'static str,
    /// name → {value, std_error, robust_std_error} of every estimated parameter.
    pub estimates: Py<PyDict>,
    /// Every parameter after the fit, in the model's order.
    pub params: Py<PyArrayDyn<f64>>,
    pub unidentifiable: Vec<&'static str>,
    /// The combinations the data determine: parameters, coefficients, value, std_error.
    pub combinations: Py<PyList>,
    pub correlation: Py<PyArrayDyn<f64>>,
    pub residual_rms: f64,
    /// Per record and channel: name, record (its index), std.
    pub channel_std: Py<PyList>,
    /// Per record: record, samples, windows.
    pub records: Py<PyList>,
    pub samples: usize,
    pub windows: usize,
    pub iterations: usize,
    /// Per record and channel: the residuals' σ, Ljung-Box whiteness and the verdict.
    pub diagnostics: Py<PyList>,
    /// name → {value, std_error, robust_std_error} of every estimated channel offset.
    pub biases: Py<PyDict>,
}

/// The channels a record's columns can name: the states, then the `measure` combinations.
struct Vocabulary {
    names: Vec<String>,
    channels: Vec<Channel>,
}

impl Vocabulary {
    fn new(model: &dyn DynModel, measure: Option<&Bound<'_, PyDict>>) -> PyResult<Self> {
        let states = twbr_control::design::state_names(model);
        let mut v = Vocabulary {
            names: states.iter().map(|s| s.to_string()).collect(),
            channels: (0..states.len()).map(Channel::state).collect(),
        };
        let inputs = crate::model::names(model.info().inputs);
        for (name, terms) in measure
            .map(|d| d.iter().collect::<Vec<_>>())
            .unwrap_or_default()
        {
            let name: String = name.extract()?;
            if v.names.contains(&name) || inputs.contains(&name.as_str()) || name == "t" {
                return Err(PyValueError::new_err(format!(
                    "measure '{name}': already a state, an input or a measure name"
                )));
            }
            let terms = terms.cast::<PyDict>().map_err(|_| {
                PyValueError::new_err(format!(
                    "measure '{name}': a dict state -> weight, e.g. {{'phi_l': 1, 'theta_b1': -1}}"
                ))
            })?;
            let mut ch = Channel { terms: Vec::new() };
            for (state, w) in terms.iter() {
                let state: String = state.extract()?;
                let w: f64 = w.extract()?;
                let i = states.iter().position(|s| *s == state).ok_or_else(|| {
                    PyValueError::new_err(format!(
                        "measure '{name}': '{state}' is not a coordinate or quasi-velocity; \
                         states: {}",
                        states.join(", ")
                    ))
                })?;
                if !(w.is_finite() && w != 0.0) {
                    return Err(PyValueError::new_err(format!(
                        "measure '{name}': the weight of '{state}' must be finite and non-zero"
                    )));
                }
                ch.terms.push((i, w));
            }
            if ch.terms.is_empty() {
                return Err(PyValueError::new_err(format!("measure '{name}': no term")));
            }
            v.names.push(name);
            v.channels.push(ch);
        }
        Ok(v)
    }

    fn name(&self, ch: &Channel) -> &str {
        self.channels
            .iter()
            .position(|c| c == ch)
            .map_or("?", |i| &self.names[i])
    }

    fn channel(&self, what: &str, recs: &[Recording], name: &str) -> PyResult<Channel> {
        let ch = self
            .names
            .iter()
            .position(|n| n == name)
            .map(|i| self.channels[i].clone())
            .ok_or_else(|| {
                PyValueError::new_err(format!("{what}: '{name}' is not a state or measure name"))
            })?;
        if !recs.iter().any(|r| r.channels.contains(&ch)) {
            return Err(PyValueError::new_err(format!(
                "{what}: '{name}' is not measured in any record"
            )));
        }
        Ok(ch)
    }
}

/// The columns of one record: a Simulation (every state measured, its constant inputs
/// unknown: refused) or a dict `{column: array}` with `t`, every input and any channels
/// (NaN where a channel was not measured).
fn record(
    model: &dyn DynModel,
    vocab: &Vocabulary,
    k: usize,
    obj: &Bound<'_, PyAny>,
) -> PyResult<Recording> {
    let at = |m: String| PyValueError::new_err(format!("records[{k}]: {m}"));
    let py = obj.py();
    let d = if let Ok(sim) = obj.cast::<Simulation>() {
        // Every state measured; a Simulation keeps no inputs, so only for a model without.
        if !model.info().inputs.is_empty() {
            return Err(at(
                "a Simulation keeps no input columns; give a dict with t, the inputs and the \
                 measured channels"
                    .into(),
            ));
        }
        let s = sim.get();
        let d = PyDict::new(py);
        d.set_item("t", s.t.bind(py))?;
        let states: Vec<Vec<f64>> = s.states.bind(py).extract()?;
        for (i, name) in s.state_names.iter().enumerate() {
            d.set_item(*name, states.iter().map(|r| r[i]).collect::<Vec<f64>>())?;
        }
        d
    } else {
        obj.cast::<PyDict>()
            .map_err(|_| at("a dict of columns (t, inputs, measured channels)".into()))?
            .clone()
    };
    let column = |name: &str| -> PyResult<Option<Vec<f64>>> {
        match d.get_item(name)? {
            None => Ok(None),
            Some(v) => v
                .extract::<Vec<f64>>()
                .map(Some)
                .map_err(|_| at(format!("column '{name}' is not a list of numbers"))),
        }
    };
    let t = column("t")?.ok_or_else(|| at("no column 't'".into()))?;
    if t.iter().any(|v| !v.is_finite()) || t.windows(2).any(|w| w[1] <= w[0]) {
        return Err(at("t must be finite and increase".into()));
    }
    let n = t.len();
    let inputs = crate::model::names(model.info().inputs);
    let mut u = vec![vec![0.0; inputs.len()]; n];
    for (i, name) in inputs.iter().enumerate() {
        let c = column(name)?.ok_or_else(|| {
            at(format!(
                "missing input column '{name}' (every input must be recorded)"
            ))
        })?;
        if c.len() != n || c.iter().any(|v| !v.is_finite()) {
            return Err(at(format!("input '{name}' needs {n} finite numbers")));
        }
        for (row, v) in u.iter_mut().zip(c) {
            row[i] = v;
        }
    }
    let mut channels = Vec::new();
    let mut cols: Vec<Vec<f64>> = Vec::new();
    for key in d.keys() {
        let key: String = key.cast::<PyString>()?.to_cow()?.into_owned();
        if key == "t" || key == "energy" || inputs.contains(&key.as_str()) {
            continue;
        }
        let i = vocab.names.iter().position(|s| *s == key).ok_or_else(|| {
            at(format!(
                "unknown column '{key}' for model {}; expected t, any of {}, and {} \
                 (a combination of states needs measure={{'{key}': {{…}}}})",
                model.info().name,
                vocab.names.join(", "),
                inputs.join(", ")
            ))
        })?;
        let c = column(&key)?.unwrap_or_default();
        if c.len() != n {
            return Err(at(format!(
                "column '{key}' has {} rows, t has {n}",
                c.len()
            )));
        }
        if c.iter().all(|v| v.is_nan()) {
            return Err(at(format!("column '{key}' has no value in any row")));
        }
        if c.iter().any(|v| v.is_infinite()) {
            return Err(at(format!("column '{key}' is not finite")));
        }
        channels.push(vocab.channels[i].clone());
        cols.push(c);
    }
    if channels.is_empty() {
        return Err(at(format!(
            "no measured channel; expected any of {}",
            vocab.names.join(", ")
        )));
    }
    let y = (0..n)
        .map(|r| {
            cols.iter()
                .map(|c| Some(c[r]).filter(|v| !v.is_nan()))
                .collect()
        })
        .collect();
    Ok(Recording { t, channels, y, u })
}

/// `twbr identify`: estimate named parameters from records (see the stub).
#[pyfunction]
#[pyo3(name = "identify", signature = (model, records, estimate, *, params = None, measure = None,
                    window = 0.25, inputs = "zoh", max_iterations = 100, bias = None,
                    noise = None))]
#[allow(clippy::too_many_arguments)]
pub fn identify_py(
    py: Python<'_>,
    model: &Bound<'_, PyAny>,
    records: &Bound<'_, PyAny>,
    estimate: Vec<String>,
    params: Option<&Bound<'_, PyAny>>,
    measure: Option<&Bound<'_, PyDict>>,
    window: f64,
    inputs: &str,
    max_iterations: usize,
    bias: Option<Vec<String>>,
    noise: Option<&Bound<'_, PyDict>>,
) -> PyResult<Identification> {
    let model: &'static dyn DynModel = match model.cast::<Model>() {
        Ok(m) => m.get().model,
        Err(_) => find(&model.extract::<String>()?)?,
    };
    let info = model.info();
    let p = params::single(info, params)?;
    let mut est = Vec::new();
    for name in &estimate {
        let i = params::index(info, name)?;
        if est.contains(&i) {
            return Err(PyValueError::new_err(format!(
                "estimate: '{name}' is named twice"
            )));
        }
        est.push(i);
    }
    if !(window.is_finite() && window > 0.0) {
        return Err(PyValueError::new_err(format!(
            "window {window}: must be a positive number of seconds"
        )));
    }
    if max_iterations == 0 {
        return Err(PyValueError::new_err(
            "max_iterations 0: must be at least 1",
        ));
    }
    let hold = match inputs {
        "zoh" => Hold::Zoh,
        "linear" => Hold::Linear,
        other => {
            return Err(PyValueError::new_err(format!(
                "inputs '{other}': zoh or linear"
            )))
        }
    };
    let vocab = Vocabulary::new(model, measure)?;
    let list: Vec<Bound<'_, PyAny>> = match records.cast::<PyList>() {
        Ok(l) => l.iter().collect(),
        Err(_) => vec![records.clone()],
    };
    let recs = list
        .iter()
        .enumerate()
        .map(|(k, r)| record(model, &vocab, k, r))
        .collect::<PyResult<Vec<_>>>()?;
    let mut settings = Settings {
        window,
        max_iterations,
        hold,
        ..Settings::default()
    };
    for name in bias.unwrap_or_default() {
        let ch = vocab.channel("bias", &recs, &name)?;
        settings.bias.push(ch);
    }
    for (name, sigma) in noise
        .map(|d| d.iter().collect::<Vec<_>>())
        .unwrap_or_default()
    {
        let name: String = name.extract()?;
        let sigma: f64 = sigma.extract()?;
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(PyValueError::new_err(format!(
                "noise {name}: the noise sigma must be a positive number"
            )));
        }
        settings
            .noise
            .push((vocab.channel("noise", &recs, &name)?, sigma));
    }
    let r = py
        .detach(|| identify(model, &p, &est, &recs, &settings))
        .map_err(control_error)?;
    let name = |i: usize| info.parameters[i].name;
    let triple = |v: f64, s: f64, rs: f64| -> PyResult<Bound<'_, PyDict>> {
        let d = PyDict::new(py);
        d.set_item("value", v)?;
        d.set_item("std_error", s)?;
        d.set_item("robust_std_error", rs)?;
        Ok(d)
    };
    let estimates = PyDict::new(py);
    for e in &r.estimates {
        estimates.set_item(
            name(e.index),
            triple(e.value, e.std_error, e.robust_std_error)?,
        )?;
    }
    let combinations = PyList::empty(py);
    for c in &r.combinations {
        let d = PyDict::new(py);
        d.set_item(
            "parameters",
            c.parameters.iter().map(|&i| name(i)).collect::<Vec<_>>(),
        )?;
        d.set_item("coefficients", c.coefficients.clone())?;
        d.set_item("value", c.value)?;
        d.set_item("std_error", c.std_error)?;
        combinations.append(d)?;
    }
    let (channel_std, diagnostics, records_out) =
        (PyList::empty(py), PyList::empty(py), PyList::empty(py));
    for (k, (rec, fit)) in recs.iter().zip(&r.records).enumerate() {
        let d = PyDict::new(py);
        d.set_item("record", k)?;
        d.set_item("samples", fit.samples)?;
        d.set_item("windows", fit.windows)?;
        records_out.append(d)?;
        for (ch, s) in rec.channels.iter().zip(&fit.channel_std) {
            let d = PyDict::new(py);
            d.set_item("name", vocab.name(ch))?;
            d.set_item("record", k)?;
            d.set_item("std", *s)?;
            channel_std.append(d)?;
        }
        for g in &fit.diagnostics {
            let d = PyDict::new(py);
            d.set_item("name", vocab.name(&rec.channels[g.channel]))?;
            d.set_item("record", k)?;
            d.set_item("std", g.sigma)?;
            d.set_item("ljung_box", g.ljung_box)?;
            d.set_item("lags", g.lags)?;
            d.set_item("p_value", g.p_value)?;
            d.set_item("white", g.white)?;
            d.set_item("sigma_high", g.sigma_high)?;
            d.set_item("verdict", g.verdict())?;
            diagnostics.append(d)?;
        }
    }
    let biases = PyDict::new(py);
    for b in &r.biases {
        biases.set_item(
            vocab.name(&b.channel),
            triple(b.value, b.std_error, b.robust_std_error)?,
        )?;
    }
    let n = r.correlation.nrows();
    let mut corr = vec![0.0; n * r.correlation.ncols()];
    crate::model::put(&r.correlation, &mut corr);
    Ok(Identification {
        model: info.name,
        estimates: estimates.unbind(),
        params: batch::array(py, r.params.clone(), &[], &[r.params.len()])?.unbind(),
        unidentifiable: r.unidentifiable.iter().map(|&i| name(i)).collect(),
        combinations: combinations.unbind(),
        correlation: batch::array(py, corr, &[], &[n, r.correlation.ncols()])?.unbind(),
        residual_rms: r.residual_rms,
        channel_std: channel_std.unbind(),
        records: records_out.unbind(),
        samples: r.samples,
        windows: r.windows,
        iterations: r.iterations,
        diagnostics: diagnostics.unbind(),
        biases: biases.unbind(),
    })
}
