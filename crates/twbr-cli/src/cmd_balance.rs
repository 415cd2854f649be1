//! `twbr simulate balance`: the nonlinear generated model (21), (24) — not its
//! linearization — under the LQR designed at the trimmed operating point (or the PD law
//! of `examples/balance.rs`), from an initial tilt, with optional torque saturation and a
//! push; CSV, plot, and `--find-max-tilt`, the recovery table by bisection over runs.
//!
//! A child module of `cmd_simulate` (it reads the shared `SimulateArgs`); its own flags
//! are [`BalanceFlags`], flattened at the end of `SimulateArgs`.
//!
//! - Operating point: `twbr trim`'s defaults (the coordinates the dynamics depend on —
//!   the pitch angles — and the inputs free, everything else 0). With roll friction the
//!   robot leans forward at it and the motors hold the friction torque.
//! - Initial state: every pitch angle at 0.1 rad, everything else 0 (at rest), then
//!   `--init NAME=VALUE`.
//! - Push (`--push T,IMPULSE`): a generalized impulse conjugate to `--push-along`
//!   (default: the last pitch angle's rate, the top body), see
//!   `twbr_control::closed_loop`.
//! - Recovered: see `twbr_control::closed_loop::Criteria` (defaults: within 0.01 rad of
//!   the trimmed lean and pitch rates under 0.01 rad/s over the last second, never at
//!   ±π/2, no fault).

use super::SimulateArgs;
use crate::cmd_eval::find_model;
use crate::cmd_linearize::control_error;
use crate::cmd_lqr::DesignArgs;
use crate::error::{CliError, CliResult};
use crate::params::{parse_number, ParamSet};
use clap::{Args, ValueEnum};
use std::path::Path;
use twbr_control::closed_loop::{self, BalanceRun, Criteria, Pitch, Push, Verdict};
use twbr_control::law::{LqrLaw, PdLaw};
use twbr_control::lqr::LqrDesign;
use twbr_control::trim::{self, TrimSpec};
use twbr_model::DynModel;
use twbr_sim::run::Settings;
use twbr_sim::system::Input;

/// The scenario name that dispatches here.
pub const SCENARIO: &str = "balance";
/// Default initial tilt of every pitch angle, rad.
pub const DEFAULT_TILT: f64 = 0.1;
/// Default duration, s.
pub const DEFAULT_T_END: f64 = 10.0;
/// Torque limit of the saturated rows of `--find-max-tilt` when `--torque-limit` is not
/// given, N·m per input.
pub const DEFAULT_TABLE_LIMIT: f64 = 5.0;
/// Largest tilt tried by the bisection, rad (below π/2, where the body lies on the ground).
pub const MAX_TILT: f64 = 1.5;
/// The recovery table also runs the tilts k/GRID_CHECK of the largest recovered one,
/// k = 1…GRID_CHECK−1, to check the monotonicity the bisection assumes.
pub const GRID_CHECK: usize = 8;

/// The control law of the balance scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Controller {
    /// LQR at the trimmed point (Q = R = I unless --weights-state/--weights-input).
    Lqr,
    /// The PD law of examples/balance.rs on the first pitch angle and the speed.
    Pd,
}

impl Controller {
    fn name(self) -> &'static str {
        match self {
            Controller::Lqr => "LQR",
            Controller::Pd => "PD",
        }
    }
}

/// Flags of `twbr simulate balance` only.
#[derive(Args, Debug, Default)]
pub struct BalanceFlags {
    /// balance: control law [default: lqr].
    #[arg(long, value_enum)]
    pub controller: Option<Controller>,
    /// balance: saturate every input at ±N·m.
    #[arg(long = "torque-limit", value_name = "N*m", allow_hyphen_values = true)]
    pub torque_limit: Option<String>,
    /// balance: push at time T with a generalized impulse (N·m·s for an angle rate).
    #[arg(long, value_name = "T,IMPULSE", allow_hyphen_values = true)]
    pub push: Option<String>,
    /// balance: the quasi-velocity the push acts along [default: the top body's pitch rate].
    #[arg(long = "push-along", value_name = "NAME")]
    pub push_along: Option<String>,
    /// balance: print the recovery table (largest initial tilt recovered, LQR and PD, with
    /// and without --torque-limit [default 5 N·m]) found by bisection over runs.
    #[arg(long = "find-max-tilt")]
    pub find_max_tilt: bool,
    /// balance: bracket width at which the bisection stops, rad [default: 0.001].
    #[arg(
        long = "tilt-resolution",
        value_name = "RAD",
        allow_hyphen_values = true
    )]
    pub tilt_resolution: Option<String>,
    #[command(flatten)]
    pub design: DesignArgs,
}

