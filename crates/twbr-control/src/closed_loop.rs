//! Closed-loop runs of the nonlinear model (21), (24) under a control law, with an
//! optional push, and the recovery test used to find the largest initial tilt a law
//! recovers from.
//!
//! **Push.** `Push { t, impulse, along: j }` is an impulsive generalized force of
//! `impulse` (N·m·s for an angle, N·s for a length) conjugate to quasi-velocity j,
//! applied at time t: the generalized momentum m(q)·q̇r jumps by impulse·e_j, so
//! Δq̇r = m(q)⁻¹ e_j · impulse with q unchanged. For `theta_b2_dot` of `flexible_twbr`
//! (θb2 is the absolute pitch of the trunk) this is an angular impulse on the trunk about
//! the wheel axle direction — a slap on the back (positive: forward, as θ > 0 tilts).
//! The run is integrated in two pieces; the row at t holds the state just after the push.
//!
//! **Recovered** (see [`Criteria`]): the run reaches t_end without a fault, no pitch angle
//! ever reaches ±π/2 (the body would lie on the ground; contact is not modelled), and in
//! the last `window` seconds every pitch angle stays within `angle_tol` of its trimmed
//! value and every pitch rate within `rate_tol` of 0.

use crate::error::{ControlError, Result};
use twbr_model::DynModel;
use twbr_sim::run::{simulate_partial, Settings};
use twbr_sim::scenario::Scenario;
use twbr_sim::system::Input;
use twbr_sim::trajectory::Trajectory;
use twbr_sim::SimError;

/// An impulsive push (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Push {
    /// Time, in s (applied at the output row nearest to it).
    pub t: f64,
    /// Generalized impulse along quasi-velocity `along`.
    pub impulse: f64,
    /// Index of the quasi-velocity.
    pub along: usize,
}

/// A closed-loop run: the trajectory, the inputs at each row, and the fault if any.
#[derive(Debug)]
pub struct BalanceRun {
    /// Rows up to t_end (or up to the fault).
    pub traj: Trajectory,
    /// u at each row (the law evaluated at the row's state).
    pub inputs: Vec<Vec<f64>>,
    /// The fault that stopped the run early, if any.
    pub fault: Option<SimError>,
    /// The time the push was applied, if any.
    pub push_time: Option<f64>,
}

fn scenario(model: &'static dyn DynModel, q0: &[f64], qr0: &[f64], s: &Settings) -> Scenario {
    // The scenario record of twbr-sim is used only for its initial state: a free run (no
    // locked coordinates, no constant torque), the law supplying the inputs.
    Scenario {
        q0: q0.to_vec(),
        qr_dot0: qr0.to_vec(),
        t_end: s.t_end,
        dt: s.dt,
        ..Scenario::free(model.info())
    }
}

/// Runs `law` on the nonlinear `model` from (q0, q̇r0) with `settings`, pushed by `push`.
pub fn run(
    model: &'static dyn DynModel,
    p: &[f64],
    law: &dyn Input,
    q0: &[f64],
    qr0: &[f64],
    settings: &Settings,
    push: Option<Push>,
) -> std::result::Result<BalanceRun, SimError> {
    let (nq, nk, nu, _) = model.info().sizes();
    let quiet = &mut |_: usize, _: usize| {};
    let push_row = push_row(push, settings, nk)?;
    let first_end = push_row.map_or(settings.t_end, |(k, _)| k as f64 * settings.dt);
    let s1 = Settings {
        t_end: first_end,
        ..*settings
    };
    let out = simulate_partial(model, p, &scenario(model, q0, qr0, &s1), law, &s1, quiet)?;
    let mut traj = out.traj;
    let mut fault = out.fault;
    let mut push_time = None;
    if let (Some((k, pu)), None) = (push_row, &fault) {
        let last = traj.states.pop().expect("a run has its first row");
        traj.t.pop();
        traj.energy.pop();
        let (q, qr) = last.split_at(nq);
        let qr1 = push_velocity(model, p, q, qr, &pu)?;
        let s2 = Settings {
            t_end: settings.t_end - first_end,
            ..*settings
        };
        let out2 = simulate_partial(model, p, &scenario(model, q, &qr1, &s2), law, &s2, quiet)?;
        let rows = out2.traj.t.len();
        traj.t
            .extend((0..rows).map(|i| (k + i) as f64 * settings.dt));
        traj.states.extend(out2.traj.states);
        traj.energy.extend(out2.traj.energy);
        traj.stats.evaluations += out2.traj.stats.evaluations;
        traj.stats.accepted += out2.traj.stats.accepted;
        traj.stats.rejected += out2.traj.stats.rejected;
        traj.stopped_at = out2.traj.stopped_at.map(|t| t + first_end);
        fault = out2.fault;
        push_time = Some(first_end);
    }
    let mut u = vec![0.0; nu];
    let inputs = traj
        .t
        .iter()
        .zip(&traj.states)
        .map(|(t, x)| {
            law.torque(*t, &x[..nq], &x[nq..], &mut u);
            u.clone()
        })
        .collect();
    Ok(BalanceRun {
        traj,
        inputs,
        fault,
        push_time,
    })
}

