//! `twbr.Model`: one generated model (`twbr_model::model(name)`, a `&dyn DynModel`), its
//! self-description and its functions over batches of states.

use crate::batch::{self, all_finite, finite_input, finite_output, read_row, Arg, Fail, Rows, ROW};
use crate::params;
use nalgebra::DMatrix;
use numpy::PyArrayDyn;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use twbr_model::PreparedModel;
use twbr_model::{ContactError, DynModel, ModelError, ModelInfo};

/// Two arrays: A and B of a linearization.
type Pair<'py> = (Bound<'py, PyArrayDyn<f64>>, Bound<'py, PyArrayDyn<f64>>);

/// A coordinate, quasi-velocity or input: name, SI unit, meaning.
#[pyclass(module = "twbr", frozen, get_all)]
#[derive(Clone)]
pub struct Symbol {
    pub name: &'static str,
    pub unit: &'static str,
    pub meaning: &'static str,
}

#[pymethods]
impl Symbol {
    fn __repr__(&self) -> String {
        format!(
            "Symbol({:?}, {:?}, {:?})",
            self.name, self.unit, self.meaning
        )
    }
}

/// A parameter: name, SI unit, meaning, default and whether only positive values are
/// physical.
#[pyclass(module = "twbr", frozen, get_all)]
#[derive(Clone)]
pub struct Parameter {
    pub name: &'static str,
    pub unit: &'static str,
    pub meaning: &'static str,
    pub default: f64,
    pub positive: bool,
}

#[pymethods]
impl Parameter {
    fn __repr__(&self) -> String {
        format!(
            "Parameter({:?}, {:?}, default={}, positive={})",
            self.name, self.unit, self.default, self.positive
        )
    }
}

/// A generated model.
#[pyclass(module = "twbr", frozen)]
pub struct Model {
    pub model: &'static dyn DynModel,
    /// The names of q, q̇r, u and x = [q, q̇r], kept for the argument checks of each call.
    names: Names,
    /// The model prepared at its default parameters, once: a call without `params`
    /// skips the parameters' work.
    defaults: Option<Box<dyn PreparedModel>>,
    /// The default parameters, for the fast path of one state of the functions that take
    /// them (m, f, SE, Sᵀ).
    default_params: Vec<f64>,
}

/// The parameters of one call: one set for every row (prepared) or one per row.
enum Prepared<'a> {
    Defaults(&'a dyn PreparedModel),
    Given(Box<dyn PreparedModel>),
    PerRow,
}

impl Prepared<'_> {
    fn get(&self) -> Option<&dyn PreparedModel> {
        match self {
            Prepared::Defaults(d) => Some(*d),
            Prepared::Given(g) => Some(g.as_ref()),
            Prepared::PerRow => None,
        }
    }
}

struct Names {
    q: Vec<&'static str>,
    qr: Vec<&'static str>,
    u: Vec<&'static str>,
    x: Vec<&'static str>,
}

impl Model {
    /// The Python object of a generated model.
    pub fn of(model: &'static dyn DynModel) -> Self {
        let info = model.info();
        Model {
            defaults: model.prepare(&info.default_params()).ok(),
            default_params: info.default_params(),
            model,
            names: Names {
                q: names(info.coordinates),
                qr: names(info.quasi_velocities),
                u: names(info.inputs),
                x: twbr_control::design::state_names(model),
            },
        }
    }
}

/// The names of a list of symbols.
pub fn names(list: &[twbr_model::Symbol]) -> Vec<&'static str> {
    list.iter().map(|s| s.name).collect()
}

/// A generated model by name, or the CLI's message listing the known ones.
pub fn find(name: &str) -> PyResult<&'static dyn DynModel> {
    twbr_model::model(name).ok_or_else(|| {
        let known: Vec<_> = twbr_model::MODELS.iter().map(|m| m.info().name).collect();
        PyValueError::new_err(format!(
            "unknown model '{name}'; known models: {}",
            known.join(", ")
        ))
    })
}

/// m (or any matrix) into `out`, row-major.
pub fn put(m: &DMatrix<f64>, out: &mut [f64]) {
    let c = m.ncols();
    for i in 0..m.nrows() {
        for j in 0..c {
            out[i * c + j] = m[(i, j)];
        }
    }
}