/// Refuses balance-only flags on another scenario.
pub fn reject_flags(f: &BalanceFlags) -> CliResult {
    let given = [
        ("--controller", f.controller.is_some()),
        ("--torque-limit", f.torque_limit.is_some()),
        ("--push", f.push.is_some()),
        ("--push-along", f.push_along.is_some()),
        ("--find-max-tilt", f.find_max_tilt),
        ("--tilt-resolution", f.tilt_resolution.is_some()),
        ("--weights-state", !f.design.weights_state.is_empty()),
        ("--weights-input", !f.design.weights_input.is_empty()),
        ("--keep", !f.design.keep.is_empty()),
    ];
    match given.iter().find(|(_, g)| *g) {
        Some((flag, _)) => Err(CliError::usage(format!(
            "{flag} applies to the balance scenario only"
        ))),
        None => Ok(()),
    }
}

fn number(flag: &str, text: Option<&str>, default: f64) -> CliResult<f64> {
    text.map_or(Ok(default), |t| parse_number(flag, t))
}

fn positive(flag: &str, v: f64) -> CliResult<f64> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::usage(format!("{flag} must be positive, got {v}")))
    }
}

fn settings(a: &SimulateArgs) -> CliResult<Settings> {
    let dt = positive("--dt", number("--dt", a.dt.as_deref(), 1e-3)?)?;
    let t_end = positive(
        "--t-end",
        number("--t-end", a.t_end.as_deref(), DEFAULT_T_END)?,
    )?;
    let method = super::method(a)?;
    let s = Settings { method, dt, t_end };
    twbr_sim::run::check_settings(&s).map_err(|e| CliError::usage(e.to_string()))?;
    Ok(s)
}

/// Everything a balance run needs, parsed and designed before anything runs.
struct Setup {
    model: &'static dyn DynModel,
    params: ParamSet,
    design: LqrDesign,
    pitch: Vec<usize>,
    q0: Vec<f64>,
    qr0: Vec<f64>,
    settings: Settings,
    push: Option<Push>,
    limit: Option<f64>,
}

impl Setup {
    fn law(&self, c: Controller, limit: Option<f64>) -> CliResult<Box<dyn Input>> {
        Ok(match c {
            Controller::Lqr => Box::new(LqrLaw::new(&self.design, limit).map_err(control_error)?),
            Controller::Pd => {
                let name = self.model.info().coordinates[self.pitch[0]].name;
                Box::new(PdLaw::new(self.model, name, limit).map_err(control_error)?)
            }
        })
    }

    fn judge_pitch(&self) -> Pitch {
        Pitch::new(self.model, &self.pitch, &self.design.point.q)
    }

    fn run(&self, law: &dyn Input, q0: &[f64]) -> CliResult<BalanceRun> {
        closed_loop::run(
            self.model,
            self.params.values(),
            law,
            q0,
            &self.qr0,
            &self.settings,
            self.push,
        )
        .map_err(|e| CliError::usage(e.to_string()))
    }

    fn tilted(&self, tilt: f64) -> Vec<f64> {
        let mut q = self.q0.clone();
        for &i in &self.pitch {
            q[i] = tilt;
        }
        q
    }
}