/// The output row of a push (nearest to its time), checked: 0 < t < t_end, a finite
/// impulse along a quasi-velocity of the model.
pub(crate) fn push_row(
    push: Option<Push>,
    settings: &Settings,
    nk: usize,
) -> std::result::Result<Option<(usize, Push)>, SimError> {
    match push {
        None => Ok(None),
        Some(pu) => {
            let k = (pu.t / settings.dt).round();
            if !(pu.t.is_finite() && pu.impulse.is_finite() && k >= 1.0 && pu.along < nk)
                || k * settings.dt >= settings.t_end
            {
                return Err(SimError::Config(format!(
                    "the push must be at 0 < t < t_end = {} s with a finite impulse, got t = {}",
                    settings.t_end, pu.t
                )));
            }
            Ok(Some((k as usize, pu)))
        }
    }
}

/// The quasi-velocities just after push `pu` at (q, q̇r): q̇r + m(q)⁻¹ e_j · impulse.
pub(crate) fn push_velocity(
    model: &dyn DynModel,
    p: &[f64],
    q: &[f64],
    qr: &[f64],
    pu: &Push,
) -> std::result::Result<Vec<f64>, SimError> {
    let nk = qr.len();
    let m = model
        .mass_matrix(q, p)
        .map_err(|e| SimError::Config(e.to_string()))?;
    let mut e = nalgebra::DVector::zeros(nk);
    e[pu.along] = pu.impulse;
    let dqr = m
        .cholesky()
        .ok_or_else(|| SimError::Config("m(q) is singular at the push".into()))?
        .solve(&e);
    Ok(qr.iter().zip(dqr.iter()).map(|(a, b)| a + b).collect())
}

/// What counts as recovered (see the module documentation).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct Criteria {
    /// Largest |θ − θ*| in the final window, rad.
    pub angle_tol: f64,
    /// Largest |θ̇| in the final window, rad/s.
    pub rate_tol: f64,
    /// Length of the final window, s.
    pub window: f64,
    /// |θ| at which the body is on the ground, rad.
    pub fall_angle: f64,
}

impl Default for Criteria {
    fn default() -> Self {
        Criteria {
            angle_tol: 0.01,
            rate_tol: 0.01,
            window: 1.0,
            fall_angle: std::f64::consts::FRAC_PI_2,
        }
    }
}

/// The outcome of a run against [`Criteria`].
#[derive(Debug, Clone, PartialEq)]
pub enum Verdict {
    /// Upright (at the trimmed lean) and settled.
    Recovered,
    /// A pitch angle reached the fall angle at time t.
    Fell {
        /// Time, s.
        t: f64,
    },
    /// Still moving or off the trimmed angle in the final window.
    NotSettled {
        /// Largest |θ − θ*| in the window, rad.
        angle_error: f64,
        /// Largest |θ̇| in the window, rad/s.
        rate: f64,
    },
    /// The run stopped at a fault.
    Fault(String),
}

