//! The contact forces of a run (`twbr simulate` on a model with rolling discs): the CSV
//! columns `<wheel>_normal`, `<wheel>_longitudinal`, `<wheel>_lateral`; with `--mu` a
//! warning per episode where a wheel would slip or lift and the figure `<stem>-contact.svg`
//! (`.png`) of the forces and the friction use, and with `--stop-on-slip` the run ended at
//! the first one (exit 1).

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

/// Points kept per series of the contact figure.
const MAX_POINTS: usize = 2000;

/// The contact figure of a run (`<stem>-contact.svg`, `.png`, written with `--mu`): the
/// normal forces, the longitudinal and lateral forces and the friction use
/// √(L² + T²)/N of each wheel against t, with μ dashed (a lift, N ≤ 0, at the top).
pub fn figure(
    title: &str,
    forces: &ContactSeries,
    t: &[f64],
    mu: f64,
) -> CliResult<(String, Vec<u8>)> {
    use twbr_plot::{Axis, Figure, Item, Layout, Line, Panel, PanelStyle, Stroke, PALETTE};
    let rows = twbr_plot::thin(t.len(), MAX_POINTS);
    let series = |i: usize, f: &dyn Fn(&twbr_model::WheelForce) -> f64| -> Vec<(f64, f64)> {
        rows.iter()
            .map(|&k| (t[k], f(&forces.rows[k][i])))
            .collect()
    };
    let top = 3.0 * mu;
    let span = (
        t.first().copied().unwrap_or(0.0),
        t.last().copied().unwrap_or(1.0).max(1e-9),
    );
    let panel = |title: &str, label: &str, lines: Vec<Line>, range: (f64, f64)| Panel {
        title: Some(title.to_string()),
        x: Axis::linear("t [s]", span),
        y: Axis::linear(label, range),
        items: lines.into_iter().map(Item::Line).collect(),
        style: PanelStyle::default(),
    };
    let (mut normal, mut tangential, mut friction) = (Vec::new(), Vec::new(), Vec::new());
    for (i, wheel) in forces.wheels.iter().enumerate() {
        let colour = PALETTE[i % PALETTE.len()];
        normal
            .push(Line::new(series(i, &|w| w.normal), Stroke::solid(colour, 2)).named(*wheel, 20));
        tangential.push(
            Line::new(series(i, &|w| w.longitudinal), Stroke::solid(colour, 2))
                .named(format!("{wheel} longitudinal"), 20),
        );
        tangential.push(
            Line::new(series(i, &|w| w.lateral), Stroke::dashed(colour, 2, 6, 4))
                .named(format!("{wheel} lateral"), 20),
        );
        friction.push(
            Line::new(
                series(i, &|w| w.friction_use().min(top)),
                Stroke::solid(colour, 2),
            )
            .named(*wheel, 20),
        );
    }
    friction.push(
        Line::new(
            vec![(span.0, mu), (span.1, mu)],
            Stroke::dashed(twbr_plot::Rgb(0, 0, 0), 1, 6, 4),
        )
        .named(format!("mu = {mu}"), 20),
    );
    let range = |lines: &[Line]| {
        twbr_plot::padded_range(
            lines.iter().flat_map(|l| l.points.iter().map(|p| p.1)),
            0.05,
        )
    };
    let (rn, rt) = (range(&normal), range(&tangential));
    let fig = Figure {
        size: (1000, 1100),
        layout: Layout::Rows(Vec::new()),
        panels: vec![
            panel(&format!("{title}: normal forces"), "N [N]", normal, rn),
            panel(
                "longitudinal (solid) and lateral (dashed) forces",
                "force [N]",
                tangential,
                rt,
            ),
            panel(
                "friction use √(L² + T²)/N (lift at the top)",
                "friction use",
                friction,
                (0.0, top * 1.02),
            ),
        ],
    };
    let svg = fig
        .render_svg()
        .map_err(|e| CliError::failure(format!("contact figure: {e}")))?;
    let png = twbr_plot::svg_to_png(&svg)
        .map_err(|e| CliError::failure(format!("contact figure: {e}")))?;
    Ok((svg, png))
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

/// With μ: the contact figure's files `<dir>/<stem>-contact.svg` and `.png`.
pub fn figure_files(
    dir: &std::path::Path,
    stem: &str,
    title: &str,
    forces: Option<&ContactSeries>,
    t: &[f64],
    mu: Option<f64>,
) -> CliResult<Vec<(std::path::PathBuf, Vec<u8>)>> {
    let (Some(forces), Some(mu)) = (forces, mu) else {
        return Ok(Vec::new());
    };
    let (svg, png) = figure(title, forces, t, mu)?;
    Ok(vec![
        (dir.join(format!("{stem}-contact.svg")), svg.into_bytes()),
        (dir.join(format!("{stem}-contact.png")), png),
    ])
}