fn setup(a: &SimulateArgs) -> CliResult<Setup> {
    for (flag, given) in [
        ("--compare", a.compare),
        ("--source", a.source.is_some()),
        ("--torque", a.torque.is_some()),
    ] {
        if given {
            return Err(CliError::usage(format!(
                "{flag} does not apply to the balance scenario (the controller sets the torques)"
            )));
        }
    }
    let f = &a.balance;
    let model = find_model(a.model.as_deref().unwrap_or("flexible_twbr"))?;
    let info = model.info();
    if info.inputs.is_empty() {
        return Err(CliError::usage(format!(
            "model {} has no inputs: nothing to balance with",
            info.name
        )));
    }
    let params = ParamSet::from_flags(info, a.params.as_deref(), &a.set)?;
    let settings = settings(a)?;
    let limit = match &f.torque_limit {
        Some(t) => Some(positive(
            "--torque-limit",
            parse_number("--torque-limit", t)?,
        )?),
        None => None,
    };
    let p = params.values();
    let spec = TrimSpec::defaults(model, p).map_err(control_error)?;
    let (nq, nk, _, _) = info.sizes();
    let pitch: Vec<usize> = (0..nq).filter(|&i| spec.free[i]).collect();
    if pitch.is_empty() {
        return Err(CliError::usage(format!(
            "model {}: the dynamics depend on no coordinate, so there is nothing to balance",
            info.name
        )));
    }
    let t = trim::trim(model, p, &spec, Default::default())
        .map_err(|e| CliError::failure(format!("trim of the upright point: {e}")))?;
    let design = f.design.design(model, p, &t.point)?;
    let mut q0 = vec![0.0; nq];
    for &i in &pitch {
        q0[i] = DEFAULT_TILT;
    }
    let mut qr0 = vec![0.0; nk];
    for assignment in &a.init {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| CliError::usage(format!("--init {assignment}: expected NAME=VALUE")))?;
        let name = name.trim();
        let v = parse_number(&format!("--init {name}"), value)?;
        if let Some(i) = info.coordinates.iter().position(|s| s.name == name) {
            q0[i] = v;
        } else if let Some(i) = info.quasi_velocities.iter().position(|s| s.name == name) {
            qr0[i] = v;
        } else {
            return Err(CliError::usage(format!(
                "--init: unknown state name '{name}'; valid names: {}",
                twbr_control::design::state_names(model).join(", ")
            )));
        }
    }
    let push = match &f.push {
        None => {
            if f.push_along.is_some() {
                return Err(CliError::usage("--push-along needs --push T,IMPULSE"));
            }
            None
        }
        Some(text) => {
            let (t, j) = text
                .split_once(',')
                .ok_or_else(|| CliError::usage(format!("--push {text}: expected T,IMPULSE")))?;
            let t = parse_number("--push (time)", t)?;
            let impulse = parse_number("--push (impulse)", j)?;
            if !(t > 0.0 && t < settings.t_end) {
                return Err(CliError::usage(format!(
                    "--push time {t} must be inside the run, 0 < t < {} s",
                    settings.t_end
                )));
            }
            let along = match &f.push_along {
                Some(n) => info
                    .quasi_velocities
                    .iter()
                    .position(|s| s.name == n.trim())
                    .ok_or_else(|| {
                        CliError::usage(format!(
                            "--push-along {n}: not a quasi-velocity of model {}; valid names: {}",
                            info.name,
                            info.quasi_velocities
                                .iter()
                                .map(|s| s.name)
                                .collect::<Vec<_>>()
                                .join(", ")
                        ))
                    })?,
                None => default_push_along(model, &pitch),
            };
            Some(Push { t, impulse, along })
        }
    };
    Ok(Setup {
        model,
        params,
        design,
        pitch,
        q0,
        qr0,
        settings,
        push,
        limit,
    })
}

