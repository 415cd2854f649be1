//! The balance experiment, for any model with inputs: the nonlinear model (21), (24) —
//! not its linearization — under a law (the LQR designed at the trimmed point, or the PD
//! law of `examples/balance.rs`) from an initial tilt, with optional torque saturation
//! and a push; and the recovery table: the largest initial tilt each law recovers from,
//! by bisection over runs, with a grid check of the monotonicity the bisection assumes.
//!
//! - Pitch angles: the coordinates `twbr trim` frees by default (those the dynamics
//!   depend on), see [`pitch_coordinates`].
//! - Push: a generalized impulse conjugate to a quasi-velocity (default
//!   [`default_push_along`], the top body's pitch rate), see [`crate::closed_loop`].
//! - Recovered: see [`Criteria`].
//! - Sampled loop: with [`Balance::sampled`], the LQR runs as the sampled controller of
//!   [`crate::sampled`] (the PD law stays continuous), in single runs and in the table.

pub mod figure;

use crate::closed_loop::{self, BalanceRun, Criteria, Pitch, Push, Verdict};
use crate::error::{ControlError, Result};
use crate::law::{LqrLaw, PdLaw};
use crate::lqr::LqrDesign;
use crate::sampled::SampledLoop;
use crate::trim::TrimSpec;
use twbr_model::DynModel;
use twbr_sim::plot::symbol;
use twbr_sim::run::Settings;
use twbr_sim::system::Input;
use twbr_sim::SimError;

/// Largest tilt tried by the bisection, rad (below π/2, where the body lies on the ground).
pub const MAX_TILT: f64 = 1.5;
/// The recovery table also runs the tilts k/GRID_CHECK of the largest recovered one,
/// k = 1…GRID_CHECK−1, to check the monotonicity the bisection assumes.
pub const GRID_CHECK: usize = 8;

/// A balance law.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Controller {
    /// The LQR of the design (at the trimmed point).
    Lqr,
    /// The PD law of `examples/balance.rs` on the first pitch angle and the speed.
    Pd,
}

impl Controller {
    /// `LQR` or `PD`, as tables and titles print it.
    pub fn name(self) -> &'static str {
        match self {
            Controller::Lqr => "LQR",
            Controller::Pd => "PD",
        }
    }
}

/// The coordinates the dynamics depend on (the ones `twbr trim` frees by default): the
/// pitch angles to tilt and to judge. An error when there is none (nothing to balance).
pub fn pitch_coordinates(model: &'static dyn DynModel, p: &[f64]) -> Result<Vec<usize>> {
    let spec = TrimSpec::defaults(model, p)?;
    let nq = model.info().coordinates.len();
    let pitch: Vec<usize> = (0..nq).filter(|&i| spec.free[i]).collect();
    if pitch.is_empty() {
        return Err(ControlError::Invalid(format!(
            "model {}: the dynamics depend on no coordinate, so there is nothing to balance",
            model.info().name
        )));
    }
    Ok(pitch)
}

/// The rate of the last pitch angle (the top body), else the last quasi-velocity.
pub fn default_push_along(model: &dyn DynModel, pitch: &[usize]) -> usize {
    let info = model.info();
    pitch
        .iter()
        .rev()
        .find_map(|&i| {
            let name = format!("{}_dot", info.coordinates[i].name);
            info.quasi_velocities.iter().position(|s| s.name == name)
        })
        .unwrap_or(info.quasi_velocities.len() - 1)
}

/// Everything a balance run needs, designed before anything runs.
pub struct Balance {
    /// The nonlinear model.
    pub model: &'static dyn DynModel,
    /// Its parameters.
    pub params: Vec<f64>,
    /// The LQR design at the trimmed point (its point is the target of every law).
    pub design: LqrDesign,
    /// The pitch angles (coordinate indices), see [`pitch_coordinates`].
    pub pitch: Vec<usize>,
    /// Initial coordinates.
    pub q0: Vec<f64>,
    /// Initial quasi-velocities.
    pub qr0: Vec<f64>,
    /// Integrator, output interval and duration.
    pub settings: Settings,
    /// The push, if any.
    pub push: Option<Push>,
    /// Torque saturation of the run, N·m per input.
    pub limit: Option<f64>,
    /// The sampled controller (the LQR only), if the loop is sampled.
    pub sampled: Option<SampledLoop>,
}

impl Balance {
    /// The law `c` with saturation `limit`.
    pub fn law(&self, c: Controller, limit: Option<f64>) -> Result<Box<dyn Input>> {
        Ok(match c {
            Controller::Lqr => Box::new(LqrLaw::new(&self.design, limit)?),
            Controller::Pd => {
                let name = self.model.info().coordinates[self.pitch[0]].name;
                Box::new(PdLaw::new(self.model, name, limit)?)
            }
        })
    }

