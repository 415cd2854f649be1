//! `twbr identify`: estimate named parameters of a model from a recorded trajectory (CSV:
//! `t`, any measured coordinates and quasi-velocities, every input), by
//! `twbr_control::identify`; the estimates, their standard errors and what the data cannot
//! determine, as JSON.

use crate::args::ModelArgs;
use crate::error::{control_error, CliError, CliResult};
use clap::{Args, ValueEnum};
use serde_json::{json, Map, Value};
use twbr_control::identify::{
    diagnostics, identify, Hold, Identification, Progress, Recording, Settings,
};
use twbr_model::DynModel;

/// How the recorded torques are held between samples.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum InputsArg {
    /// Zero-order hold: each sample's torque until the next (a digital controller).
    Zoh,
    /// Linear interpolation between samples (a torque that varies continuously, logged at
    /// the sample instants).
    Linear,
}

/// Arguments of `twbr identify`.
#[derive(Args, Debug)]
pub struct IdentifyArgs {
    #[command(flatten)]
    model: ModelArgs,
    /// The record: CSV with header `t`, any coordinates and quasi-velocities of the model,
    /// and every input (the shape `twbr simulate` writes; its `energy` column is ignored).
    #[arg(long, value_name = "FILE.csv")]
    data: String,
    /// The parameters to estimate, comma-separated (the others stay as given).
    #[arg(long, value_name = "NAME[,NAME…]")]
    estimate: String,
    /// Length of the windows the record is cut into, seconds.
    #[arg(long, value_name = "SECONDS", default_value = "0.25")]
    window: String,
    /// How the recorded torques are held between samples (see docs/identification.md).
    #[arg(long, value_enum, default_value_t = InputsArg::Zoh)]
    inputs: InputsArg,
    /// No progress lines on stderr (a fit that takes more than a second reports each
    /// Levenberg–Marquardt iteration otherwise).
    #[arg(long)]
    quiet: bool,
    /// Measured channels with a constant offset to estimate (the measurement is the state
    /// plus the offset plus noise), comma-separated.
    #[arg(long, value_name = "NAME[,NAME…]")]
    bias: Option<String>,
}

/// The names of the model's states: its coordinates, then its quasi-velocities (the
/// record's channel indices).
fn state_names(info: &twbr_model::ModelInfo) -> Vec<&'static str> {
    info.coordinates
        .iter()
        .chain(info.quasi_velocities)
        .map(|s| s.name)
        .collect()
}

/// The `--bias` list: each a measured channel of `rec`, once.
fn bias_list(model: &dyn DynModel, rec: &Recording, list: &str) -> CliResult<Vec<usize>> {
    let info = model.info();
    let states = state_names(info);
    let measured: Vec<&str> = rec.channels.iter().map(|&c| states[c]).collect();
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let Some(i) = states.iter().position(|s| *s == name) else {
            return Err(CliError::usage(format!(
                "--bias: '{name}' is not a coordinate or quasi-velocity of model {}; \
                 expected any of the measured channels {}",
                info.name,
                measured.join(", ")
            )));
        };
        if !rec.channels.contains(&i) {
            return Err(CliError::usage(format!(
                "--bias: '{name}' is not measured in the record; expected any of {}",
                measured.join(", ")
            )));
        }
        if out.contains(&i) {
            return Err(CliError::usage(format!("--bias: '{name}' is given twice")));
        }
        out.push(i);
    }
    Ok(out)
}

/// When the fit started, for the progress lines.
static START: std::sync::OnceLock<std::time::Instant> = std::sync::OnceLock::new();

/// One progress line on stderr, once the fit has taken more than a second.
fn report(p: &Progress) {
    let late = START
        .get()
        .is_some_and(|t| t.elapsed() > std::time::Duration::from_secs(1));
    if late {
        eprintln!(
            "twbr: identify: iteration {}, cost {:.6e}, step {:.2e} (largest relative change \
             of the {} parameters fitted)",
            p.iteration, p.cost, p.step, p.estimated
        );
    }
}

/// Fewest rows a record must have.
const MIN_SAMPLES: usize = 10;