/// The rate of the last pitch angle (the top body), else the last quasi-velocity.
fn default_push_along(model: &dyn DynModel, pitch: &[usize]) -> usize {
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

fn csv(run: &BalanceRun) -> String {
    let base = twbr_sim::csv::render(&run.traj);
    let mut buf = ryu::Buffer::new();
    let mut out = String::with_capacity(base.len() + run.inputs.len() * 48);
    let mut lines = base.lines();
    out.push_str(lines.next().unwrap_or(""));
    for s in run.traj.info.inputs {
        out.push(',');
        out.push_str(s.name);
    }
    out.push('\n');
    for (line, u) in lines.zip(&run.inputs) {
        out.push_str(line);
        for v in u {
            out.push(',');
            out.push_str(buf.format(*v));
        }
        out.push('\n');
    }
    out
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

fn fmt_list(v: &[f64]) -> String {
    v.iter()
        .map(|x| format!("{x:.5}"))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs `twbr simulate balance`.
pub fn run(a: SimulateArgs) -> CliResult {
    let s = setup(&a)?;
    let controller = a.balance.controller.unwrap_or(Controller::Lqr);
    if a.balance.find_max_tilt {
        return recovery_table(&a, &s);
    }
    twbr_sim::output::prepare_dir(&a.out).map_err(|e| CliError::usage(format!("--out: {e}")))?;
    let law = s.law(controller, s.limit)?;
    let run = s.run(law.as_ref(), &s.q0)?;
    if let Some(f) = &run.fault {
        return Err(CliError::failure(f.to_string()));
    }
    let verdict = closed_loop::judge(&run, &s.judge_pitch(), &Criteria::default());
    let info = s.model.info();
    let title = format!(
        "Balance of {} under {}{}: {} from {}",
        info.name,
        controller.name(),
        s.limit
            .map(|l| format!(" (|τ| ≤ {l} N·m)"))
            .unwrap_or_default(),
        verdict_short(&verdict),
        s.pitch
            .iter()
            .map(|&i| format!(
                "{}(0) = {}",
                twbr_sim::plot::symbol(info.coordinates[i].name),
                s.q0[i]
            ))
            .collect::<Vec<_>>()
            .join(", ")
    );
    let title = match s.push {
        Some(pu) => {
            let qv = &info.quasi_velocities[pu.along];
            let unit = if qv.unit == "m/s" { "N·s" } else { "N·m·s" };
            let along = qv
                .name
                .strip_suffix("_dot")
                .map_or(qv.name.to_string(), |c| {
                    format!("{} rate", twbr_sim::plot::symbol(c))
                });
            format!(
                "{title}; push {} {unit} ({along}) at {} s",
                pu.impulse,
                run.push_time.unwrap_or(pu.t)
            )
        }
        None => title,
    };
    let targets: Vec<(usize, f64)> = s.pitch.iter().map(|&i| (i, s.design.point.q[i])).collect();
    let svg = plot::render_svg(&title, &run, &targets, s.limit).map_err(CliError::failure)?;
    let png = twbr_sim::plot::svg_to_png(&svg).map_err(|e| CliError::failure(e.to_string()))?;
    let files = vec![
        (a.out.join("balance.svg"), svg.into_bytes()),
        (a.out.join("balance.png"), png),
        (a.out.join("balance.csv"), csv(&run).into_bytes()),
    ];
    twbr_sim::output::write_files(&files).map_err(|e| CliError::failure(e.to_string()))?;
    if !a.quiet {
        let trimmed: Vec<f64> = s.pitch.iter().map(|&i| s.design.point.q[i]).collect();
        crate::output::print(&format!(
            "balance ({}, {}, {}, {} rows, t = 0…{} s): {verdict}; trimmed pitch [{}] rad, \
             torques [{}] N·m; wrote {}\n",
            info.name,
            controller.name(),
            s.settings.method.name(),
            run.traj.t.len(),
            (run.traj.t.last().copied().unwrap_or(0.0) * 1e9).round() / 1e9,
            fmt_list(&trimmed),
            fmt_list(&s.design.point.u),
            files
                .iter()
                .map(|(p, _)| display(p))
                .collect::<Vec<_>>()
                .join(", ")
        ))?;
    }
    Ok(())
}

fn verdict_short(v: &Verdict) -> &'static str {
    match v {
        Verdict::Recovered => "recovered",
        Verdict::Fell { .. } => "fell",
        Verdict::NotSettled { .. } => "not settled",
        Verdict::Fault(_) => "fault",
    }
}

/// `--find-max-tilt`: the markdown recovery table on stdout.
fn recovery_table(a: &SimulateArgs, s: &Setup) -> CliResult {
    if a.balance.controller.is_some() || a.balance.push.is_some() {
        // The table compares the laws itself; a push would be applied in every run.
        if a.balance.controller.is_some() {
            return Err(CliError::usage(
                "--find-max-tilt compares LQR and PD itself; do not give --controller",
            ));
        }
    }
    let resolution = positive(
        "--tilt-resolution",
        number(
            "--tilt-resolution",
            a.balance.tilt_resolution.as_deref(),
            1e-3,
        )?,
    )?;
    let limit = s.limit.unwrap_or(DEFAULT_TABLE_LIMIT);
    let criteria = Criteria::default();
    let pitch = s.judge_pitch();
    let info = s.model.info();
    let mut rows = Vec::new();
    for lim in [None, Some(limit)] {
        for c in [Controller::Lqr, Controller::Pd] {
            let law = s.law(c, lim)?;
            let mut last_fail: Option<Verdict> = None;
            let mut runs = 0usize;
            let mut recovers = |tilt: f64| -> twbr_control::Result<bool> {
                runs += 1;
                let run = s
                    .run(law.as_ref(), &s.tilted(tilt))
                    .map_err(|e| twbr_control::ControlError::Invalid(e.message))?;
                let v = closed_loop::judge(&run, &pitch, &criteria);
                let ok = v == Verdict::Recovered;
                if !ok {
                    last_fail = Some(v);
                }
                Ok(ok)
            };
            let (lo, hi) = closed_loop::max_tilt(&mut recovers, MAX_TILT, resolution)
                .map_err(control_error)?;
            // The bisection assumes recovery is monotone in the tilt: check a grid below.
            let mut grid_fail = None;
            if lo.is_finite() && lo > 0.0 {
                for k in 1..GRID_CHECK {
                    let tilt = lo * k as f64 / GRID_CHECK as f64;
                    if !recovers(tilt).map_err(control_error)? {
                        grid_fail = Some(tilt);
                        break;
                    }
                }
            }
            let fail = if grid_fail.is_some() {
                None
            } else {
                last_fail.clone()
            };
            rows.push((c, lim, lo, hi, fail, runs, grid_fail));
        }
    }
    let mut out = format!(
        "Recovery of {} from an initial tilt of every pitch angle ({}), at rest, t_end = {} s, \
         {}; recovered = within {} rad of the trimmed lean and |pitch rate| ≤ {} rad/s over \
         the last {} s, never at ±π/2, no fault. Bisection to {resolution} rad over [0, {MAX_TILT}] rad.\n\n\
         Check: every tilt k/{GRID_CHECK} of the largest one, k = 1…{}, is recovered too.\n\n\
         | controller | torque limit (N·m per wheel) | largest tilt recovered (rad) | smallest tilt not recovered (rad) | check below | runs |\n\
         |---|---|---|---|---|---|\n",
        info.name,
        s.pitch
            .iter()
            .map(|&i| info.coordinates[i].name)
            .collect::<Vec<_>>()
            .join(", "),
        s.settings.t_end,
        s.settings.method.name(),
        criteria.angle_tol,
        criteria.rate_tol,
        criteria.window,
        GRID_CHECK - 1,
    );
    for (c, lim, lo, hi, fail, runs, grid_fail) in rows {
        let hi_text = match (hi, &fail) {
            (Some(h), Some(v)) => format!("{h:.4} ({})", verdict_short(v)),
            (Some(h), None) => format!("{h:.4}"),
            (None, _) => format!("none up to {MAX_TILT}"),
        };
        let check = match grid_fail {
            Some(t) => format!("fails at {t:.4}"),
            None if lo.is_finite() && lo > 0.0 => "all recovered".to_string(),
            None => "—".to_string(),
        };
        out.push_str(&format!(
            "| {} | {} | {} | {hi_text} | {check} | {runs} |\n",
            c.name(),
            lim.map_or("none".to_string(), |l| format!("{l}")),
            if lo.is_nan() {
                "none".to_string()
            } else {
                format!("{lo:.4}")
            },
        ));
    }
    crate::output::print(&out)
}

/// The balance figure: pitch angles (with their trimmed values) above, inputs below.
mod plot {
    use super::BalanceRun;
    use twbr_plot::{Axis, Figure, Item, Layout, Line, Panel, PanelStyle, Rgb, Stroke, PALETTE};

    const MAX_POINTS: usize = 2000;

    fn thin(t: &[f64], v: impl Fn(usize) -> f64) -> Vec<(f64, f64)> {
        twbr_plot::thin(t.len(), MAX_POINTS)
            .into_iter()
            .map(|i| (t[i], v(i)))
            .collect()
    }

    type Series = Vec<(String, Vec<(f64, f64)>)>;

    /// One panel: curves against t, dashed horizontal references, the push time.
    struct PanelSpec<'a> {
        caption: Option<&'a str>,
        y_label: &'a str,
        series: Series,
        references: Vec<(f64, String)>,
        /// Draw the second and later curves dashed (equal curves stay visible).
        dash_later: bool,
    }

    fn panel(spec: PanelSpec<'_>, t_end: f64, push: Option<f64>) -> Panel {
        let PanelSpec {
            caption,
            y_label,
            series,
            references,
            dash_later,
        } = spec;
        let (y0, y1) = twbr_plot::padded_range(
            series
                .iter()
                .flat_map(|(_, p)| p.iter().map(|q| q.1))
                .chain(references.iter().map(|r| r.0)),
            0.08,
        );
        let mut items = Vec::new();
        for (k, (label, pts)) in series.into_iter().enumerate() {
            let colour = PALETTE[k % 4];
            // Later series dashed, so that equal curves (τl = τr) stay visible.
            let line = if dash_later && k > 0 {
                Line::new(pts, Stroke::dashed(colour, 2, 9, 6)).named(label, 10)
            } else {
                Line::new(pts, Stroke::solid(colour, 2)).named(label, 24)
            };
            items.push(Item::Line(line));
        }
        if let Some(tp) = push {
            let grey = Rgb(60, 60, 60);
            let line = Line::new(vec![(tp, y0), (tp, y1)], Stroke::dashed(grey, 1, 2, 3));
            items.push(Item::Line(line.named("push", 6)));
        }
        for (value, label) in references {
            let grey = Rgb(110, 110, 110);
            let line = Line::new(
                vec![(0.0, value), (t_end, value)],
                Stroke::dashed(grey, 1, 4, 4),
            );
            let line = if label.is_empty() {
                line
            } else {
                line.named(label, 10)
            };
            items.push(Item::Line(line));
        }
        Panel {
            title: caption.map(str::to_string),
            x: Axis::linear("t (s)", (0.0, t_end.max(1e-9))),
            y: Axis::linear(y_label, (y0, y1)),
            items,
            style: PanelStyle {
                title_size: 18,
                margin: 15,
                x_label_area: 40,
                tick_size: 15,
                axis_label_size: 16,
                legend_size: 14,
                ..PanelStyle::default()
            },
        }
    }

    /// The figure as SVG text.
    pub fn render_svg(
        title: &str,
        run: &BalanceRun,
        targets: &[(usize, f64)],
        limit: Option<f64>,
    ) -> Result<String, String> {
        let traj = &run.traj;
        let info = traj.info;
        let t_end = traj.t.last().copied().unwrap_or(1.0);
        let angles: Series = targets
            .iter()
            .map(|&(i, _)| {
                (
                    twbr_sim::plot::symbol(info.coordinates[i].name),
                    thin(&traj.t, |k| traj.states[k][i]),
                )
            })
            .collect();
        let angle_refs: Vec<(f64, String)> = targets
            .iter()
            .map(|&(i, v)| {
                (
                    v,
                    format!(
                        "trimmed {} = {v:.4}",
                        twbr_sim::plot::symbol(info.coordinates[i].name)
                    ),
                )
            })
            .collect();
        let torques: Series = info
            .inputs
            .iter()
            .enumerate()
            .map(|(j, s)| {
                (
                    s.name.replace("tau_", "τ"),
                    thin(&traj.t, |k| run.inputs[k][j]),
                )
            })
            .collect();
        let torque_refs: Vec<(f64, String)> = limit
            .map(|l| vec![(l, format!("±{l} N·m limit")), (-l, String::new())])
            .unwrap_or_default();
        let top = PanelSpec {
            caption: Some(title),
            y_label: "pitch angle (rad)",
            series: angles,
            references: angle_refs,
            dash_later: false,
        };
        let bottom = PanelSpec {
            caption: None,
            y_label: "input (N·m)",
            series: torques,
            references: torque_refs,
            dash_later: true,
        };
        let figure = Figure {
            size: (1000, 800),
            layout: Layout::Rows(vec![440]),
            panels: vec![
                panel(top, t_end, run.push_time),
                panel(bottom, t_end, run.push_time),
            ],
        };
        figure.render_svg().map_err(|e| e.to_string())
    }
}
