//! `twbr simulate balance`: the balance experiment of `twbr_control::balance` — the
//! nonlinear model under the LQR designed at the trimmed point (or the PD law of
//! `examples/balance.rs`), from an initial tilt, with optional torque saturation and a
//! push — as CSV and plot, or `--find-max-tilt`, the recovery table.
//!
//! Its own flags are [`BalanceFlags`], flattened at the end of `SimulateArgs`.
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
//! - Sampled loop (`--control-rate HZ` and the flags that need it): the LQR at sample
//!   instants only, held, delayed, from noisy or estimated measurements — see
//!   `twbr_control::sampled`. The PD law stays continuous.

use super::SimulateArgs;
use crate::args::{find_model, named_positive, names, DesignArgs};
use crate::error::{control_error, CliError, CliResult};
use crate::params::{number, parse_number, positive, ParamSet};
use clap::{Args, ValueEnum};
use std::path::Path;
use twbr_control::balance::{self, figure, Balance, Controller};
use twbr_control::closed_loop::{self, Criteria, Push};
use twbr_control::sampled::{Gain, SampledLoop, SampledSpec, DEFAULT_SEED};
use twbr_control::trim::{self, TrimSpec};
use twbr_model::{DynModel, ModelInfo};
use twbr_sim::run::Settings;

/// The scenario name that dispatches here.
pub const SCENARIO: &str = "balance";
/// Default initial tilt of every pitch angle, rad.
pub const DEFAULT_TILT: f64 = 0.1;
/// Default duration, s.
pub const DEFAULT_T_END: f64 = 10.0;
/// Torque limit of the saturated rows of `--find-max-tilt` when `--torque-limit` is not
/// given, N·m per input.
pub const DEFAULT_TABLE_LIMIT: f64 = 5.0;

/// The control law of the balance scenario.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum ControllerArg {
    /// LQR at the trimmed point (Q = R = I unless --weights-state/--weights-input).
    Lqr,
    /// The PD law of examples/balance.rs on the first pitch angle and the speed.
    Pd,
}

impl From<ControllerArg> for Controller {
    fn from(c: ControllerArg) -> Controller {
        match c {
            ControllerArg::Lqr => Controller::Lqr,
            ControllerArg::Pd => Controller::Pd,
        }
    }
}

/// The state estimator of the sampled loop.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum EstimatorArg {
    /// The steady-state Kalman filter of `twbr kalman` on the --sensor-noise entries.
    Kalman,
}

/// The gain of the sampled LQR.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum GainArg {
    /// The discrete LQR designed for dt = 1/HZ (same weights).
    Discrete,
    /// The continuous LQR gain, applied at the samples as it is.
    Continuous,
}

/// Flags of `twbr simulate balance` only.
#[derive(Args, Debug, Default)]
pub struct BalanceFlags {
    /// balance: control law [default: lqr].
    #[arg(long, value_enum)]
    pub controller: Option<ControllerArg>,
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
    /// and without --torque-limit [default 5 N·m]; with --control-rate the sampled LQR
    /// only) found by bisection over runs.
    #[arg(long = "find-max-tilt")]
    pub find_max_tilt: bool,
    /// balance: bracket width at which the bisection stops, rad [default: 0.001].
    #[arg(
        long = "tilt-resolution",
        value_name = "RAD",
        allow_hyphen_values = true
    )]
    pub tilt_resolution: Option<String>,
    /// balance: sample the LQR at HZ (held between samples); 1/HZ must be a multiple of --dt.
    #[arg(long = "control-rate", value_name = "HZ", allow_hyphen_values = true)]
    pub control_rate: Option<String>,
    /// balance: apply each sampled command SAMPLES samples late [default: 0].
    #[arg(long, value_name = "SAMPLES", allow_hyphen_values = true)]
    pub delay: Option<String>,
    /// balance: Gaussian noise on a measured design-state entry (repeatable), e.g.
    /// theta_b1=0.002; with --estimator, the entries the filter measures.
    #[arg(
        long = "sensor-noise",
        value_name = "NAME=SIGMA",
        allow_hyphen_values = true
    )]
    pub sensor_noise: Vec<String>,
    /// balance: round a measurement to a multiple of STEP (repeatable), e.g. theta_b1=0.001.
    #[arg(long, value_name = "NAME=STEP", allow_hyphen_values = true)]
    pub quantize: Vec<String>,
    /// balance: feed the sampled LQR the estimate of this filter, not the state.
    #[arg(long, value_enum)]
    pub estimator: Option<EstimatorArg>,
    /// balance: the sampled LQR's gain [default: discrete].
    #[arg(long, value_enum)]
    pub gain: Option<GainArg>,
    /// balance: seed of the sensor noise [default: 1].
    #[arg(long, value_name = "N", allow_hyphen_values = true)]
    pub seed: Option<String>,
    #[command(flatten)]
    pub design: DesignArgs,
}

