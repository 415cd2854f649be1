//! The contact forces of a run (`twbr simulate` on a model with rolling discs): the CSV
//! columns `<wheel>_normal`, `<wheel>_longitudinal`, `<wheel>_lateral`; with `--mu` a
//! warning per episode where a wheel would slip or lift, and with `--stop-on-slip` the
//! run ended at the first one (exit 1).

use super::SimulateArgs;
use crate::error::{CliError, CliResult};
use twbr_model::DynModel;
use twbr_sim::contact::{episodes, series, ContactSeries, Episode};
use twbr_sim::trajectory::Trajectory;

/// `--mu` and `--stop-on-slip`, checked against the model before anything runs.
#[derive(Debug, Clone, Copy)]
pub struct Friction {
    /// μ, when given.
    pub mu: Option<f64>,
    /// End the run at the first slip or lift.
    pub stop: bool,
}

impl Friction {
    /// The flags of `a` for `model`: μ positive and finite, `--stop-on-slip` only with
    /// `--mu`, and both only for a model with contact forces.
    pub fn of(a: &SimulateArgs, model: &dyn DynModel) -> CliResult<Friction> {
        let mu = match &a.mu {
            Some(t) => Some(crate::params::positive(
                "--mu",
                crate::params::parse_number("--mu", t)?,
            )?),
            None => None,
        };
        if a.stop_on_slip && mu.is_none() {
            return Err(CliError::usage(
                "--stop-on-slip needs --mu (the friction coefficient that decides a slip)",
            ));
        }
        if mu.is_some() {
            crate::cmd_contact::require_contact(model)
                .map_err(|e| CliError::usage(format!("--mu: {}", e.message)))?;
        }
        Ok(Friction {
            mu,
            stop: a.stop_on_slip,
        })
    }
}

/// The contact forces along `traj` (None for a model without them, and for a run with
/// locked quasi-velocities, which forces other than the ground's hold: `--mu` is then
/// refused), its slip and lift episodes for μ, and — with `--stop-on-slip` — `traj` and
/// the forces cut after the first episode's first row (returned as the stop).
pub fn along(
    friction: Friction,
    model: &dyn DynModel,
    params: &[f64],
    traj: &mut Trajectory,
    inputs: &dyn Fn(usize) -> Vec<f64>,
    locked: &[usize],
) -> CliResult<(Option<ContactSeries>, Vec<Episode>, Option<Episode>)> {
    if !locked.is_empty() {
        refuse_locked(friction, locked)?;
        return Ok((None, Vec::new(), None));
    }
    let Some(mut s) =
        series(model, params, traj, inputs).map_err(|e| CliError::failure(e.to_string()))?
    else {
        return Ok((None, Vec::new(), None));
    };
    let Some(mu) = friction.mu else {
        return Ok((Some(s), Vec::new(), None));
    };
    let found = episodes(&s, &traj.t, mu);
    let stop = found.first().copied().filter(|_| friction.stop);
    if let Some(e) = stop {
        let keep = e.rows.0 + 1;
        traj.t.truncate(keep);
        traj.states.truncate(keep);
        traj.energy.truncate(keep);
        s.rows.truncate(keep);
        // The stop's own episode is in the error; the others up to it are warned.
        let mut shown: Vec<Episode> = episodes(&s, &traj.t, mu);
        let last = shown.first().copied();
        shown.retain(|x| Some(*x) != last);
        return Ok((Some(s), shown, last));
    }
    Ok((Some(s), found, None))
}

/// `--mu` on a run with locked quasi-velocities: refused before it runs (the locks are
/// forces the contact forces do not include).
pub fn refuse_locked(friction: Friction, locked: &[usize]) -> CliResult {
    if friction.mu.is_some() && !locked.is_empty() {
        return Err(CliError::usage(
            "--mu: this scenario holds quasi-velocities locked, by forces the contact forces \
             do not include; run it without locked ones",
        ));
    }
    Ok(())
}

/// Prints one warning per episode.
pub fn warn(episodes: &[Episode], mu: Option<f64>) {
    for e in episodes {
        eprintln!("twbr: warning: {e} for mu = {}", mu.unwrap_or(f64::NAN));
    }
}

/// The error that ends a run stopped by `--stop-on-slip` (exit 1), after its files are
/// written.
pub fn stopped(e: &Episode) -> CliError {
    CliError::failure(format!(
        "--stop-on-slip: the run ended at t = {} s: {e}",
        (e.span.0 * 1e9).round() / 1e9
    ))
}
