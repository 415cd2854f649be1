//! `twbr simulate`: run one of the paper's simulations (Figs. 3–5), or any
//! model from rest (`twbr simulate --model NAME`), and write its CSV and plots
//! (see crates/twbr-sim).

use crate::args::{find_model, Source};
use crate::error::{sim_error, CliError, CliResult};
use crate::params::{number, parse_number, parse_vector, positive, ParamSet};
use clap::{Args, ValueEnum};
use std::io::IsTerminal;
use std::path::{Path, PathBuf};
use std::sync::Arc;
use twbr_audit::claims::Claims;
use twbr_audit::ClaimedModel;
use twbr_model::DynModel;
use twbr_sim::integrate::dopri5::Tolerances;
use twbr_sim::progress::Progress;
use twbr_sim::run::{check_settings, simulate_partial, Method, Settings};
use twbr_sim::scenario::{Scenario, ScenarioKind};
use twbr_sim::schedule::{Hold, InputSchedule};
use twbr_sim::system::{ConstantTorque, Input};
use twbr_sim::trajectory::Trajectory;
use twbr_sim::SimError;

mod balance;
mod contact;

/// Default tolerances of dopri5 and sdirk4 (twbr-sim's, shared with the Python package).
pub use twbr_sim::run::{DEFAULT_TOL, DEFAULT_TOL_SDIRK4};

/// The integrator.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum MethodArg {
    /// Classical fixed-step Runge–Kutta 4 with step --dt (the paper's method).
    Rk4,
    /// Adaptive Dormand–Prince 5(4) with --rtol/--atol; --dt is the output interval.
    Dopri5,
    /// Implicit, L-stable SDIRK 4(3) for stiff models (stiff springs on light
    /// bodies), with --rtol/--atol [default: 1e-8]; --dt is the output interval.
    Sdirk4,
}

/// How `--inputs` is held between its rows.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum HoldArg {
    /// Piecewise constant (zero-order hold): each row until the next; with rk4 every
    /// stage of a step takes the step's value.
    Zoh,
    /// Linear interpolation between rows.
    Linear,
}