/// Reads and checks the record: every problem is one error naming the file, line and
/// column.
pub fn read_record(model: &dyn DynModel, path: &str, text: &str) -> CliResult<Recording> {
    let info = model.info();
    let at = |line: usize, col: usize, what: String| {
        CliError::usage(format!("{path}:{line}:{col}: {what}"))
    };
    let mut lines = text
        .lines()
        .enumerate()
        .filter(|(_, l)| !l.trim().is_empty());
    let (_, header) = lines
        .next()
        .ok_or_else(|| at(1, 1, "empty file: expected a header line".into()))?;
    let header: Vec<&str> = header.split(',').map(str::trim).collect();
    if header[0] != "t" {
        return Err(at(
            1,
            1,
            format!("the first column must be 't', got '{}'", header[0]),
        ));
    }
    let states = state_names(info);
    let inputs: Vec<&str> = info.inputs.iter().map(|s| s.name).collect();
    // Per column: Some(state index) or Some(NX + input index), None for an ignored one.
    let mut role: Vec<Option<usize>> = vec![None];
    for (c, name) in header.iter().enumerate().skip(1) {
        if header[..c].contains(name) {
            return Err(at(1, c + 1, format!("column '{name}' appears twice")));
        }
        let r = if let Some(i) = states.iter().position(|s| s == name) {
            Some(i)
        } else if let Some(i) = inputs.iter().position(|s| s == name) {
            Some(states.len() + i)
        } else if *name == "energy" {
            None
        } else {
            return Err(at(
                1,
                c + 1,
                format!(
                    "unknown column '{name}' for model {}; expected t, any of {}, and {}",
                    info.name,
                    states.join(", "),
                    inputs.join(", ")
                ),
            ));
        };
        role.push(r);
    }
    for (i, name) in inputs.iter().enumerate() {
        if !role.contains(&Some(states.len() + i)) {
            return Err(at(
                1,
                header.len() + 1,
                format!("missing input column '{name}' (every input must be recorded)"),
            ));
        }
    }
    let channels: Vec<usize> = role
        .iter()
        .flatten()
        .copied()
        .filter(|&r| r < states.len())
        .collect();
    if channels.is_empty() {
        return Err(at(
            1,
            header.len() + 1,
            format!(
                "no measured coordinate or quasi-velocity; expected any of {}",
                states.join(", ")
            ),
        ));
    }
    let mut rec = Recording {
        t: Vec::new(),
        channels: channels.clone(),
        y: Vec::new(),
        u: Vec::new(),
    };
    let mut last_line = 1;
    for (l, line) in lines {
        let line_no = l + 1;
        last_line = line_no;
        let fields: Vec<&str> = line.split(',').map(str::trim).collect();
        if fields.len() != header.len() {
            return Err(at(
                line_no,
                fields.len().min(header.len()) + 1,
                format!("{} fields, the header has {}", fields.len(), header.len()),
            ));
        }
        let mut values = Vec::with_capacity(fields.len());
        for (c, f) in fields.iter().enumerate() {
            let v: f64 = f
                .parse()
                .map_err(|_| at(line_no, c + 1, format!("'{f}' is not a number")))?;
            if !v.is_finite() {
                return Err(at(line_no, c + 1, format!("non-finite value '{f}'")));
            }
            values.push(v);
        }
        if let Some(&prev) = rec.t.last() {
            if values[0] <= prev {
                return Err(at(
                    line_no,
                    1,
                    format!("time must increase: t = {} after t = {prev}", values[0]),
                ));
            }
        }
        let mut y = vec![0.0; channels.len()];
        let mut u = vec![0.0; inputs.len()];
        for (c, r) in role.iter().enumerate() {
            match *r {
                Some(i) if i < states.len() => {
                    y[channels.iter().position(|&ch| ch == i).expect("a channel")] = values[c]
                }
                Some(i) => u[i - states.len()] = values[c],
                None => {}
            }
        }
        rec.t.push(values[0]);
        rec.y.push(y);
        rec.u.push(u);
    }
    if rec.t.len() < MIN_SAMPLES {
        return Err(at(
            last_line + 1,
            1,
            format!(
                "too few samples: {} rows, at least {MIN_SAMPLES} are needed",
                rec.t.len()
            ),
        ));
    }
    Ok(rec)
}

