//! Running a scenario: integrate X = [q, q̇r] and record every grid row with
//! its energy T + U.

use crate::error::SimError;
use crate::integrate::{dopri5, rk4, sdirk4, Grid, IntegrationError, Stats, StopCause};
use crate::scenario::Scenario;
use crate::system::{Fault, Input, RobotSystem};
use twbr_model::{DynModel, ModelInfo};

use crate::trajectory::{describe_state, Trajectory};

/// Most rows one run may record (about 1 GB of state).
pub const MAX_ROWS: usize = 10_000_000;

/// Default relative and absolute tolerance of dopri5 (`twbr simulate`, `Model.simulate`).
pub const DEFAULT_TOL: f64 = 1e-12;
/// Default relative and absolute tolerance of sdirk4 (order 4: 1e-12 would
/// cost it many steps; 1e-8 is below what a stiff model's plots can show).
pub const DEFAULT_TOL_SDIRK4: f64 = 1e-8;

/// The integration method.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Method {
    /// Classical RK4 with step = the output interval dt (the paper's method).
    Rk4,
    /// Adaptive Dormand–Prince 5(4); dt is only the output interval.
    Dopri5(dopri5::Tolerances),
    /// Adaptive, L-stable SDIRK 4(3) with Newton iterations, for stiff
    /// models; dt is only the output interval.
    Sdirk4(sdirk4::Tolerances),
}

impl Method {
    /// `rk4`, `dopri5` or `sdirk4`.
    pub fn name(&self) -> &'static str {
        match self {
            Method::Rk4 => "rk4",
            Method::Dopri5(_) => "dopri5",
            Method::Sdirk4(_) => "sdirk4",
        }
    }
}

/// How to integrate: method, output interval and duration.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Settings {
    /// The integrator.
    pub method: Method,
    /// Output interval (and RK4 step), in s.
    pub dt: f64,
    /// Duration, in s: rows at t = 0, dt, 2·dt, … up to t_end.
    pub t_end: f64,
}

/// A run that may have stopped early.
#[derive(Debug)]
pub struct Outcome {
    /// The rows up to the fault (all rows when there was none).
    pub traj: Trajectory,
    /// The fault, if the run stopped early.
    pub fault: Option<SimError>,
}

fn positive(what: &str, v: f64) -> Result<(), SimError> {
    if v.is_finite() && v > 0.0 {
        Ok(())
    } else {
        Err(SimError::Config(format!(
            "{what} must be a positive number, got {v}"
        )))
    }
}

/// Checks a run's settings before anything is integrated; returns the grid.
pub fn check_settings(settings: &Settings) -> Result<Grid, SimError> {
    let Settings { method, dt, t_end } = *settings;
    positive("the time step dt", dt)?;
    if !(t_end.is_finite() && t_end >= 0.0) {
        return Err(SimError::Config(format!(
            "the duration t_end must be a non-negative number, got {t_end}"
        )));
    }
    if let Method::Dopri5(tol) | Method::Sdirk4(tol) = method {
        positive("rtol", tol.rtol)?;
        positive("atol", tol.atol)?;
    }
    if t_end / dt >= MAX_ROWS as f64 {
        return Err(SimError::Config(format!(
            "t_end / dt = {} rows is more than the {MAX_ROWS} a run may record; use a larger dt",
            t_end / dt
        )));
    }
    Ok(Grid::until(0.0, dt, t_end))
}

/// Simulates `scenario` with model `model`, parameters `params` (in the
/// model's order) and torques from `input`, on rows t = 0, dt, …, ≤ t_end.
/// `progress(k, n)` is called after each row k of n. A fault is an error.
pub fn simulate(
    model: &dyn DynModel,
    params: &[f64],
    scenario: &Scenario,
    input: &dyn Input,
    settings: &Settings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Trajectory, SimError> {
    let outcome = simulate_partial(model, params, scenario, input, settings, progress)?;
    match outcome.fault {
        Some(fault) => Err(fault),
        None => Ok(outcome.traj),
    }
}

/// As [`simulate`], but a fault during the run returns the rows before it
/// with the fault (the error is then only for a bad configuration).
pub fn simulate_partial(
    model: &dyn DynModel,
    params: &[f64],
    scenario: &Scenario,
    input: &dyn Input,
    settings: &Settings,
    progress: &mut dyn FnMut(usize, usize),
) -> Result<Outcome, SimError> {
    let info = model.info();
    let grid = check_settings(settings)?;
    if scenario.info.name != info.name {
        return Err(SimError::Config(format!(
            "scenario {} was set up for model {}, not {}",
            scenario.name(),
            scenario.info.name,
            info.name
        )));
    }
    if params.len() != info.parameters.len() {
        return Err(SimError::Config(format!(
            "model {} needs {} parameters, got {}",
            info.name,
            info.parameters.len(),
            params.len()
        )));
    }
    if let Some(&i) = scenario
        .locked
        .iter()
        .find(|&&i| scenario.qr_dot0[i] != 0.0)
    {
        return Err(SimError::Config(format!(
            "{} is locked in scenario {} but starts at {}",
            info.quasi_velocities[i].name,
            scenario.name(),
            scenario.qr_dot0[i]
        )));
    }

    let mut sys = RobotSystem::new(model, params, input, &scenario.locked);
    let nq = sys.nq();
    let y0 = scenario.initial_state();
    let rows = grid.n + 1;
    let mut traj = Trajectory {
        equations: model.label(),
        info,
        t: Vec::with_capacity(rows),
        states: Vec::with_capacity(rows),
        energy: Vec::with_capacity(rows),
        stats: Stats::default(),
        stopped_at: None,
    };
    let mut record = |k: usize, t: f64, y: &[f64]| -> Result<(), Fault> {
        let (q, qr_dot) = y.split_at(nq);
        let e = model.energy(q, qr_dot, params).map_err(Fault::Energy)?;
        if !e.total().is_finite() {
            return Err(Fault::NonFiniteEnergy);
        }
        traj.t.push(t);
        traj.states.push(y.to_vec());
        traj.energy.push(e.total());
        progress(k, grid.n);
        Ok(())
    };
    let result = match settings.method {
        Method::Rk4 => rk4::integrate(&mut sys, &y0, grid, &mut record),
        Method::Dopri5(tol) => dopri5::integrate(&mut sys, &y0, grid, tol, &mut record),
        Method::Sdirk4(tol) => sdirk4::integrate(&mut sys, &y0, grid, tol, &mut record),
    };
    let fault = match result {
        Ok(stats) => {
            traj.stats = stats;
            None
        }
        Err(e) => {
            traj.stopped_at = Some(e.t);
            Some(fault(model.label(), info, e))
        }
    };
    Ok(Outcome { traj, fault })
}

fn fault(equations: &'static str, info: &ModelInfo, e: IntegrationError<Fault>) -> SimError {
    let cause = match &e.cause {
        StopCause::Rhs(f) | StopCause::Observer(f) => f.to_string(),
        other => other.to_string(),
    };
    SimError::Fault {
        equations,
        t: e.t,
        state: describe_state(info, &e.state),
        cause,
    }
}