/// Arguments of `twbr simulate`.
#[derive(Args, Debug)]
pub struct SimulateArgs {
    /// Scenario: flexibility (Fig. 3), fall (Fig. 4), yaw (Fig. 5) or balance
    /// (closed loop); none: run --model from q = 0, q̇r = 0 (plus --init) with
    /// constant --torque or the schedule --inputs.
    #[arg(value_name = "flexibility|fall|yaw|balance")]
    scenario: Option<String>,
    /// Generated model to simulate (see `twbr models`) [default: flexible_twbr];
    /// a scenario needs the paper's names (theta_b1, theta_b2, alpha, …).
    #[arg(long, value_name = "NAME")]
    model: Option<String>,
    /// Equations to integrate: derived (default) or the paper's appendix as printed.
    #[arg(long, value_enum)]
    source: Option<Source>,
    /// Printed equations from this claims file instead of the paper's (for
    /// --source paper, which it implies, and --compare); the model is the file's.
    #[arg(long, value_name = "FILE.toml")]
    claims: Option<String>,
    /// Integrator.
    #[arg(long, value_enum, default_value_t = MethodArg::Dopri5)]
    method: MethodArg,
    /// Output interval in s (and the step of rk4) [default: 0.001].
    #[arg(long, value_name = "S", allow_hyphen_values = true)]
    dt: Option<String>,
    /// Relative tolerance of dopri5 [default: 1e-12] and sdirk4 [default: 1e-8].
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    rtol: Option<String>,
    /// Absolute tolerance of dopri5 [default: 1e-12] and sdirk4 [default: 1e-8].
    #[arg(long, value_name = "X", allow_hyphen_values = true)]
    atol: Option<String>,
    /// Duration in s [default: 5 for flexibility, 10 for fall and yaw].
    #[arg(long = "t-end", value_name = "S", allow_hyphen_values = true)]
    t_end: Option<String>,
    /// JSON file with any subset of the parameters, e.g. {"k": 30}.
    #[arg(long, value_name = "FILE.json")]
    params: Option<String>,
    /// Override one parameter (repeatable), applied after --params.
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    set: Vec<String>,
    /// Override one initial coordinate or quasi-velocity (repeatable), e.g. theta_b2=0.3.
    #[arg(long = "init", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    init: Vec<String>,
    /// Constant inputs u, one per input of the model in its order (tau_l,tau_r
    /// for the robots) [default: the scenario's, or 0].
    #[arg(long, value_name = "U1,U2,…", allow_hyphen_values = true)]
    torque: Option<String>,
    /// Inputs u(t) from a CSV file: a header `t` and the model's input names (any
    /// order), then one row per time, held by --hold; the last row holds to --t-end.
    #[arg(long, value_name = "FILE.csv")]
    inputs: Option<PathBuf>,
    /// How --inputs is held between its rows.
    #[arg(long, value_enum, default_value_t = HoldArg::Zoh)]
    hold: HoldArg,
    /// Columns to plot, comma-separated: coordinates, quasi-velocities, energy
    /// [default: the scenario's; without a scenario, the coordinates that move].
    #[arg(long, value_name = "NAME,NAME,…")]
    plot: Option<String>,
    /// Run both the derived and the paper's equations; overlay them in one plot
    /// and write <scenario>.csv (derived) and <scenario>-paper.csv (flexible_twbr only).
    #[arg(long)]
    compare: bool,
    /// Also write the 3-D animation of the run, <scenario>.html, next to the CSV
    /// (see `twbr animate`).
    #[arg(long)]
    animate: bool,
    /// Output directory (created if missing).
    #[arg(long, value_name = "DIR", default_value = "out")]
    out: PathBuf,
    /// No progress bar and no summary.
    #[arg(long)]
    quiet: bool,
    /// Friction coefficient μ of the ground: warn once per episode where a rolling disc
    /// would slip (√(long² + lat²) > μ·normal) or lift (normal < 0).
    #[arg(long, value_name = "MU", allow_hyphen_values = true)]
    mu: Option<String>,
    /// With --mu: end the run at the first slip or lift (its files written up to there),
    /// exit code 1.
    #[arg(long = "stop-on-slip")]
    stop_on_slip: bool,
    /// Flags of the balance scenario (balance.rs), boxed to keep the args small.
    #[command(flatten)]
    balance: Box<balance::BalanceFlags>,
}

/// The scenario named on the command line, or the free run of the model.
fn scenario_of(a: &SimulateArgs, info: &'static twbr_model::ModelInfo) -> CliResult<Scenario> {
    let Some(name) = a.scenario.as_deref() else {
        return Ok(Scenario::free(info));
    };
    let kind: ScenarioKind = name.parse().map_err(|e: SimError| {
        if twbr_model::model(name).is_some() {
            CliError::usage(format!(
                "{e}; to run model {name} from rest, give --model {name}"
            ))
        } else {
            sim_error(e)
        }
    })?;
    Scenario::new(kind, info).map_err(sim_error)
}

/// `--inputs FILE --hold H`: the input schedule, read and checked before anything runs.
fn schedule_of(
    a: &SimulateArgs,
    info: &'static twbr_model::ModelInfo,
) -> CliResult<Option<InputSchedule>> {
    let Some(path) = &a.inputs else {
        if a.hold != HoldArg::Zoh {
            return Err(CliError::usage("--hold applies to --inputs only"));
        }
        return Ok(None);
    };
    if a.torque.is_some() {
        return Err(CliError::usage(
            "--inputs and --torque both give the inputs; give one of them",
        ));
    }
    if info.inputs.is_empty() {
        return Err(CliError::usage(format!(
            "--inputs: model {} has no inputs",
            info.name
        )));
    }
    let file = display(path);
    let text = std::fs::read_to_string(path)
        .map_err(|e| CliError::usage(format!("--inputs {file}: cannot read: {e}")))?;
    let names: Vec<&str> = info.inputs.iter().map(|s| s.name).collect();
    let hold = match a.hold {
        HoldArg::Zoh => Hold::Zoh,
        HoldArg::Linear => Hold::Linear,
    };
    InputSchedule::parse(&text, &file, &names, hold)
        .map(Some)
        .map_err(|e| CliError::usage(format!("--inputs {e}")))
}