/// Rows smaller than this many run in the calling thread (the pool's hand-off costs more
/// than it saves).
const GRAIN_CHEAP: usize = 512;
const GRAIN_DERIVATIVE: usize = 256;
const GRAIN_LINEARIZE: usize = 32;

impl Model {
    fn info(&self) -> &'static ModelInfo {
        self.model.info()
    }

    /// The inputs argument: the given array, or zeros (one row for all).
    fn input_arg<'py>(&self, u: Option<&Bound<'py, PyAny>>) -> PyResult<Arg<'py>> {
        let info = self.info();
        match u.filter(|u| !u.is_none()) {
            Some(u) => Arg::new("u", u, &self.names.u),
            None => Ok(Arg::owned(
                "u",
                vec![0.0; info.inputs.len()],
                Vec::new(),
                info.inputs.len(),
            )),
        }
    }

    fn state_names(&self) -> Vec<&'static str> {
        self.names.x.clone()
    }

    /// The model prepared at its defaults when a call gives no parameters: the fast path
    /// of one state.
    fn defaults_for(&self, params: Option<&Bound<'_, PyAny>>) -> Option<&dyn PreparedModel> {
        if params.is_some_and(|p| !p.is_none()) {
            return None;
        }
        self.defaults.as_deref()
    }

    /// One state x (and u) given as 1-D float64 arrays of the right lengths, all finite,
    /// read into `x` and `u` (u zeros when not given); `false` for anything else.
    fn one_state(
        &self,
        x_obj: &Bound<'_, PyAny>,
        u_obj: Option<&Bound<'_, PyAny>>,
        x: &mut [f64],
        u: &mut [f64],
    ) -> bool {
        if !read_row(x_obj, x) {
            return false;
        }
        if let Some(u_obj) = u_obj.filter(|u| !u.is_none()) {
            if !read_row(u_obj, u) {
                return false;
            }
        }
        all_finite(x) && all_finite(u)
    }

    /// `state_derivative` of one state at the default parameters without the batch
    /// machinery: the inputs copied to the stack, the prepared model, the result copied
    /// into a new array. `None` whenever anything differs from that case or fails (another
    /// shape or dtype, a non-finite number, a model error): the general path then computes
    /// the result or raises its error, so both paths give the same results and messages.
    fn state_derivative_one<'py>(
        &self,
        py: Python<'py>,
        x_obj: &Bound<'py, PyAny>,
        u_obj: Option<&Bound<'py, PyAny>>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> Option<Bound<'py, PyArrayDyn<f64>>> {
        let pm = self.defaults_for(params)?;
        let (nq, nx, nu) = (self.names.q.len(), self.names.x.len(), self.names.u.len());
        if nx > ROW || nu > ROW {
            return None;
        }
        let (mut xb, mut ub, mut ob) = ([0.0; ROW], [0.0; ROW], [0.0; ROW]);
        let (x, u, out) = (&mut xb[..nx], &mut ub[..nu], &mut ob[..nx]);
        if !self.one_state(x_obj, u_obj, x, u) {
            return None;
        }
        pm.state_derivative_into(&x[..nq], &x[nq..], u, out).ok()?;
        all_finite(out).then(|| batch::vector(py, out))
    }

    /// `linearize` of one state at the default parameters, as [`Self::state_derivative_one`].
    fn linearize_one<'py>(
        &self,
        py: Python<'py>,
        x_obj: &Bound<'py, PyAny>,
        u_obj: Option<&Bound<'py, PyAny>>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> Option<PyResult<Pair<'py>>> {
        let pm = self.defaults_for(params)?;
        let (nq, nx, nu) = (self.names.q.len(), self.names.x.len(), self.names.u.len());
        if nx > ROW || nu > ROW {
            return None;
        }
        let (mut xb, mut ub) = ([0.0; ROW], [0.0; ROW]);
        let (x, u) = (&mut xb[..nx], &mut ub[..nu]);
        if !self.one_state(x_obj, u_obj, x, u) {
            return None;
        }
        // A and B on the stack for a small model (flexible_twbr's 143 numbers).
        let (mut stack, mut heap) = ([0.0; 4 * ROW], Vec::new());
        let ab: &mut [f64] = if nx * (nx + nu) <= stack.len() {
            &mut stack[..nx * (nx + nu)]
        } else {
            heap.resize(nx * (nx + nu), 0.0);
            &mut heap
        };
        let (a, b) = ab.split_at_mut(nx * nx);
        pm.linearize_into(&x[..nq], &x[nq..], u, a, b).ok()?;
        if !(all_finite(a) && all_finite(b)) {
            return None;
        }
        Some(batch::matrix(py, a, (nx, nx)).and_then(|a| Ok((a, batch::matrix(py, b, (nx, nu))?))))
    }

    /// Runs `f` on every row of `args` with the GIL released; the result is `batch + dims`.
    /// The model prepared at `p` when `p` is one parameter set for every row (its
    /// coefficients computed once), `None` for parameters batched per row.
    fn prepared(
        &self,
        given: Option<&Bound<'_, PyAny>>,
        p: &Arg<'_>,
        function: &str,
    ) -> PyResult<Prepared<'_>> {
        if let Some(d) = self
            .defaults
            .as_ref()
            .filter(|_| given.is_none_or(|g| g.is_none()))
        {
            return Ok(Prepared::Defaults(d.as_ref()));
        }
        if !p.batch.is_empty() {
            return Ok(Prepared::PerRow);
        }
        self.model
            .prepare(p.data())
            .map(Prepared::Given)
            .map_err(|e| Fail::from(e).into_err(function, ""))
    }

    fn eval<'py, F>(
        &self,
        py: Python<'py>,
        function: &str,
        args: &[&Arg<'py>],
        width: usize,
        grain: usize,
        f: F,
    ) -> PyResult<(Vec<f64>, Vec<usize>)>
    where
        F: Fn(&Rows<'_>, usize, &mut [f64]) -> Result<(), Fail> + Sync + Send,
    {
        let rows = Rows::new(args)?;
        let work = || batch::run(rows.n, width, grain, |r, out| f(&rows, r, out));
        // A batch above the grain runs with the GIL released (and on the pool); a few rows
        // cost less than releasing and taking it back.
        let result = if rows.n > grain {
            py.detach(work)
        } else {
            work()
        };
        match result {
            Ok(v) => Ok((v, rows.batch)),
            Err((row, fail)) => Err(fail.into_err(function, &rows.describe(row))),
        }
    }

    /// A matrix of q and the parameters on every row (m, SE, Sᵀ), shape
    /// (*batch, rows, cols); `output` names it in a non-finite result's error.
    #[allow(clippy::too_many_arguments)]
    fn q_matrix<'py, F>(
        &self,
        py: Python<'py>,
        function: &str,
        output: &'static str,
        q: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
        (rows, cols): (usize, usize),
        f: F,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>>
    where
        F: Fn(&[f64], &[f64]) -> Result<DMatrix<f64>, ModelError> + Sync + Send,
    {
        // One q at the defaults: the matrix copied straight into a new array (another case,
        // a non-finite number or a failure takes the general path, which gives its error).
        if params.is_none_or(|p| p.is_none()) && self.names.q.len() <= ROW {
            let mut qb = [0.0; ROW];
            let q1 = &mut qb[..self.names.q.len()];
            if read_row(q, q1) && all_finite(q1) {
                if let Ok(m) = f(q1, &self.default_params) {
                    if all_finite(m.as_slice()) && m.shape() == (rows, cols) {
                        let mut out = vec![0.0; rows * cols];
                        put(&m, &mut out);
                        return batch::matrix(py, &out, (rows, cols));
                    }
                }
            }
        }
        let (q, p) = (
            Arg::new("q", q, &self.names.q)?,
            params::resolve(self.info(), params)?,
        );
        let (v, b) = self.eval(
            py,
            function,
            &[&q, &p],
            rows * cols,
            GRAIN_CHEAP,
            |r, row, out| {
                let q = r.get(0, row);
                finite_input("q", q)?;
                put(&f(q, r.get(1, row))?, out);
                finite_output(output, out, cols)
            },
        )?;
        batch::array(py, v, &b, &[rows, cols])
    }
}