impl BalanceFlags {
    /// The flags that need --control-rate, and whether each was given.
    fn sampled_flags(&self) -> [(&'static str, bool); 6] {
        [
            ("--delay", self.delay.is_some()),
            ("--sensor-noise", !self.sensor_noise.is_empty()),
            ("--quantize", !self.quantize.is_empty()),
            ("--estimator", self.estimator.is_some()),
            ("--gain", self.gain.is_some()),
            ("--seed", self.seed.is_some()),
        ]
    }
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
        ("--control-rate", f.control_rate.is_some()),
    ];
    let flag = given
        .iter()
        .chain(f.sampled_flags().iter())
        .find_map(|(flag, g)| g.then_some(*flag))
        .or_else(|| f.design.given());
    match flag {
        Some(flag) => Err(CliError::usage(format!(
            "{flag} applies to the balance scenario only"
        ))),
        None => Ok(()),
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

/// The initial state: every pitch angle at [`DEFAULT_TILT`], then each `--init`.
fn initial_state(
    a: &SimulateArgs,
    model: &'static dyn DynModel,
    pitch: &[usize],
) -> CliResult<(Vec<f64>, Vec<f64>)> {
    let info = model.info();
    let (nq, nk, _, _) = info.sizes();
    let mut q0 = vec![0.0; nq];
    for &i in pitch {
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
    Ok((q0, qr0))
}

/// `--push T,IMPULSE` and `--push-along NAME`.
fn push(
    f: &BalanceFlags,
    model: &'static dyn DynModel,
    pitch: &[usize],
    t_end: f64,
) -> CliResult<Option<Push>> {
    let info: &ModelInfo = model.info();
    let Some(text) = &f.push else {
        if f.push_along.is_some() {
            return Err(CliError::usage("--push-along needs --push T,IMPULSE"));
        }
        return Ok(None);
    };
    let (t, j) = text
        .split_once(',')
        .ok_or_else(|| CliError::usage(format!("--push {text}: expected T,IMPULSE")))?;
    let t = parse_number("--push (time)", t)?;
    let impulse = parse_number("--push (impulse)", j)?;
    if !(t > 0.0 && t < t_end) {
        return Err(CliError::usage(format!(
            "--push time {t} must be inside the run, 0 < t < {t_end} s"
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
                    names(info.quasi_velocities).join(", ")
                ))
            })?,
        None => balance::default_push_along(model, pitch),
    };
    Ok(Some(Push { t, impulse, along }))
}

/// A whole number ≥ 0 for `flag`.
fn count(flag: &str, text: &str) -> CliResult<u64> {
    text.trim().parse::<u64>().map_err(|_| {
        CliError::usage(format!(
            "{flag}: '{}' is not a whole number ≥ 0",
            text.trim()
        ))
    })
}

/// `--control-rate` and the flags that need it: the sampled controller, designed.
fn sampled(
    f: &BalanceFlags,
    model: &'static dyn DynModel,
    p: &[f64],
    design: &twbr_control::lqr::LqrDesign,
    dt: f64,
) -> CliResult<Option<SampledLoop>> {
    let Some(text) = &f.control_rate else {
        if let Some((flag, _)) = f.sampled_flags().iter().find(|(_, g)| *g) {
            return Err(CliError::usage(format!(
                "{flag} needs --control-rate HZ (the sampled loop)"
            )));
        }
        return Ok(None);
    };
    let rate = positive("--control-rate", parse_number("--control-rate", text)?)?;
    if f.controller == Some(ControllerArg::Pd) {
        return Err(CliError::usage(
            "--control-rate samples the LQR; the PD law is continuous only",
        ));
    }
    let delay = match &f.delay {
        Some(t) => count("--delay", t)?,
        None => 0,
    };
    if delay > 1_000_000 {
        return Err(CliError::usage(format!(
            "--delay {delay}: at most 1000000 samples"
        )));
    }
    let seed = match &f.seed {
        Some(t) => count("--seed", t)?,
        None => DEFAULT_SEED,
    };
    let sensor_noise = named_positive("--sensor-noise", &f.sensor_noise, "SIGMA", "SIGMA")?;
    let quantize = named_positive("--quantize", &f.quantize, "STEP", "STEP")?;
    if f.estimator.is_some() && sensor_noise.is_empty() {
        return Err(CliError::usage(
            "--estimator kalman needs --sensor-noise NAME=SIGMA for each measured entry",
        ));
    }
    let spec = SampledSpec {
        rate,
        delay: delay as usize,
        sensor_noise,
        quantize,
        estimator: f.estimator.is_some(),
        gain: match f.gain {
            Some(GainArg::Continuous) => Gain::Continuous,
            Some(GainArg::Discrete) | None => Gain::Discrete,
        },
        seed,
    };
    let (w, keep) = f.design.weights_and_keep(model)?;
    SampledLoop::new(model, p, design, &w, &keep, spec, dt)
        .map(Some)
        .map_err(control_error)
}

/// Parses the flags, trims the upright point and designs the LQR, before anything runs.
fn setup(a: &SimulateArgs) -> CliResult<Balance> {
    for (flag, given) in [
        ("--compare", a.compare),
        ("--source", a.source.is_some()),
        ("--torque", a.torque.is_some()),
        ("--inputs", a.inputs.is_some()),
        ("--hold", a.hold != super::HoldArg::Zoh),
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
    let pitch = balance::pitch_coordinates(model, p).map_err(control_error)?;
    let spec = TrimSpec::defaults(model, p).map_err(control_error)?;
    let t = trim::trim(model, p, &spec, Default::default())
        .map_err(|e| CliError::failure(format!("trim of the upright point: {e}")))?;
    let design = f.design.design(model, p, &t.point)?;
    let sampled = sampled(f, model, p, &design, settings.dt)?;
    let (q0, qr0) = initial_state(a, model, &pitch)?;
    let push = push(f, model, &pitch, settings.t_end)?;
    Ok(Balance {
        model,
        params: p.to_vec(),
        design,
        pitch,
        q0,
        qr0,
        settings,
        push,
        limit,
        sampled,
    })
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
    if a.balance.find_max_tilt {
        return recovery_table(&a, &s);
    }
    let controller: Controller = a.balance.controller.unwrap_or(ControllerArg::Lqr).into();
    twbr_sim::output::prepare_dir(&a.out).map_err(|e| CliError::usage(format!("--out: {e}")))?;
    let friction = super::contact::Friction::of(&a, s.model)?;
    let mut run = match &s.sampled {
        Some(sl) => s.run_sampled(sl, &s.q0, s.limit),
        None => {
            let law = s.law(controller, s.limit).map_err(control_error)?;
            s.run(law.as_ref(), &s.q0)
        }
    }
    .map_err(|e| CliError::usage(e.to_string()))?;
    if let Some(f) = &run.fault {
        return Err(CliError::failure(f.to_string()));
    }
    let verdict = closed_loop::judge(&run, &s.judge_pitch(), &Criteria::default());
    let title = s.title(controller, &run, &verdict);
    let targets: Vec<(usize, f64)> = s.pitch.iter().map(|&i| (i, s.design.point.q[i])).collect();
    let svg = figure::render_svg(&title, &run, &targets, s.limit).map_err(CliError::failure)?;
    let png = twbr_plot::svg_to_png(&svg).map_err(|e| CliError::failure(e.to_string()))?;
    let inputs = run.inputs.clone();
    let (forces, episodes, stop) = super::contact::along(
        friction,
        s.model,
        s.params.as_slice(),
        &mut run.traj,
        &|k| inputs[k].clone(),
        &[],
    )?;
    run.inputs.truncate(run.traj.t.len());
    let columns = forces.as_ref().map(|f| f.columns()).unwrap_or_default();
    let csv = twbr_sim::csv::render_with_columns(&run.traj, &run.inputs, &columns);
    let csv_path = a.out.join("balance.csv");
    let params = s.params.as_slice();
    let mut files = vec![
        (a.out.join("balance.svg"), svg.into_bytes()),
        (a.out.join("balance.png"), png),
    ];
    files.extend(super::contact::figure_files(
        &a.out,
        "balance",
        &format!("balance ({})", s.model.info().name),
        forces.as_ref(),
        &run.traj.t,
        friction.mu,
    )?);
    if a.animate {
        files.push(super::page(s.model, params, &csv_path, &csv)?);
    }
    files.push(crate::cmd_animate::sidecar(
        &csv_path,
        s.model.info(),
        run.traj.equations,
        params,
    ));
    files.push((csv_path, csv.into_bytes()));
    twbr_sim::output::write_files(&files).map_err(|e| CliError::failure(e.to_string()))?;
    super::contact::warn(&episodes, friction.mu);
    if let Some(e) = &stop {
        return Err(super::contact::stopped(e));
    }
    if a.quiet {
        return Ok(());
    }
    let trimmed: Vec<f64> = s.pitch.iter().map(|&i| s.design.point.q[i]).collect();
    let law_name = match &s.sampled {
        Some(sl) => format!("{} ({})", controller.name(), sl.describe()),
        None => controller.name().to_string(),
    };
    crate::output::print(&format!(
        "balance ({}, {law_name}, {}, {} rows, t = 0…{} s): {verdict}; trimmed pitch [{}] rad, \
         torques [{}] N·m; wrote {}\n",
        s.model.info().name,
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
    ))
}

/// `--find-max-tilt`: the Markdown recovery table on stdout.
fn recovery_table(a: &SimulateArgs, s: &Balance) -> CliResult {
    if a.balance.controller.is_some() {
        return Err(CliError::usage(
            "--find-max-tilt compares LQR and PD itself; do not give --controller",
        ));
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
    let table = balance::recovery_table(s, limit, resolution).map_err(control_error)?;
    crate::output::print(&table.markdown(s))
}