/// Parses the flags into a scenario and settings, before anything runs.
fn configure(
    a: &SimulateArgs,
    info: &'static twbr_model::ModelInfo,
) -> CliResult<(Scenario, Settings)> {
    let mut scenario = scenario_of(a, info)?;
    for assignment in &a.init {
        let (name, value) = assignment
            .split_once('=')
            .ok_or_else(|| CliError::usage(format!("--init {assignment}: expected NAME=VALUE")))?;
        let name = name.trim();
        let value = parse_number(&format!("--init {name}"), value)?;
        scenario
            .set_initial(name, value)
            .map_err(|e| CliError::usage(format!("--init: {e}")))?;
    }
    if let Some(t) = &a.torque {
        if info.inputs.is_empty() {
            return Err(CliError::usage(format!(
                "--torque: model {} has no inputs",
                info.name
            )));
        }
        let names: Vec<&str> = info.inputs.iter().map(|s| s.name).collect();
        scenario.torque = parse_vector("--torque", t, &names)?;
    }
    if let Some(p) = &a.plot {
        let names: Vec<&str> = p.split(',').map(str::trim).collect();
        scenario
            .set_plot_columns(&names)
            .map_err(|e| CliError::usage(format!("--plot: {e}")))?;
    }
    let dt = positive("--dt", number("--dt", a.dt.as_deref(), scenario.dt)?)?;
    let t_end = number("--t-end", a.t_end.as_deref(), scenario.t_end)?;
    if t_end < 0.0 {
        return Err(CliError::usage(format!(
            "--t-end must not be negative, got {t_end}"
        )));
    }
    let method = method(a)?;
    let settings = Settings { method, dt, t_end };
    check_settings(&settings).map_err(sim_error)?;
    Ok((scenario, settings))
}

/// The integrator and its tolerances from `--method`, `--rtol` and `--atol` (shared by the
/// scenarios, the free run and `simulate balance`).
pub(crate) fn method(a: &SimulateArgs) -> CliResult<Method> {
    Ok(match a.method {
        MethodArg::Rk4 => {
            if a.rtol.is_some() || a.atol.is_some() {
                return Err(CliError::usage(
                    "--rtol and --atol apply to --method dopri5 and sdirk4 only; rk4 takes --dt",
                ));
            }
            Method::Rk4
        }
        MethodArg::Dopri5 => Method::Dopri5(Tolerances {
            rtol: positive("--rtol", number("--rtol", a.rtol.as_deref(), DEFAULT_TOL)?)?,
            atol: positive("--atol", number("--atol", a.atol.as_deref(), DEFAULT_TOL)?)?,
            ..Tolerances::default()
        }),
        MethodArg::Sdirk4 => Method::Sdirk4(Tolerances {
            rtol: positive(
                "--rtol",
                number("--rtol", a.rtol.as_deref(), DEFAULT_TOL_SDIRK4)?,
            )?,
            atol: positive(
                "--atol",
                number("--atol", a.atol.as_deref(), DEFAULT_TOL_SDIRK4)?,
            )?,
            ..Tolerances::default()
        }),
    })
}

fn display(p: &Path) -> String {
    p.display().to_string()
}

/// `--claims FILE`: the claims file, checked against `--model` and `--source`.
fn claims_of(a: &SimulateArgs) -> CliResult<Option<Arc<Claims>>> {
    match (&a.claims, a.source) {
        (Some(_), Some(Source::Derived)) => Err(CliError::usage(
            "--claims gives printed equations; it does not go with --source derived",
        )),
        (Some(path), _) => {
            let c = Claims::load(path, None).map_err(|e| CliError::usage(e.to_string()))?;
            let claimed = c.model.info().name;
            if let Some(m) = a.model.as_deref().filter(|m| *m != claimed) {
                return Err(CliError::usage(format!(
                    "--model {m}: the claims file is for model {claimed}"
                )));
            }
            Ok(Some(Arc::new(c)))
        }
        (None, _) => Ok(None),
    }
}

