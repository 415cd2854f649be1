//! The contact forces along a run (`twbr simulate`): the ground's force on each rolling
//! disc at every row ([`series`], from [`twbr_model::DynModel::contact_forces`] with the
//! run's q̈r), as the CSV columns `<wheel>_normal`, `<wheel>_longitudinal`,
//! `<wheel>_lateral`, and the episodes where a wheel would slip or lift for a friction
//! coefficient μ ([`episodes`]).

use crate::error::SimError;
use crate::trajectory::Trajectory;
use twbr_model::{DynModel, WheelForce};

/// The contact forces at every row of a trajectory.
#[derive(Debug, Clone, PartialEq)]
pub struct ContactSeries {
    /// The wheels, in the model's order.
    pub wheels: Vec<&'static str>,
    /// Per row, the force on each wheel.
    pub rows: Vec<Vec<WheelForce>>,
}

impl ContactSeries {
    /// The CSV columns: per wheel `<wheel>_normal`, `<wheel>_longitudinal`,
    /// `<wheel>_lateral`, each with its values.
    pub fn columns(&self) -> Vec<(String, Vec<f64>)> {
        let mut out = Vec::new();
        for (i, w) in self.wheels.iter().enumerate() {
            let pick = |f: fn(&WheelForce) -> f64| self.rows.iter().map(|r| f(&r[i])).collect();
            out.push((format!("{w}_normal"), pick(|f| f.normal)));
            out.push((format!("{w}_longitudinal"), pick(|f| f.longitudinal)));
            out.push((format!("{w}_lateral"), pick(|f| f.lateral)));
        }
        out
    }
}

/// The contact forces along `traj` of `model` (None when the model has no contact forces:
/// no rolling disc, or refused), with `inputs(k)` the input at row k and q̈r the model's
/// at each row. A run with locked quasi-velocities is held by forces the contact does not
/// see: give it none.
pub fn series(
    model: &dyn DynModel,
    params: &[f64],
    traj: &Trajectory,
    inputs: &dyn Fn(usize) -> Vec<f64>,
) -> Result<Option<ContactSeries>, SimError> {
    if model.wheels().is_empty() || model.contact_refused().is_some() {
        return Ok(None);
    }
    let nq = traj.info.coordinates.len();
    let mut rows = Vec::with_capacity(traj.t.len());
    for (k, x) in traj.states.iter().enumerate() {
        let (q, qr) = x.split_at(nq);
        let u = inputs(k);
        let fail = |cause: String| SimError::Fault {
            equations: traj.equations,
            t: traj.t[k],
            state: format!("{x:?}"),
            cause: format!("contact forces: {cause}"),
        };
        let (_, qr_ddot) = model
            .state_derivative(q, qr, &u, params)
            .map_err(|e| fail(e.to_string()))?;
        let forces = model
            .contact_forces(q, qr, qr_ddot.as_slice(), &u, params)
            .map_err(|e| fail(e.to_string()))?;
        rows.push(forces);
    }
    Ok(Some(ContactSeries {
        wheels: model.wheels().to_vec(),
        rows,
    }))
}

/// What a wheel would do where the ground cannot hold it.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Loss {
    /// √(L² + T²) > μ·N with N ≥ 0: the friction needed exceeds what μ gives.
    Slip,
    /// N < 0: the ground would have to pull the wheel down.
    Lift,
}

/// An episode: consecutive rows where one wheel would slip (or lift).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Episode {
    /// The wheel.
    pub wheel: &'static str,
    /// Slip or lift.
    pub loss: Loss,
    /// The episode's first and last row.
    pub rows: (usize, usize),
    /// Their times, in s.
    pub span: (f64, f64),
    /// The largest friction use √(L² + T²)/N in the episode (∞ for a lift).
    pub worst: f64,
}

impl std::fmt::Display for Episode {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        // The rows' times without the round-off of k·dt.
        let round = |t: f64| (t * 1e9).round() / 1e9;
        let (a, b) = (round(self.span.0), round(self.span.1));
        let span = if a == b {
            format!("t = {a} s")
        } else {
            format!("t = {a}…{b} s")
        };
        match self.loss {
            Loss::Slip => write!(
                f,
                "{} would slip at {span} (friction use up to {:.3})",
                self.wheel, self.worst
            ),
            Loss::Lift => write!(
                f,
                "{} would lift at {span} (normal force below 0)",
                self.wheel
            ),
        }
    }
}

/// The episodes of `series` where a wheel would slip or lift for the friction coefficient
/// `mu`, in order of their first row (then of the wheels).
pub fn episodes(series: &ContactSeries, t: &[f64], mu: f64) -> Vec<Episode> {
    let mut out: Vec<Episode> = Vec::new();
    for (i, wheel) in series.wheels.iter().enumerate() {
        let mut open: Option<Episode> = None;
        for (k, row) in series.rows.iter().enumerate() {
            let w = &row[i];
            let loss = if w.normal < 0.0 {
                Some(Loss::Lift)
            } else if w.longitudinal.hypot(w.lateral) > mu * w.normal {
                Some(Loss::Slip)
            } else {
                None
            };
            match (&mut open, loss) {
                (Some(e), Some(l)) if e.loss == l => {
                    e.rows.1 = k;
                    e.span.1 = t[k];
                    e.worst = e.worst.max(w.friction_use());
                }
                (_, l) => {
                    out.extend(open.take());
                    open = l.map(|loss| Episode {
                        wheel,
                        loss,
                        rows: (k, k),
                        span: (t[k], t[k]),
                        worst: w.friction_use(),
                    });
                }
            }
        }
        out.extend(open);
    }
    out.sort_by_key(|e| e.rows.0);
    out
}
