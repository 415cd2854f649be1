//! `Model.simulate` (twbr-sim's `run::simulate`, the integrators and options of
//! `twbr simulate`) and `Model.rollout` (batched fixed-step RK4 runs under given inputs or
//! a sampled linear state feedback, rows in parallel with the GIL released).

use crate::batch::{self, finite_input, shape_text, Arg, Fail, Rows};
use crate::errors::ModelError;
use crate::model::{names, Model};
use crate::params;
use numpy::PyArrayDyn;
use pyo3::exceptions::PyValueError;
use pyo3::prelude::*;
use pyo3::types::PyDict;
use twbr_model::{DynModel, PreparedModel};
use twbr_sim::integrate::dopri5::Tolerances;
use twbr_sim::integrate::{rk4, Grid, IntegrationError, OdeSystem, StopCause};
use twbr_sim::run::{self, Method, Settings, DEFAULT_TOL, DEFAULT_TOL_SDIRK4};
use twbr_sim::scenario::{Scenario, ScenarioKind};
use twbr_sim::schedule::{Hold, InputSchedule};
use twbr_sim::system::{ConstantTorque, Fault, Input, RobotSystem};
use twbr_sim::SimError;

/// A simulated run: rows t_k = k·dt.
#[pyclass(module = "twbr", frozen, get_all)]
pub struct Simulation {
    /// Times, (T,).
    pub t: Py<PyArrayDyn<f64>>,
    /// States x = [q, q̇r] at each row, (T, NX).
    pub states: Py<PyArrayDyn<f64>>,
    /// Total energy T + U at each row, (T,).
    pub energy: Py<PyArrayDyn<f64>>,
    /// Names of the state's columns.
    pub state_names: Vec<&'static str>,
    /// `rk4`, `dopri5` or `sdirk4`.
    pub method: &'static str,
    /// Integrator statistics: evaluations, accepted, rejected, jacobians, factorizations.
    pub stats: Py<PyDict>,
}

/// A simulator error as a Python exception: a configuration error is the caller's
/// (ValueError), a fault during the run the model's (ModelError).
pub fn sim_error(e: SimError) -> PyErr {
    match e {
        SimError::Config(_) | SimError::Output { .. } => PyValueError::new_err(e.to_string()),
        SimError::Fault { .. } | SimError::Plot(_) => ModelError::new_err(e.to_string()),
    }
}

/// The integrator from its name and tolerances, as `twbr simulate --method --rtol --atol`.
fn method(name: &str, rtol: Option<f64>, atol: Option<f64>) -> PyResult<Method> {
    let tol = |default: f64| Tolerances {
        rtol: rtol.unwrap_or(default),
        atol: atol.unwrap_or(default),
        ..Tolerances::default()
    };
    match name {
        "rk4" if rtol.is_some() || atol.is_some() => Err(PyValueError::new_err(
            "rtol and atol apply to method dopri5 and sdirk4 only; rk4 takes dt",
        )),
        "rk4" => Ok(Method::Rk4),
        "dopri5" => Ok(Method::Dopri5(tol(DEFAULT_TOL))),
        "sdirk4" => Ok(Method::Sdirk4(tol(DEFAULT_TOL_SDIRK4))),
        other => Err(PyValueError::new_err(format!(
            "unknown method '{other}'; methods: rk4, dopri5, sdirk4"
        ))),
    }
}

/// A vector argument of one row (no batch axes).
fn vector(name: &'static str, obj: &Bound<'_, PyAny>, names: &[&str]) -> PyResult<Vec<f64>> {
    let a = Arg::new(name, obj, names)?;
    if !a.batch.is_empty() {
        return Err(PyValueError::new_err(format!(
            "{name}: one row of {} numbers is needed here, got batch shape {}",
            names.len(),
            shape_text(&a.batch)
        )));
    }
    let v = a.data().to_vec();
    finite_input(name, &v).map_err(|f| f.into_err("simulate", ""))?;
    Ok(v)
}