/// Printed equations, when asked for: the claims file's, or the paper's appendix (for
/// the paper's model only).
fn printed_equations(
    a: &SimulateArgs,
    claims: Option<Arc<Claims>>,
    model: &'static dyn DynModel,
) -> CliResult<Option<ClaimedModel>> {
    let printed = match (claims, a.compare, a.source) {
        (Some(c), _, _) => ClaimedModel::new(c, "claims").map_err(CliError::usage)?,
        (None, true, _) | (None, false, Some(Source::Paper)) => ClaimedModel::paper(model)
            .map_err(|e| CliError::usage(format!("--source paper / --compare: {e}")))?,
        _ => return Ok(None),
    };
    if !a.quiet && a.claims.is_some() && !printed.claims_s() {
        eprintln!(
            "twbr: note: {} has no [S]; q̇ = Sᵀq̇r uses the derived velocity map of {}",
            printed.claims().path,
            model.info().name
        );
    }
    Ok(Some(printed))
}

/// Runs each source (the derived model, printed equations, or both for `--compare`) on
/// the scenario. The first run must finish; a later one that stops at a fault is kept up
/// to the fault (a finding, drawn in the plot) and its stale CSV removed, with a warning.
fn run_sources(
    a: &SimulateArgs,
    sources: &[&dyn DynModel],
    params: &[f64],
    scenario: &Scenario,
    settings: &Settings,
    input: &dyn Input,
) -> CliResult<(Vec<Trajectory>, Vec<String>)> {
    let show_progress = !a.quiet && std::io::stdout().is_terminal();
    let mut trajs: Vec<Trajectory> = Vec::new();
    let mut warnings = Vec::new();
    for (i, source) in sources.iter().enumerate() {
        let mut progress = Progress::new(
            show_progress,
            format!("{} ({})", scenario.name(), source.label()),
        );
        let outcome = simulate_partial(*source, params, scenario, input, settings, &mut |k, n| {
            progress.update(k, n)
        });
        progress.finish();
        let outcome = outcome.map_err(sim_error)?;
        if let Some(fault) = outcome.fault {
            if i == 0 {
                return Err(sim_error(fault));
            }
            let stale = a.out.join(twbr_sim::csv_name(scenario, i, &outcome.traj));
            if stale.exists() {
                std::fs::remove_file(&stale).map_err(|e| {
                    CliError::failure(format!(
                        "{}: cannot remove stale file: {e}",
                        display(&stale)
                    ))
                })?;
            }
            warnings.push(format!(
                "warning: {fault}; {} not written, the plot shows the {} run up to the fault",
                display(&stale),
                source.label()
            ));
        }
        trajs.push(outcome.traj);
    }
    Ok((trajs, warnings))
}

/// The animation page of a run next to its CSV (`--animate`).
pub(crate) fn page(
    model: &dyn DynModel,
    params: &[f64],
    csv: &Path,
    text: &str,
) -> CliResult<(PathBuf, Vec<u8>)> {
    let scene = crate::cmd_animate::scene(
        model,
        params,
        text,
        &display(csv),
        crate::cmd_animate::DEFAULT_FPS,
    )?;
    for w in &scene.warnings {
        eprintln!("twbr: warning: {w}");
    }
    Ok((
        csv.with_extension("html"),
        twbr_anim::html::page(&scene, 1.0).into_bytes(),
    ))
}

/// Puts `extra` before the first CSV of `files` (the CSVs are written last).
pub(crate) fn before_csvs(files: &mut Vec<(PathBuf, Vec<u8>)>, extra: Vec<(PathBuf, Vec<u8>)>) {
    let at = files
        .iter()
        .position(|(p, _)| p.extension().is_some_and(|e| e == "csv"))
        .unwrap_or(files.len());
    files.splice(at..at, extra);
}