#[pymethods]
impl Model {
    #[new]
    fn new(name: &str) -> PyResult<Self> {
        Ok(Model::of(find(name)?))
    }

    /// The model's name, e.g. `flexible_twbr`.
    #[getter]
    fn name(&self) -> &'static str {
        self.info().name
    }

    /// A one-line title.
    #[getter]
    fn title(&self) -> &'static str {
        self.info().title
    }

    /// The model file it was derived from.
    #[getter]
    fn source(&self) -> &'static str {
        self.info().source
    }

    /// Generalized coordinates q.
    #[getter]
    fn coordinates(&self) -> Vec<Symbol> {
        symbols(self.info().coordinates)
    }

    /// Independent quasi-velocities q̇r.
    #[getter]
    fn quasi_velocities(&self) -> Vec<Symbol> {
        symbols(self.info().quasi_velocities)
    }

    /// Inputs u (none for a model without inputs).
    #[getter(inputs)]
    fn inputs_py(&self) -> Vec<Symbol> {
        symbols(self.info().inputs)
    }

    /// Parameters, in the order of the parameter vector.
    #[getter]
    fn parameters(&self) -> Vec<Parameter> {
        self.info()
            .parameters
            .iter()
            .map(|p| Parameter {
                name: p.name,
                unit: p.unit,
                meaning: p.meaning,
                default: p.default,
                positive: p.positive,
            })
            .collect()
    }

    /// The default parameters as a dict name → value.
    #[getter]
    fn defaults<'py>(&self, py: Python<'py>) -> PyResult<Bound<'py, PyDict>> {
        let d = PyDict::new(py);
        for p in self.info().parameters {
            d.set_item(p.name, p.default)?;
        }
        Ok(d)
    }

    /// Names of the state x = [q, q̇r].
    #[getter(state_names)]
    fn state_names_py(&self) -> Vec<&'static str> {
        self.state_names()
    }

    #[getter]
    fn nq(&self) -> usize {
        self.info().coordinates.len()
    }

    #[getter]
    fn nk(&self) -> usize {
        self.info().quasi_velocities.len()
    }

    #[getter]
    fn nu(&self) -> usize {
        self.info().inputs.len()
    }

    #[getter]
    fn nx(&self) -> usize {
        self.nq() + self.nk()
    }

    #[getter]
    fn n_params(&self) -> usize {
        self.info().parameters.len()
    }

    /// The bodies' names (what `body_poses` returns, in order).
    #[getter]
    fn bodies(&self) -> Vec<&'static str> {
        self.model.bodies().iter().map(|b| b.name).collect()
    }

    /// The rolling discs (what `contact_forces` returns, in order).
    #[getter]
    fn wheels(&self) -> Vec<&'static str> {
        self.model.wheels().to_vec()
    }

    fn __repr__(&self) -> String {
        format!("twbr.Model({:?})", self.info().name)
    }

    /// m(q), shape (*batch, NK, NK).
    #[pyo3(signature = (q, params = None))]
    fn mass_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let info = self.info();
        let (nk, m) = (info.quasi_velocities.len(), self.model);
        self.q_matrix(py, "mass_matrix", "m", q, params, (nk, nk), |q, p| {
            m.mass_matrix(q, p)
        })
    }

    /// f(q, q̇r), shape (*batch, NK).
    #[pyo3(signature = (q, qr_dot, params = None))]
    fn forces<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qr_dot: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let info = self.info();
        let nk = info.quasi_velocities.len();
        let m = self.model;
        // One state at the defaults, as in `q_matrix`.
        if params.is_none_or(|p| p.is_none()) && self.names.q.len() <= ROW && nk <= ROW {
            let (mut qb, mut qrb) = ([0.0; ROW], [0.0; ROW]);
            let (q1, qr1) = (&mut qb[..self.names.q.len()], &mut qrb[..nk]);
            if read_row(q, q1) && read_row(qr_dot, qr1) && all_finite(q1) && all_finite(qr1) {
                if let Ok(f) = m.forces(q1, qr1, &self.default_params) {
                    if f.len() == nk && all_finite(f.as_slice()) {
                        return Ok(batch::vector(py, f.as_slice()));
                    }
                }
            }
        }
        let q = Arg::new("q", q, &self.names.q)?;
        let qr = Arg::new("qr_dot", qr_dot, &self.names.qr)?;
        let p = params::resolve(info, params)?;
        let (v, b) = self.eval(
            py,
            "forces",
            &[&q, &qr, &p],
            nk,
            GRAIN_CHEAP,
            |r, row, out| {
                let (q, qr) = (r.get(0, row), r.get(1, row));
                finite_input("q", q)?;
                finite_input("qr_dot", qr)?;
                out.copy_from_slice(m.forces(q, qr, r.get(2, row))?.as_slice());
                finite_output("f", out, 0)
            },
        )?;
        batch::array(py, v, &b, &[nk])
    }

    /// SE(q), shape (*batch, NK, NU).
    #[pyo3(signature = (q, params = None))]
    fn input_matrix<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let info = self.info();
        let (nk, m) = (info.quasi_velocities.len(), self.model);
        self.q_matrix(
            py,
            "input_matrix",
            "se",
            q,
            params,
            (nk, info.inputs.len()),
            |q, p| m.input_matrix(q, p),
        )
    }

    /// Sᵀ(q), shape (*batch, NQ, NK).
    #[pyo3(signature = (q, params = None))]
    fn velocity_map<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let info = self.info();
        let (nk, m) = (info.quasi_velocities.len(), self.model);
        self.q_matrix(
            py,
            "velocity_map",
            "st",
            q,
            params,
            (info.coordinates.len(), nk),
            |q, p| m.velocity_map(q, p),
        )
    }

    /// Kinetic and potential energy, dissipated power and T + U: a dict of arrays of the
    /// batch shape.
    #[pyo3(signature = (q, qr_dot, params = None))]
    fn energy<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        qr_dot: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let info = self.info();
        let q = Arg::new("q", q, &self.names.q)?;
        let qr = Arg::new("qr_dot", qr_dot, &self.names.qr)?;
        let p = params::resolve(info, params)?;
        let m = self.model;
        let (v, b) = self.eval(
            py,
            "energy",
            &[&q, &qr, &p],
            4,
            GRAIN_CHEAP,
            |r, row, out| {
                let (q, qr) = (r.get(0, row), r.get(1, row));
                finite_input("q", q)?;
                finite_input("qr_dot", qr)?;
                let e = m.energy(q, qr, r.get(2, row))?;
                out.copy_from_slice(&[e.kinetic, e.potential, e.dissipation, e.total()]);
                for (name, v) in ["kinetic", "potential", "dissipation", "total"]
                    .iter()
                    .zip(out)
                {
                    if !v.is_finite() {
                        return Err(Fail::Model(format!("{name} = {v} is not finite")));
                    }
                }
                Ok(())
            },
        )?;
        let d = PyDict::new(py);
        let parts = batch::split(&v, &[1, 1, 1, 1]);
        for (name, part) in ["kinetic", "potential", "dissipation", "total"]
            .iter()
            .zip(parts)
        {
            d.set_item(name, batch::array(py, part, &b, &[])?)?;
        }
        Ok(d)
    }

    /// ẋ = [q̇, q̈r] at x = [q, q̇r] and u, shape (*batch, NX).
    #[pyo3(signature = (x, u = None, params = None))]
    fn state_derivative<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: Option<&Bound<'py, PyAny>>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        if let Some(one) = self.state_derivative_one(py, x, u, params) {
            return Ok(one);
        }
        let info = self.info();
        let x = Arg::new("x", x, &self.names.x)?;
        let u = self.input_arg(u)?;
        let p = params::resolve(info, params)?;
        let nq = info.coordinates.len();
        let nx = x.width;
        let m = self.model;
        // One parameter set for every row: its coefficients computed once.
        let prepared = self.prepared(params, &p, "state_derivative")?;
        let prepared = prepared.get();
        let (v, b) = self.eval(
            py,
            "state_derivative",
            &[&x, &u, &p],
            nx,
            GRAIN_DERIVATIVE,
            |r, row, out| {
                let (x, u) = (r.get(0, row), r.get(1, row));
                finite_input("x", x)?;
                finite_input("u", u)?;
                match prepared {
                    Some(pm) => pm.state_derivative_into(&x[..nq], &x[nq..], u, out)?,
                    None => m.state_derivative_into(&x[..nq], &x[nq..], u, r.get(2, row), out)?,
                }
                finite_output("x_dot", out, 0)
            },
        )?;
        batch::array(py, v, &b, &[nx])
    }

    /// The exact linearization (A, B) of ẋ = F(x, u): A (*batch, NX, NX), B (*batch, NX, NU).
    #[pyo3(signature = (x, u = None, params = None))]
    fn linearize<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: Option<&Bound<'py, PyAny>>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Pair<'py>> {
        if let Some(one) = self.linearize_one(py, x, u, params) {
            return one;
        }
        let info = self.info();
        let x = Arg::new("x", x, &self.names.x)?;
        let u = self.input_arg(u)?;
        let p = params::resolve(info, params)?;
        let nq = info.coordinates.len();
        let (nx, nu) = (x.width, u.width);
        let m = self.model;
        let rows = Rows::new(&[&x, &u, &p])?;
        let prepared = self.prepared(params, &p, "linearize")?;
        let prepared = prepared.get();
        let work = || {
            batch::run2(rows.n, (nx * nx, nx * nu), GRAIN_LINEARIZE, |row, a, b| {
                let (x, u) = (rows.get(0, row), rows.get(1, row));
                finite_input("x", x)?;
                finite_input("u", u)?;
                let (q, qr) = (&x[..nq], &x[nq..]);
                match prepared {
                    Some(pm) => pm.linearize_into(q, qr, u, a, b)?,
                    None => m.linearize_into(q, qr, u, rows.get(2, row), a, b)?,
                }
                finite_output("a", a, nx)?;
                finite_output("b", b, nu)
            })
        };
        let result = if rows.n > GRAIN_LINEARIZE {
            py.detach(work)
        } else {
            work()
        };
        let (a, b) =
            result.map_err(|(row, fail)| fail.into_err("linearize", &rows.describe(row)))?;
        Ok((
            batch::array(py, a, &rows.batch, &[nx, nx])?,
            batch::array(py, b, &rows.batch, &[nx, nu])?,
        ))
    }

    /// The ground's force on each rolling disc at (x, u), q̈r the model's: shape
    /// (*batch, wheels, 4) with [normal, longitudinal, lateral, moment] in N and N·m.
    #[pyo3(signature = (x, u = None, params = None))]
    fn contact_forces<'py>(
        &self,
        py: Python<'py>,
        x: &Bound<'py, PyAny>,
        u: Option<&Bound<'py, PyAny>>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        let info = self.info();
        let name = info.name;
        if self.model.wheels().is_empty() {
            return Err(PyValueError::new_err(format!(
                "model {name} has no contact forces: it declares no rolling disc (mdl.rolling_disc)"
            )));
        }
        if let Some(reason) = self.model.contact_refused() {
            return Err(PyValueError::new_err(format!(
                "model {name} has no contact forces: {reason}"
            )));
        }
        let x = Arg::new("x", x, &self.names.x)?;
        let u = self.input_arg(u)?;
        let p = params::resolve(info, params)?;
        let nq = info.coordinates.len();
        let nw = self.model.wheels().len();
        let m = self.model;
        let (v, b) = self.eval(
            py,
            "contact_forces",
            &[&x, &u, &p],
            nw * 4,
            GRAIN_LINEARIZE,
            |r, row, out| {
                let (x, u, p) = (r.get(0, row), r.get(1, row), r.get(2, row));
                finite_input("x", x)?;
                finite_input("u", u)?;
                let (q, qr) = x.split_at(nq);
                let (_, qr_ddot) = m.state_derivative(q, qr, u, p)?;
                let forces =
                    m.contact_forces(q, qr, qr_ddot.as_slice(), u, p)
                        .map_err(|e| match e {
                            ContactError::Model(e) => Fail::from(e),
                            other => Fail::Model(other.to_string()),
                        })?;
                for (w, o) in forces.iter().zip(out.chunks_mut(4)) {
                    o.copy_from_slice(&[w.normal, w.longitudinal, w.lateral, w.moment]);
                }
                finite_output("wheels", out, 4)
            },
        )?;
        batch::array(py, v, &b, &[nw, 4])
    }

    /// Every body's centroid (*batch, bodies, 3) and rotation (*batch, bodies, 3, 3), and
    /// each rolling disc's contact point (*batch, discs, 3): a dict of arrays.
    #[pyo3(signature = (q, params = None))]
    fn body_poses<'py>(
        &self,
        py: Python<'py>,
        q: &Bound<'py, PyAny>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyDict>> {
        let info = self.info();
        let nb = self.model.bodies().len();
        if nb == 0 {
            return Err(PyValueError::new_err(format!(
                "model {} has no bodies to pose",
                info.name
            )));
        }
        let nd = self.model.wheels().len();
        let (q, p) = (
            Arg::new("q", q, &self.names.q)?,
            params::resolve(info, params)?,
        );
        let m = self.model;
        let w = nb * 12 + nd * 3;
        let (v, b) = self.eval(
            py,
            "body_poses",
            &[&q, &p],
            w,
            GRAIN_LINEARIZE,
            |r, row, out| {
                let q = r.get(0, row);
                finite_input("q", q)?;
                let poses = m.body_poses(q, r.get(1, row))?;
                let (pos, rest) = out.split_at_mut(nb * 3);
                let (rot, con) = rest.split_at_mut(nb * 9);
                for (k, body) in poses.bodies.iter().enumerate().take(nb) {
                    pos[k * 3..k * 3 + 3].copy_from_slice(&body.position);
                    for i in 0..3 {
                        rot[k * 9 + i * 3..k * 9 + i * 3 + 3].copy_from_slice(&body.rotation[i]);
                    }
                }
                for (k, c) in poses.contacts.iter().enumerate().take(nd) {
                    con[k * 3..k * 3 + 3].copy_from_slice(c);
                }
                finite_output("poses", out, 0)
            },
        )?;
        let mut parts = batch::split(&v, &[nb * 3, nb * 9, nd * 3]).into_iter();
        let d = PyDict::new(py);
        d.set_item(
            "positions",
            batch::array(py, parts.next().unwrap_or_default(), &b, &[nb, 3])?,
        )?;
        d.set_item(
            "rotations",
            batch::array(py, parts.next().unwrap_or_default(), &b, &[nb, 3, 3])?,
        )?;
        d.set_item(
            "contacts",
            batch::array(py, parts.next().unwrap_or_default(), &b, &[nd, 3])?,
        )?;
        Ok(d)
    }

    /// Integrates the model as `twbr simulate` does (twbr-sim's `run::simulate`).
    #[pyo3(signature = (x0 = None, *, u = None, inputs = None, hold = "zoh", method = "dopri5",
                        dt = None, t_end = None, rtol = None, atol = None, params = None,
                        scenario = None))]
    #[allow(clippy::too_many_arguments)]
    fn simulate<'py>(
        &self,
        py: Python<'py>,
        x0: Option<&Bound<'py, PyAny>>,
        u: Option<&Bound<'py, PyAny>>,
        inputs: Option<(Bound<'py, PyAny>, Bound<'py, PyAny>)>,
        hold: &str,
        method: &str,
        dt: Option<f64>,
        t_end: Option<f64>,
        rtol: Option<f64>,
        atol: Option<f64>,
        params: Option<&Bound<'py, PyAny>>,
        scenario: Option<&str>,
    ) -> PyResult<crate::sim::Simulation> {
        self.simulate_impl(
            py, x0, u, inputs, hold, method, dt, t_end, rtol, atol, params, scenario,
        )
    }

    /// Batched fixed-step RK4 runs, states (*batch, steps + 1, NX): under given controls or
    /// a sampled linear state feedback.
    #[pyo3(signature = (x0, controls = None, dt = 0.01, *, steps = None, gain = None,
                        x_star = None, u_star = None, limit = None, params = None))]
    #[allow(clippy::too_many_arguments)]
    fn rollout<'py>(
        &self,
        py: Python<'py>,
        x0: &Bound<'py, PyAny>,
        controls: Option<&Bound<'py, PyAny>>,
        dt: f64,
        steps: Option<usize>,
        gain: Option<&Bound<'py, PyAny>>,
        x_star: Option<&Bound<'py, PyAny>>,
        u_star: Option<&Bound<'py, PyAny>>,
        limit: Option<f64>,
        params: Option<&Bound<'py, PyAny>>,
    ) -> PyResult<Bound<'py, PyArrayDyn<f64>>> {
        self.rollout_impl(
            py, x0, controls, dt, steps, gain, x_star, u_star, limit, params,
        )
    }
}

fn symbols(list: &[twbr_model::Symbol]) -> Vec<Symbol> {
    list.iter()
        .map(|s| Symbol {
            name: s.name,
            unit: s.unit,
            meaning: s.meaning,
        })
        .collect()
}