    /// The pitch angles with their trimmed values, to judge a run by.
    pub fn judge_pitch(&self) -> Pitch {
        Pitch::new(self.model, &self.pitch, &self.design.point.q)
    }

    /// Runs `law` from coordinates `q0` (and the set-up's q̇r0, settings and push).
    pub fn run(&self, law: &dyn Input, q0: &[f64]) -> std::result::Result<BalanceRun, SimError> {
        closed_loop::run(
            self.model,
            &self.params,
            law,
            q0,
            &self.qr0,
            &self.settings,
            self.push,
        )
    }

    /// Runs the sampled LQR loop from coordinates `q0` with saturation `limit`.
    pub fn run_sampled(
        &self,
        sampled: &SampledLoop,
        q0: &[f64],
        limit: Option<f64>,
    ) -> std::result::Result<BalanceRun, SimError> {
        sampled.run(
            self.model,
            &self.params,
            (q0, &self.qr0),
            &self.settings,
            self.push,
            limit,
        )
    }

    /// The initial coordinates with every pitch angle at `tilt`.
    pub fn tilted(&self, tilt: f64) -> Vec<f64> {
        let mut q = self.q0.clone();
        for &i in &self.pitch {
            q[i] = tilt;
        }
        q
    }

    /// The figure title of a run: model, law, saturation, verdict, initial pitch, push.
    pub fn title(&self, c: Controller, run: &BalanceRun, verdict: &Verdict) -> String {
        let info = self.model.info();
        let initial = self
            .pitch
            .iter()
            .map(|&i| format!("{}(0) = {}", symbol(info.coordinates[i].name), self.q0[i]))
            .collect::<Vec<_>>()
            .join(", ");
        let limit = self
            .limit
            .map(|l| format!(" (|τ| ≤ {l} N·m)"))
            .unwrap_or_default();
        let sampled = self
            .sampled
            .as_ref()
            .map(|s| format!(" ({})", s.describe()))
            .unwrap_or_default();
        let title = format!(
            "Balance of {} under {}{sampled}{limit}: {} from {initial}",
            info.name,
            c.name(),
            verdict_short(verdict),
        );
        match self.push {
            Some(pu) => {
                let qv = &info.quasi_velocities[pu.along];
                let unit = if qv.unit == "m/s" { "N·s" } else { "N·m·s" };
                let along = qv
                    .name
                    .strip_suffix("_dot")
                    .map_or(qv.name.to_string(), |c| format!("{} rate", symbol(c)));
                format!(
                    "{title}; push {} {unit} ({along}) at {} s",
                    pu.impulse,
                    run.push_time.unwrap_or(pu.t)
                )
            }
            None => title,
        }
    }
}

/// One word for a verdict (titles and tables).
pub fn verdict_short(v: &Verdict) -> &'static str {
    match v {
        Verdict::Recovered => "recovered",
        Verdict::Fell { .. } => "fell",
        Verdict::NotSettled { .. } => "not settled",
        Verdict::Fault(_) => "fault",
    }
}

/// One row of the recovery table: a law at a saturation.
#[derive(Debug, Clone, PartialEq)]
pub struct RecoveryRow {
    /// The law.
    pub controller: Controller,
    /// Its saturation, N·m per input.
    pub limit: Option<f64>,
    /// The largest tilt recovered, rad (NaN when not even 0 is).
    pub largest: f64,
    /// The smallest tilt not recovered, rad (`None` when even [`MAX_TILT`] is).
    pub smallest_failed: Option<f64>,
    /// Why the last failing run failed (`None` when the grid check failed).
    pub failure: Option<Verdict>,
    /// Runs made for this row.
    pub runs: usize,
    /// The first grid tilt below `largest` that was not recovered, if any.
    pub grid_failure: Option<f64>,
}

/// The recovery table: LQR and PD (the sampled LQR only, when the loop is sampled),
/// without saturation and at `limit`.
#[derive(Debug, Clone)]
pub struct RecoveryTable {
    /// The rows, in the order LQR, PD without saturation, then LQR, PD at the limit.
    pub rows: Vec<RecoveryRow>,
    /// Bracket width at which each bisection stopped, rad.
    pub resolution: f64,
    /// What counted as recovered.
    pub criteria: Criteria,
}