impl std::fmt::Display for Verdict {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        match self {
            Verdict::Recovered => f.write_str("recovered"),
            Verdict::Fell { t } => write!(f, "fell (a pitch angle reached ±π/2 at t = {t:.3} s)"),
            Verdict::NotSettled { angle_error, rate } => write!(
                f,
                "not settled (last window: max |θ − θ*| = {angle_error:.4} rad, max |θ̇| = {rate:.4} rad/s)"
            ),
            Verdict::Fault(m) => write!(f, "fault: {m}"),
        }
    }
}

/// The pitch angles to judge: coordinates (indices) with their trimmed values, and the
/// indices of their rates among the quasi-velocities (`<name>_dot`, when present).
#[derive(Debug, Clone, PartialEq)]
pub struct Pitch {
    /// (coordinate index, trimmed value).
    pub angles: Vec<(usize, f64)>,
    /// Quasi-velocity indices of the pitch rates.
    pub rates: Vec<usize>,
}

impl Pitch {
    /// The coordinates `coords` of `model`, with trimmed values from `q_star`.
    pub fn new(model: &dyn DynModel, coords: &[usize], q_star: &[f64]) -> Pitch {
        let info = model.info();
        Pitch {
            angles: coords.iter().map(|&i| (i, q_star[i])).collect(),
            rates: coords
                .iter()
                .filter_map(|&i| {
                    let name = format!("{}_dot", info.coordinates[i].name);
                    info.quasi_velocities.iter().position(|s| s.name == name)
                })
                .collect(),
        }
    }
}

/// Judges a run.
pub fn judge(run: &BalanceRun, pitch: &Pitch, c: &Criteria) -> Verdict {
    let traj = &run.traj;
    let nq = traj.info.coordinates.len();
    for (t, x) in traj.t.iter().zip(&traj.states) {
        if pitch
            .angles
            .iter()
            .any(|&(i, _)| x[i].abs() >= c.fall_angle)
        {
            return Verdict::Fell { t: *t };
        }
    }
    if let Some(f) = &run.fault {
        return Verdict::Fault(f.to_string());
    }
    let t_end = traj.t.last().copied().unwrap_or(0.0);
    let (mut angle_error, mut rate) = (0.0f64, 0.0f64);
    for (t, x) in traj.t.iter().zip(&traj.states) {
        if *t < t_end - c.window {
            continue;
        }
        for &(i, star) in &pitch.angles {
            angle_error = angle_error.max((x[i] - star).abs());
        }
        for &j in &pitch.rates {
            rate = rate.max(x[nq + j].abs());
        }
    }
    if angle_error <= c.angle_tol && rate <= c.rate_tol {
        Verdict::Recovered
    } else {
        Verdict::NotSettled { angle_error, rate }
    }
}

/// The largest initial tilt a law recovers from, by bisection over runs:
/// `recovers(θ0)` runs from tilt θ0 and says whether it recovered. Starts from
/// [0, `upper`]; stops when the bracket is narrower than `resolution`. Returns
/// (largest tilt recovered, smallest tilt not recovered); the second is `None` when even
/// `upper` recovers. Recovery is assumed monotone in the tilt (one bracket is kept).
pub fn max_tilt(
    recovers: &mut dyn FnMut(f64) -> Result<bool>,
    upper: f64,
    resolution: f64,
) -> Result<(f64, Option<f64>)> {
    if !(upper > 0.0 && resolution > 0.0) {
        return Err(ControlError::Invalid(format!(
            "bisection needs upper > 0 and resolution > 0, got {upper}, {resolution}"
        )));
    }
    if recovers(upper)? {
        return Ok((upper, None));
    }
    let (mut lo, mut hi) = (0.0, upper);
    if !recovers(lo)? {
        return Ok((f64::NAN, Some(0.0)));
    }
    while hi - lo > resolution {
        let mid = 0.5 * (lo + hi);
        if recovers(mid)? {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    Ok((lo, Some(hi)))
}