/// The result as JSON.
pub fn result_json(
    model: &dyn DynModel,
    rec: &Recording,
    r: &Identification,
    settings: &Settings,
) -> Value {
    let info = model.info();
    let name = |i: usize| info.parameters[i].name;
    let mut estimates = Map::new();
    for e in &r.estimates {
        estimates.insert(
            name(e.index).into(),
            json!({
                "value": e.value,
                "std_error": e.std_error,
                "robust_std_error": e.robust_std_error,
            }),
        );
    }
    let combinations: Vec<Value> = r
        .combinations
        .iter()
        .map(|c| {
            json!({
                "parameters": c.parameters.iter().map(|&i| name(i)).collect::<Vec<_>>(),
                "coefficients": c.coefficients,
                "value": c.value,
                "std_error": c.std_error,
            })
        })
        .collect();
    let states = state_names(info);
    let channel_std: Vec<Value> = rec
        .channels
        .iter()
        .zip(&r.channel_std)
        .map(|(&c, s)| json!({"name": states[c], "std": s}))
        .collect();
    let mut biases = Map::new();
    for b in &r.biases {
        biases.insert(
            states[b.channel].into(),
            json!({
                "value": b.value,
                "std_error": b.std_error,
                "robust_std_error": b.robust_std_error,
            }),
        );
    }
    let diagnostics: Vec<Value> = r
        .diagnostics
        .iter()
        .map(|d| {
            json!({
                "name": states[d.channel],
                "std": d.sigma,
                "ljung_box": d.ljung_box,
                "lags": d.lags,
                "p_value": d.p_value,
                "white": d.white,
                "sigma_high": d.sigma_high,
                "verdict": d.verdict(),
            })
        })
        .collect();
    let hold = match settings.hold {
        Hold::Zoh => "zero-order-hold",
        Hold::Linear => "linearly interpolated",
    };
    json!({
        "model": info.name,
        "estimates": estimates,
        "unidentifiable": r.unidentifiable.iter().map(|&i| name(i)).collect::<Vec<_>>(),
        "combinations": combinations,
        "correlation": crate::output::rows(&r.correlation),
        "residual_rms": r.residual_rms,
        "channel_std": channel_std,
        "samples": r.samples,
        "windows": r.windows,
        "iterations": r.iterations,
        "diagnostics": diagnostics,
        "biases": biases,
        "method": format!(
            "output error on windows of {} s (multiple shooting, a free initial state per \
             window), RK4 under the recorded {hold} inputs, exact sensitivities, \
             Levenberg-Marquardt; robust standard errors by Newey-West over {} samples, \
             Ljung-Box whiteness over {} lags",
            settings.window,
            r.newey_west_lags,
            settings.lags
        ),
    })
}

/// Runs `twbr identify`.
pub fn run(a: IdentifyArgs) -> CliResult {
    let (model, p) = a.model.load()?;
    let est = crate::args::parameter_list("--estimate", model, &a.estimate)?;
    let window = crate::params::parse_number("--window", &a.window)?;
    if !(window.is_finite() && window > 0.0) {
        return Err(CliError::usage(format!(
            "--window {}: must be a positive number of seconds",
            a.window
        )));
    }
    let text = std::fs::read_to_string(&a.data)
        .map_err(|e| CliError::usage(format!("--data {}: cannot read: {e}", a.data)))?;
    let rec = read_record(model, &a.data, &text)?;
    let settings = Settings {
        window,
        hold: match a.inputs {
            InputsArg::Zoh => Hold::Zoh,
            InputsArg::Linear => Hold::Linear,
        },
        progress: if a.quiet { None } else { Some(report) },
        bias: match &a.bias {
            Some(list) => bias_list(model, &rec, list)?,
            None => Vec::new(),
        },
        ..Settings::default()
    };
    START.get_or_init(std::time::Instant::now);
    let r = identify(model, p.values(), &est, &rec, &settings)
        .map_err(|e| control_error(e).context(&format!("identify from {}", a.data)))?;
    let out = result_json(model, &rec, &r, &settings);
    crate::output::check_json("identify", &out)?;
    crate::output::print(&format!("{out}\n"))?;
    let info = model.info();
    let states = state_names(info);
    if let Some(w) = diagnostics::warning(&r.diagnostics, &states) {
        eprintln!("twbr: warning: {w}");
    }
    Ok(())
}