/// Finds the largest initial tilt each law recovers from (bisection to `resolution`
/// over [0, [`MAX_TILT`]]), without saturation and at `limit`, and checks the grid
/// k/[`GRID_CHECK`] below each. Run faults of a bad set-up are [`ControlError::Invalid`].
pub fn recovery_table(b: &Balance, limit: f64, resolution: f64) -> Result<RecoveryTable> {
    let criteria = Criteria::default();
    let pitch = b.judge_pitch();
    let mut rows = Vec::new();
    for lim in [None, Some(limit)] {
        if let Some(s) = &b.sampled {
            let run = |q0: &[f64]| b.run_sampled(s, q0, lim);
            rows.push(recovery_row(
                b,
                Controller::Lqr,
                lim,
                &run,
                &pitch,
                &criteria,
                resolution,
            )?);
            continue;
        }
        for c in [Controller::Lqr, Controller::Pd] {
            let law = b.law(c, lim)?;
            let run = |q0: &[f64]| b.run(law.as_ref(), q0);
            rows.push(recovery_row(
                b, c, lim, &run, &pitch, &criteria, resolution,
            )?);
        }
    }
    Ok(RecoveryTable {
        rows,
        resolution,
        criteria,
    })
}

fn recovery_row(
    b: &Balance,
    controller: Controller,
    limit: Option<f64>,
    run: &dyn Fn(&[f64]) -> std::result::Result<BalanceRun, SimError>,
    pitch: &Pitch,
    criteria: &Criteria,
    resolution: f64,
) -> Result<RecoveryRow> {
    let mut last_fail: Option<Verdict> = None;
    let mut runs = 0usize;
    let mut recovers = |tilt: f64| -> Result<bool> {
        runs += 1;
        let run = run(&b.tilted(tilt)).map_err(|e| ControlError::Invalid(e.to_string()))?;
        let v = closed_loop::judge(&run, pitch, criteria);
        let ok = v == Verdict::Recovered;
        if !ok {
            last_fail = Some(v);
        }
        Ok(ok)
    };
    let (largest, smallest_failed) = closed_loop::max_tilt(&mut recovers, MAX_TILT, resolution)?;
    // The bisection assumes recovery is monotone in the tilt: check a grid below.
    let mut grid_failure = None;
    if largest.is_finite() && largest > 0.0 {
        for k in 1..GRID_CHECK {
            let tilt = largest * k as f64 / GRID_CHECK as f64;
            if !recovers(tilt)? {
                grid_failure = Some(tilt);
                break;
            }
        }
    }
    let failure = if grid_failure.is_some() {
        None
    } else {
        last_fail
    };
    Ok(RecoveryRow {
        controller,
        limit,
        largest,
        smallest_failed,
        failure,
        runs,
        grid_failure,
    })
}

impl RecoveryTable {
    /// The table as Markdown, with a paragraph saying how it was made for `b`.
    pub fn markdown(&self, b: &Balance) -> String {
        let info = b.model.info();
        let c = &self.criteria;
        let mut out = format!(
            "Recovery of {} from an initial tilt of every pitch angle ({}), at rest, t_end = {} s, \
             {}; recovered = within {} rad of the trimmed lean and |pitch rate| ≤ {} rad/s over \
             the last {} s, never at ±π/2, no fault. Bisection to {} rad over [0, {MAX_TILT}] rad.\n\n\
             Check: every tilt k/{GRID_CHECK} of the largest one, k = 1…{}, is recovered too.\n\n\
             | controller | torque limit (N·m per wheel) | largest tilt recovered (rad) | smallest tilt not recovered (rad) | check below | runs |\n\
             |---|---|---|---|---|---|\n",
            info.name,
            b.pitch
                .iter()
                .map(|&i| info.coordinates[i].name)
                .collect::<Vec<_>>()
                .join(", "),
            b.settings.t_end,
            b.settings.method.name(),
            c.angle_tol,
            c.rate_tol,
            c.window,
            self.resolution,
            GRID_CHECK - 1,
        );
        if let Some(s) = &b.sampled {
            out.insert_str(
                out.find("\n\n").expect("the paragraph ends"),
                &format!(" Sampled LQR loop: {}.", s.describe()),
            );
        }
        for r in &self.rows {
            out.push_str(&markdown_row(r));
        }
        out
    }
}

fn markdown_row(r: &RecoveryRow) -> String {
    let hi_text = match (r.smallest_failed, &r.failure) {
        (Some(h), Some(v)) => format!("{h:.4} ({})", verdict_short(v)),
        (Some(h), None) => format!("{h:.4}"),
        (None, _) => format!("none up to {MAX_TILT}"),
    };
    let check = match r.grid_failure {
        Some(t) => format!("fails at {t:.4}"),
        None if r.largest.is_finite() && r.largest > 0.0 => "all recovered".to_string(),
        None => "—".to_string(),
    };
    let largest = if r.largest.is_nan() {
        "none".to_string()
    } else {
        format!("{:.4}", r.largest)
    };
    format!(
        "| {} | {} | {largest} | {hi_text} | {check} | {} |\n",
        r.controller.name(),
        r.limit.map_or("none".to_string(), |l| format!("{l}")),
        r.runs,
    )
}