/// The rows of a `(*batch, T, n)` array: each row T·n numbers; returns T.
fn blocks<'py>(
    name: &'static str,
    obj: &Bound<'py, PyAny>,
    names: &[&str],
) -> PyResult<(Arg<'py>, usize)> {
    let a = Arg::new(name, obj, names)?;
    let Some((&t, batch)) = a.batch.split_last() else {
        return Err(PyValueError::new_err(format!(
            "{name} needs shape (*batch, steps, {}), got ({},)",
            names.len(),
            names.len()
        )));
    };
    let (batch, width) = (batch.to_vec(), t * names.len());
    Ok((Arg::owned(name, a.data().to_vec(), batch, width), t))
}

/// A fault of an integration as a row's failure.
fn fault(e: IntegrationError<Fault>) -> Fail {
    let cause = match &e.cause {
        StopCause::Rhs(f) | StopCause::Observer(f) => f.to_string(),
        other => other.to_string(),
    };
    Fail::Model(format!("at t = {}: {cause}", e.t))
}

/// One fixed-step RK4 run over `grid` from `x0` under `input`, rows into `out`.
fn rk4_run(
    model: &dyn DynModel,
    p: &[f64],
    input: &dyn Input,
    x0: &[f64],
    grid: Grid,
    out: &mut [f64],
) -> Result<(), Fail> {
    let nx = x0.len();
    let mut sys = RobotSystem::new(model, p, input, &[]);
    rk4::integrate(&mut sys, x0, grid, |k, _, y| {
        out[k * nx..(k + 1) * nx].copy_from_slice(y);
        Ok(())
    })
    .map(|_| ())
    .map_err(fault)
}

/// A sampled linear state feedback u_k = sat(u* − K (x_k − x*)), held over each step.
struct Feedback {
    k: Vec<f64>,
    x_star: Vec<f64>,
    u_star: Vec<f64>,
    limit: Option<f64>,
}

impl Feedback {
    /// u = sat(u* − K (x − x*)) at the state `x`, written into `u`.
    fn input_into(&self, x: &[f64], u: &mut [f64]) {
        let nx = x.len();
        for (i, (ui, us)) in u.iter_mut().zip(&self.u_star).enumerate() {
            let v = us
                - (0..nx)
                    .map(|j| self.k[i * nx + j] * (x[j] - self.x_star[j]))
                    .sum::<f64>();
            *ui = match self.limit {
                Some(l) => v.clamp(-l, l),
                None => v,
            };
        }
    }
}

/// One row of a rollout under the sampled feedback, as an ODE system for rk4: u_k is
/// computed at the start of each step (rk4 calls `begin_step`, then its first stage at the
/// step's start state x_k) and held over the step; ẋ comes from the model prepared at the
/// row's parameters. Nothing is allocated per step.
struct SampledFeedback<'a> {
    model: &'a dyn PreparedModel,
    feedback: &'a Feedback,
    nq: usize,
    u: Vec<f64>,
    sample: bool,
}

impl OdeSystem for SampledFeedback<'_> {
    type Error = Fault;

    fn dim(&self) -> usize {
        self.feedback.x_star.len()
    }

    fn begin_step(&mut self, _t: f64, _h: f64) {
        self.sample = true;
    }

    fn rhs(&mut self, _t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), Fault> {
        if std::mem::take(&mut self.sample) {
            self.feedback.input_into(y, &mut self.u);
            if !self.u.iter().all(|v| v.is_finite()) {
                return Err(Fault::NonFiniteTorque(self.u.clone()));
            }
        }
        let (q, qr_dot) = y.split_at(self.nq);
        self.model
            .state_derivative_into(q, qr_dot, &self.u, dydt)
            .map_err(Fault::Model)
    }
}