/// Runs `twbr simulate`.
pub fn run(a: SimulateArgs) -> CliResult {
    if a.scenario.as_deref() == Some(balance::SCENARIO) {
        return balance::run(a);
    }
    balance::reject_flags(&a.balance)?;
    let claims = claims_of(&a)?;
    let model = match &claims {
        Some(c) => c.model,
        None => find_model(a.model.as_deref().unwrap_or(twbr_audit::paper::MODEL))?,
    };
    let info = model.info();
    if a.compare && a.source.is_some() {
        return Err(CliError::usage(
            "--compare runs both the derived and the paper's equations; do not give --source",
        ));
    }
    let params = ParamSet::from_flags(info, a.params.as_deref(), &a.set)?;
    let friction = contact::Friction::of(&a, model)?;
    let schedule = schedule_of(&a, info)?;
    let (scenario, settings) = configure(&a, info)?;
    contact::refuse_locked(friction, &scenario.locked)?;
    twbr_sim::output::prepare_dir(&a.out).map_err(|e| CliError::usage(format!("--out: {e}")))?;
    let printed = printed_equations(&a, claims, model)?;
    let sources: Vec<&dyn DynModel> = match (&printed, a.compare) {
        (Some(p), true) => vec![model, p],
        (Some(p), false) => vec![p],
        (None, _) => vec![model],
    };
    let constant = ConstantTorque(scenario.torque.clone());
    let input: &dyn Input = match &schedule {
        Some(s) => s,
        None => &constant,
    };
    let (mut trajs, warnings) =
        run_sources(&a, &sources, params.values(), &scenario, &settings, input)?;
    let times = trajs[0].t.clone();
    // u at each row (a schedule's value from that row on; the constant torques otherwise).
    let row_input = |k: usize| match &schedule {
        Some(s) => s.value(times[k]),
        None => scenario.torque.clone(),
    };
    let (forces, episodes, stop) = contact::along(
        friction,
        sources[0],
        params.values(),
        &mut trajs[0],
        &row_input,
        &scenario.locked,
    )?;
    let refs: Vec<&Trajectory> = trajs.iter().collect();
    let mut files = twbr_sim::render_outputs(&a.out, &scenario, &refs).map_err(sim_error)?;
    // The first run's CSV with its input columns (--inputs) and contact-force columns
    // (what is written and animated).
    let inputs: Vec<Vec<f64>> = match &schedule {
        Some(_) => (0..trajs[0].t.len()).map(row_input).collect(),
        None => Vec::new(),
    };
    let first_csv = match &forces {
        Some(f) => twbr_sim::csv::render_with_columns(&trajs[0], &inputs, &f.columns()),
        None => twbr_sim::csv::render_with_inputs(&trajs[0], &inputs),
    };
    if forces.is_some() || schedule.is_some() {
        let csv = a.out.join(twbr_sim::csv_name(&scenario, 0, &trajs[0]));
        if let Some(entry) = files.iter_mut().find(|(p, _)| *p == csv) {
            entry.1 = first_csv.clone().into_bytes();
        }
    }
    let mut extra = Vec::new();
    for (i, (traj, source)) in trajs.iter().zip(&sources).enumerate() {
        if traj.stopped_at.is_none() {
            let csv = a.out.join(twbr_sim::csv_name(&scenario, i, traj));
            if a.animate && i == 0 {
                extra.push(page(*source, params.values(), &csv, &first_csv)?);
            }
            extra.push(crate::cmd_animate::sidecar(
                &csv,
                info,
                traj.equations,
                params.values(),
            ));
        }
    }
    extra.extend(contact::figure_files(
        &a.out,
        scenario.name(),
        &format!("{} ({})", scenario.name(), info.name),
        forces.as_ref(),
        &trajs[0].t,
        friction.mu,
    )?);
    before_csvs(&mut files, extra);
    twbr_sim::output::write_files(&files).map_err(sim_error)?;
    for w in &warnings {
        eprintln!("twbr: {w}");
    }
    contact::warn(&episodes, friction.mu);
    if let Some(e) = &stop {
        return Err(contact::stopped(e));
    }
    if !a.quiet {
        let names: Vec<String> = files.iter().map(|(p, _)| display(p)).collect();
        crate::output::print(&format!(
            "{} ({}, {}, {} rows, t = 0…{} s): wrote {}\n",
            scenario.name(),
            sources
                .iter()
                .map(|s| s.label())
                .collect::<Vec<_>>()
                .join(" + "),
            settings.method.name(),
            trajs[0].t.len(),
            // The last row's time, without the round-off of k·dt.
            (trajs[0].t.last().copied().unwrap_or(0.0) * 1e9).round() / 1e9,
            names.join(", ")
        ))?;
    }
    Ok(())
}