impl Model {
    /// Integrates the model as `twbr simulate` does (see the stub for the arguments).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn simulate_impl<'py>(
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
    ) -> PyResult<Simulation> {
        let model = self.model;
        let info = model.info();
        let p = params::single(info, params)?;
        let mut sc = match scenario {
            None => Scenario::free(info),
            Some(name) => {
                let kind: ScenarioKind = name.parse().map_err(sim_error)?;
                Scenario::new(kind, info).map_err(sim_error)?
            }
        };
        let state = twbr_control::design::state_names(model);
        let nq = info.coordinates.len();
        if let Some(x0) = x0.filter(|x| !x.is_none()) {
            let x = vector("x0", x0, &state)?;
            sc.q0 = x[..nq].to_vec();
            sc.qr_dot0 = x[nq..].to_vec();
        }
        let input_names = names(info.inputs);
        if let Some(u) = u.filter(|u| !u.is_none()) {
            if inputs.is_some() {
                return Err(PyValueError::new_err(
                    "inputs and u both give the inputs; give one of them",
                ));
            }
            sc.torque = vector("u", u, &input_names)?;
        }
        let hold = match hold {
            "zoh" => Hold::Zoh,
            "linear" => Hold::Linear,
            other => {
                return Err(PyValueError::new_err(format!(
                    "unknown hold '{other}'; holds: zoh, linear"
                )))
            }
        };
        let schedule = match inputs {
            None => None,
            Some((times, values)) => {
                if info.inputs.is_empty() {
                    return Err(PyValueError::new_err(format!(
                        "inputs: model {} has no inputs",
                        info.name
                    )));
                }
                let times: Vec<f64> = times.extract().map_err(|e| {
                    PyValueError::new_err(format!("inputs: times must be numbers ({e})"))
                })?;
                let v = Arg::new("inputs", &values, &input_names)?;
                let rows: Vec<Vec<f64>> = v
                    .data()
                    .chunks(input_names.len())
                    .map(<[f64]>::to_vec)
                    .collect();
                Some(InputSchedule::new(times, rows, hold).map_err(sim_error)?)
            }
        };
        let settings = Settings {
            method: self::method(method, rtol, atol)?,
            dt: dt.unwrap_or(sc.dt),
            t_end: t_end.unwrap_or(sc.t_end),
        };
        let constant = ConstantTorque(sc.torque.clone());
        let input: &dyn Input = match &schedule {
            Some(s) => s,
            None => &constant,
        };
        let traj = py
            .detach(|| run::simulate(model, &p, &sc, input, &settings, &mut |_, _| {}))
            .map_err(sim_error)?;
        let nx = state.len();
        let rows = traj.t.len();
        let states: Vec<f64> = traj.states.concat();
        let stats = PyDict::new(py);
        let s = &traj.stats;
        for (k, v) in [
            ("evaluations", s.evaluations),
            ("accepted", s.accepted),
            ("rejected", s.rejected),
            ("jacobians", s.jacobians),
            ("factorizations", s.factorizations),
        ] {
            stats.set_item(k, v)?;
        }
        Ok(Simulation {
            t: batch::array(py, traj.t.clone(), &[], &[rows])?.unbind(),
            states: batch::array(py, states, &[], &[rows, nx])?.unbind(),
            energy: batch::array(py, traj.energy.clone(), &[], &[rows])?.unbind(),
            state_names: state,
            method: settings.method.name(),
            stats: stats.unbind(),
        })
    }

    /// Batched fixed-step RK4 runs: states (*batch, steps + 1, NX) (see the stub).
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rollout_impl<'py>(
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
        let model = self.model;
        let info = model.info();
        if !(dt.is_finite() && dt > 0.0) {
            return Err(PyValueError::new_err(format!(
                "rollout: the time step dt must be a positive number, got {dt}"
            )));
        }
        if let Some(l) = limit {
            twbr_control::law::check_limit(Some(l))
                .map_err(|e| PyValueError::new_err(format!("rollout: {e}")))?;
        }
        let state = twbr_control::design::state_names(model);
        let (nx, nu) = (state.len(), info.inputs.len());
        let x0 = Arg::new("x0", x0, &state)?;
        let p = params::resolve(info, params)?;
        let input_names = names(info.inputs);
        let controls = controls.filter(|c| !c.is_none());
        let gain = gain.filter(|g| !g.is_none());
        let (ctrl, steps, feedback) = match (controls, gain) {
            (Some(_), Some(_)) => {
                return Err(PyValueError::new_err(
                    "rollout: give controls or a feedback gain, not both",
                ))
            }
            (None, None) => {
                return Err(PyValueError::new_err(
                    "rollout: give controls (*batch, steps, NU) or a feedback gain with steps",
                ))
            }
            (Some(c), None) => {
                if x_star.is_some() || u_star.is_some() || limit.is_some() {
                    return Err(PyValueError::new_err(
                        "rollout: x_star, u_star and limit go with a feedback gain",
                    ));
                }
                let (a, t) = blocks("controls", c, &input_names)?;
                if let Some(s) = steps.filter(|&s| s != t) {
                    return Err(PyValueError::new_err(format!(
                        "rollout: steps = {s} but controls has {t} steps"
                    )));
                }
                (a, t, None)
            }
            (None, Some(g)) => {
                let steps = steps
                    .ok_or_else(|| PyValueError::new_err("rollout: a feedback gain needs steps"))?;
                let k = Arg::new("gain", g, &state)?;
                if k.batch != [nu] {
                    return Err(PyValueError::new_err(format!(
                        "rollout: gain needs shape ({nu}, {nx}), got batch shape {}",
                        shape_text(&k.batch)
                    )));
                }
                let xs = match x_star {
                    Some(v) => vector("x_star", v, &state)?,
                    None => vec![0.0; nx],
                };
                let us = match u_star {
                    Some(v) => vector("u_star", v, &input_names)?,
                    None => vec![0.0; nu],
                };
                let fb = Feedback {
                    k: k.data().to_vec(),
                    x_star: xs,
                    u_star: us,
                    limit,
                };
                (
                    Arg::owned("controls", Vec::new(), Vec::new(), 0),
                    steps,
                    Some(fb),
                )
            }
        };
        if nu == 0 && feedback.is_some() {
            return Err(PyValueError::new_err(format!(
                "rollout: model {} has no inputs to feed back",
                info.name
            )));
        }
        let width = (steps + 1) * nx;
        // A row of about 4·steps derivative evaluations: parallel from a few rows on.
        let grain = (1024 / (4 * steps.max(1))).max(1);
        let rows = Rows::new(&[&x0, &ctrl, &p])?;
        let result = py.detach(|| {
            batch::run(rows.n, width, grain, |row, out| {
                let (x0, p) = (rows.get(0, row), rows.get(2, row));
                finite_input("x0", x0)?;
                match &feedback {
                    None => {
                        let c = rows.get(1, row);
                        finite_input("controls", c)?;
                        let times: Vec<f64> = (0..steps).map(|k| k as f64 * dt).collect();
                        let values: Vec<Vec<f64>> = c
                            .chunks(nu.max(1))
                            .take(steps)
                            .map(<[f64]>::to_vec)
                            .collect();
                        if steps == 0 {
                            out.copy_from_slice(x0);
                            return Ok(());
                        }
                        let values = if nu == 0 {
                            vec![Vec::new(); steps]
                        } else {
                            values
                        };
                        let schedule = InputSchedule::new(times, values, Hold::Zoh)
                            .map_err(|e| Fail::Input(e.to_string()))?;
                        let grid = Grid {
                            t0: 0.0,
                            dt,
                            n: steps,
                        };
                        rk4_run(model, p, &schedule, x0, grid, out)
                    }
                    Some(fb) => {
                        let prepared = model.prepare(p)?;
                        let mut sys = SampledFeedback {
                            model: prepared.as_ref(),
                            feedback: fb,
                            nq: info.coordinates.len(),
                            u: vec![0.0; nu],
                            sample: true,
                        };
                        let grid = Grid {
                            t0: 0.0,
                            dt,
                            n: steps,
                        };
                        rk4::integrate(&mut sys, x0, grid, |k, _, y| {
                            out[k * nx..(k + 1) * nx].copy_from_slice(y);
                            Ok(())
                        })
                        .map(|_| ())
                        .map_err(fault)
                    }
                }
            })
        });
        match result {
            Ok(v) => batch::array(py, v, &rows.batch, &[steps + 1, nx]),
            Err((row, fail)) => Err(fail.into_err("rollout", &rows.describe(row))),
        }
    }
}
