//! `twbr identify`: estimate named parameters of a model from one or more recorded
//! trajectories (CSV: `t`, any measured coordinates, quasi-velocities and `--measure`
//! combinations, empty where not measured, every input), by `twbr_control::identify`; the
//! estimates, their standard errors, what the data cannot determine and whether the model
//! fits the data, as JSON.

use crate::args::ModelArgs;
use crate::error::{control_error, CliError, CliResult};
use clap::{Args, ValueEnum};
use serde_json::{json, Map, Value};
use twbr_control::identify::{
    diagnostics, identify, Channel, Hold, Identification, Progress, Recording, Settings,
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
    /// A record: CSV with header `t`, any coordinates and quasi-velocities of the model
    /// (and `--measure` names), and every input (the shape `twbr simulate` writes; its
    /// `energy` column is ignored). A channel's cell may be empty where it was not
    /// measured. Repeat for several records, fitted jointly (one parameter set).
    #[arg(long, value_name = "FILE.csv", required = true)]
    data: Vec<String>,
    /// A measured channel that is a linear combination of states, e.g.
    /// `enc_l=phi_l-theta_b1` (a wheel encoder on the chassis) or
    /// `fwd=0.5*phi_l+0.5*phi_r`; the record's column NAME holds it. Repeatable.
    #[arg(long, value_name = "NAME=EXPR")]
    measure: Vec<String>,
    /// The expected noise σ of measured channels (a datasheet's), e.g.
    /// `theta_b1_dot=0.002,enc_l=1e-4`: a channel whose residual σ exceeds 1.5 times it is
    /// flagged.
    #[arg(long, value_name = "NAME=SIGMA[,…]")]
    noise: Option<String>,
    /// The parameters to estimate, comma-separated (the others stay as given).
    #[arg(long, value_name = "NAME[,NAME…]")]
    estimate: String,
    /// Length of the windows the record is cut into, seconds.
    #[arg(long, value_name = "SECONDS", default_value = "0.25")]
    window: String,
    /// How the recorded torques are held between samples (see docs/identification.md).
    #[arg(long, value_enum, default_value_t = InputsArg::Zoh)]
    inputs: InputsArg,
    /// Largest number of Levenberg–Marquardt iterations per fit.
    #[arg(long, value_name = "N", default_value_t = 100)]
    max_iterations: usize,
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

/// The channels a record's columns can name: the model's states, then the `--measure`
/// combinations.
struct Vocabulary {
    names: Vec<String>,
    channels: Vec<Channel>,
}

impl Vocabulary {
    /// The states of `model` and the `--measure NAME=EXPR` definitions.
    fn new(model: &dyn DynModel, measure: &[String]) -> CliResult<Self> {
        let states = state_names(model.info());
        let mut v = Vocabulary {
            names: states.iter().map(|s| s.to_string()).collect(),
            channels: (0..states.len()).map(Channel::state).collect(),
        };
        for m in measure {
            let (name, expr) = m.split_once('=').ok_or_else(|| {
                CliError::usage(format!(
                    "--measure '{m}': expected NAME=EXPR, e.g. enc_l=phi_l-theta_b1"
                ))
            })?;
            let name = name.trim();
            let valid = !name.is_empty()
                && name.chars().all(|c| c.is_ascii_alphanumeric() || c == '_')
                && name != "t";
            if !valid {
                return Err(CliError::usage(format!(
                    "--measure '{m}': '{name}' is not a column name (letters, digits, '_')"
                )));
            }
            if v.names.iter().any(|n| n == name)
                || model.info().inputs.iter().any(|i| i.name == name)
            {
                return Err(CliError::usage(format!(
                    "--measure '{m}': '{name}' is already a state, an input or a --measure name"
                )));
            }
            let ch = parse_combination(expr, &states)
                .map_err(|e| CliError::usage(format!("--measure '{m}': {e}")))?;
            v.names.push(name.to_string());
            v.channels.push(ch);
        }
        Ok(v)
    }

    /// The channel a name stands for.
    fn channel(&self, name: &str) -> Option<&Channel> {
        self.names
            .iter()
            .position(|n| n == name)
            .map(|i| &self.channels[i])
    }

    /// The name of a channel of the vocabulary.
    fn name(&self, ch: &Channel) -> &str {
        self.channels
            .iter()
            .position(|c| c == ch)
            .map_or("?", |i| &self.names[i])
    }
}

/// A linear combination of states: terms `[+|-][COEF*]NAME`, e.g. `phi_l-theta_b1` or
/// `0.5*phi_l+0.5*phi_r` (COEF any number, `1e-3` included).
fn parse_combination(expr: &str, states: &[&str]) -> Result<Channel, String> {
    let expr: String = expr.chars().filter(|c| !c.is_whitespace()).collect();
    if expr.is_empty() {
        return Err("an empty expression".into());
    }
    // Split before each '+' or '-' that is not the exponent sign of a coefficient.
    let mut pieces: Vec<&str> = Vec::new();
    let mut start = 0;
    for (i, c) in expr.char_indices() {
        if i == start || !(c == '+' || c == '-') {
            continue;
        }
        let so_far = expr[start..i].trim_start_matches(['+', '-']);
        let exponent = so_far.len() > 1
            && so_far.ends_with(['e', 'E'])
            && so_far[..so_far.len() - 1].parse::<f64>().is_ok();
        if !exponent {
            pieces.push(&expr[start..i]);
            start = i;
        }
    }
    pieces.push(&expr[start..]);
    let mut terms: Vec<(usize, f64)> = Vec::new();
    for piece in pieces {
        let (sign, term) = match piece.as_bytes()[0] {
            b'-' => (-1.0, &piece[1..]),
            b'+' => (1.0, &piece[1..]),
            _ => (1.0, piece),
        };
        let (coef, name) = match term.split_once('*') {
            Some((c, n)) => {
                let c: f64 = c
                    .parse()
                    .map_err(|_| format!("'{c}' is not a number (in '{term}')"))?;
                (c, n)
            }
            None => (1.0, term),
        };
        let Some(i) = states.iter().position(|s| *s == name) else {
            return Err(format!(
                "'{name}' is not a coordinate or quasi-velocity; expected terms [+|-][COEF*]NAME \
                 with NAME any of {}",
                states.join(", ")
            ));
        };
        let w = sign * coef;
        if !w.is_finite() || w == 0.0 {
            return Err(format!(
                "the weight of '{name}' must be finite and non-zero"
            ));
        }
        if terms.iter().any(|&(j, _)| j == i) {
            return Err(format!("'{name}' appears twice"));
        }
        terms.push((i, w));
    }
    Ok(Channel { terms })
}

/// The channels of a `--bias` or `--noise` list: each a channel that some record
/// measures, once.
fn measured_channel<'v>(
    flag: &str,
    vocab: &'v Vocabulary,
    recs: &[Recording],
    name: &str,
) -> CliResult<&'v Channel> {
    let measured: Vec<&str> = vocab
        .channels
        .iter()
        .filter(|c| recs.iter().any(|r| r.channels.contains(c)))
        .map(|c| vocab.name(c))
        .collect();
    let Some(ch) = vocab.channel(name) else {
        return Err(CliError::usage(format!(
            "{flag}: '{name}' is not a coordinate, quasi-velocity or --measure name; \
             expected any of the measured channels {}",
            measured.join(", ")
        )));
    };
    if !recs.iter().any(|r| r.channels.contains(ch)) {
        return Err(CliError::usage(format!(
            "{flag}: '{name}' is not measured in any record; expected any of {}",
            measured.join(", ")
        )));
    }
    Ok(ch)
}

/// The `--bias` list.
fn bias_list(vocab: &Vocabulary, recs: &[Recording], list: &str) -> CliResult<Vec<Channel>> {
    let mut out: Vec<Channel> = Vec::new();
    for name in list.split(',').map(str::trim) {
        let ch = measured_channel("--bias", vocab, recs, name)?;
        if out.contains(ch) {
            return Err(CliError::usage(format!("--bias: '{name}' is given twice")));
        }
        out.push(ch.clone());
    }
    Ok(out)
}

/// The `--noise` list: NAME=SIGMA, σ positive and finite.
fn noise_list(
    vocab: &Vocabulary,
    recs: &[Recording],
    list: &str,
) -> CliResult<Vec<(Channel, f64)>> {
    let mut out: Vec<(Channel, f64)> = Vec::new();
    for item in list.split(',').map(str::trim) {
        let Some((name, value)) = item.split_once('=') else {
            return Err(CliError::usage(format!(
                "--noise: '{item}': expected NAME=SIGMA, e.g. theta_b1_dot=0.002"
            )));
        };
        let ch = measured_channel("--noise", vocab, recs, name.trim())?;
        let sigma = crate::params::parse_number("--noise", value.trim())?;
        if !(sigma.is_finite() && sigma > 0.0) {
            return Err(CliError::usage(format!(
                "--noise: '{item}': the noise sigma must be a positive number"
            )));
        }
        if out.iter().any(|(c, _)| c == ch) {
            return Err(CliError::usage(format!("--noise: '{name}' is given twice")));
        }
        out.push((ch.clone(), sigma));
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

/// What a record's column holds.
#[derive(Clone, Copy, PartialEq)]
enum Column {
    /// A channel of the vocabulary.
    Channel(usize),
    /// An input.
    Input(usize),
    /// Ignored (`energy`).
    Ignored,
}

/// Reads and checks a record: every problem is one error naming the file, line and
/// column. A channel's cell may be empty (not measured at that sample); `t` and the
/// inputs must be in every row.
fn read_record(
    model: &dyn DynModel,
    vocab: &Vocabulary,
    path: &str,
    text: &str,
) -> CliResult<Recording> {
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
    let inputs: Vec<&str> = info.inputs.iter().map(|s| s.name).collect();
    let mut role: Vec<Column> = vec![Column::Ignored];
    for (c, name) in header.iter().enumerate().skip(1) {
        if header[..c].contains(name) {
            return Err(at(1, c + 1, format!("column '{name}' appears twice")));
        }
        let r = if let Some(i) = vocab.names.iter().position(|s| s == name) {
            Column::Channel(i)
        } else if let Some(i) = inputs.iter().position(|s| s == name) {
            Column::Input(i)
        } else if *name == "energy" {
            Column::Ignored
        } else {
            return Err(at(
                1,
                c + 1,
                format!(
                    "unknown column '{name}' for model {}; expected t, any of {}, and {} \
                     (a combination of states needs --measure {name}=EXPR)",
                    info.name,
                    vocab.names.join(", "),
                    inputs.join(", ")
                ),
            ));
        };
        role.push(r);
    }
    for (i, name) in inputs.iter().enumerate() {
        if !role.contains(&Column::Input(i)) {
            return Err(at(
                1,
                header.len() + 1,
                format!("missing input column '{name}' (every input must be recorded)"),
            ));
        }
    }
    // The record's channels, in the order of their columns.
    let columns: Vec<usize> = role
        .iter()
        .filter_map(|r| match r {
            Column::Channel(i) => Some(*i),
            _ => None,
        })
        .collect();
    if columns.is_empty() {
        return Err(at(
            1,
            header.len() + 1,
            format!(
                "no measured channel; expected any of {}",
                vocab.names.join(", ")
            ),
        ));
    }
    let mut rec = Recording {
        t: Vec::new(),
        channels: columns.iter().map(|&i| vocab.channels[i].clone()).collect(),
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
        let mut y = vec![None; columns.len()];
        let mut u = vec![0.0; inputs.len()];
        let mut t = 0.0;
        for (c, f) in fields.iter().enumerate() {
            if role[c] == Column::Ignored && c > 0 {
                continue;
            }
            if f.is_empty() {
                if let Column::Channel(_) = role[c] {
                    continue; // not measured at this sample
                }
                return Err(at(
                    line_no,
                    c + 1,
                    format!(
                        "empty '{}' cell: only a measured channel's cell may be empty \
                         (t and every input are needed in every row)",
                        header[c]
                    ),
                ));
            }
            let v: f64 = f
                .parse()
                .map_err(|_| at(line_no, c + 1, format!("'{f}' is not a number")))?;
            if !v.is_finite() {
                return Err(at(line_no, c + 1, format!("non-finite value '{f}'")));
            }
            match role[c] {
                _ if c == 0 => t = v,
                Column::Channel(i) => {
                    y[columns.iter().position(|&k| k == i).expect("a column")] = Some(v)
                }
                Column::Input(i) => u[i] = v,
                Column::Ignored => {}
            }
        }
        if let Some(&prev) = rec.t.last() {
            if t <= prev {
                return Err(at(
                    line_no,
                    1,
                    format!("time must increase: t = {t} after t = {prev}"),
                ));
            }
        }
        rec.t.push(t);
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
    for (c, &i) in columns.iter().enumerate() {
        if rec.y.iter().all(|y| y[c].is_none()) {
            let col = role
                .iter()
                .position(|r| *r == Column::Channel(i))
                .unwrap_or(0);
            return Err(at(
                1,
                col + 1,
                format!(
                    "column '{}' has no value in any row (leave it out if it is not measured)",
                    vocab.names[i]
                ),
            ));
        }
    }
    Ok(rec)
}

/// The result as JSON.
fn result_json(
    model: &dyn DynModel,
    files: &[String],
    vocab: &Vocabulary,
    recs: &[Recording],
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
    let mut channel_std = Vec::new();
    let mut diagnostics = Vec::new();
    let mut records = Vec::new();
    for ((file, rec), fit) in files.iter().zip(recs).zip(&r.records) {
        records.push(json!({"file": file, "samples": fit.samples, "windows": fit.windows}));
        for (ch, s) in rec.channels.iter().zip(&fit.channel_std) {
            channel_std.push(json!({"name": vocab.name(ch), "record": file, "std": s}));
        }
        for d in &fit.diagnostics {
            diagnostics.push(json!({
                "name": vocab.name(&rec.channels[d.channel]),
                "record": file,
                "std": d.sigma,
                "ljung_box": d.ljung_box,
                "lags": d.lags,
                "p_value": d.p_value,
                "white": d.white,
                "sigma_high": d.sigma_high,
                "verdict": d.verdict(),
            }));
        }
    }
    let mut biases = Map::new();
    for b in &r.biases {
        biases.insert(
            vocab.name(&b.channel).into(),
            json!({
                "value": b.value,
                "std_error": b.std_error,
                "robust_std_error": b.robust_std_error,
            }),
        );
    }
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
        "records": records,
        "samples": r.samples,
        "windows": r.windows,
        "iterations": r.iterations,
        "diagnostics": diagnostics,
        "biases": biases,
        "method": format!(
            "output error on windows of {} s (multiple shooting, a free initial state per \
             window), RK4 under the recorded {hold} inputs, exact sensitivities, \
             Levenberg-Marquardt{}; robust standard errors by Newey-West over {} samples, \
             Ljung-Box whiteness over {} lags",
            settings.window,
            if recs.len() > 1 {
                format!(", one parameter set for {} records", recs.len())
            } else {
                String::new()
            },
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
    if a.max_iterations == 0 {
        return Err(CliError::usage("--max-iterations 0: must be at least 1"));
    }
    let vocab = Vocabulary::new(model, &a.measure)?;
    let mut recs = Vec::with_capacity(a.data.len());
    for (k, file) in a.data.iter().enumerate() {
        if a.data[..k].contains(file) {
            return Err(CliError::usage(format!("--data {file}: given twice")));
        }
        let text = std::fs::read_to_string(file)
            .map_err(|e| CliError::usage(format!("--data {file}: cannot read: {e}")))?;
        recs.push(read_record(model, &vocab, file, &text)?);
    }
    let settings = Settings {
        window,
        max_iterations: a.max_iterations,
        hold: match a.inputs {
            InputsArg::Zoh => Hold::Zoh,
            InputsArg::Linear => Hold::Linear,
        },
        progress: if a.quiet { None } else { Some(report) },
        bias: match &a.bias {
            Some(list) => bias_list(&vocab, &recs, list)?,
            None => Vec::new(),
        },
        noise: match &a.noise {
            Some(list) => noise_list(&vocab, &recs, list)?,
            None => Vec::new(),
        },
        ..Settings::default()
    };
    START.get_or_init(std::time::Instant::now);
    let r = identify(model, p.values(), &est, &recs, &settings)
        .map_err(|e| control_error(e).context(&format!("identify from {}", a.data.join(", "))))?;
    let out = result_json(model, &a.data, &vocab, &recs, &r, &settings);
    crate::output::check_json("identify", &out)?;
    crate::output::print(&format!("{out}\n"))?;
    // One warning line for all records: a channel is named with its record when there
    // are several.
    let mut diags = Vec::new();
    let mut names = Vec::new();
    for ((file, rec), fit) in a.data.iter().zip(&recs).zip(&r.records) {
        for d in &fit.diagnostics {
            let n = vocab.name(&rec.channels[d.channel]);
            names.push(if recs.len() > 1 {
                format!("{n} ({file})")
            } else {
                n.to_string()
            });
            diags.push(d.clone());
        }
    }
    if let Some(w) = diagnostics::warning(&diags, &names) {
        eprintln!("twbr: warning: {w}");
    }
    Ok(())
}

#[cfg(test)]
mod tests {
    use super::parse_combination;

    #[test]
    fn combinations_of_states_parse_with_signs_and_exponents() {
        let states = ["phi_l", "phi_r", "theta_b1", "e"];
        let terms = |e: &str| parse_combination(e, &states).map(|c| c.terms);
        assert_eq!(terms("phi_l-theta_b1"), Ok(vec![(0, 1.0), (2, -1.0)]));
        assert_eq!(terms("0.5*phi_l + 0.5*phi_r"), Ok(vec![(0, 0.5), (1, 0.5)]));
        assert_eq!(terms("-1e-3*phi_r+2E+1*e"), Ok(vec![(1, -1e-3), (3, 20.0)]));
        assert_eq!(terms("e-phi_l"), Ok(vec![(3, 1.0), (0, -1.0)]));
        assert!(terms("").is_err());
        assert!(terms("phi_l--theta_b1").is_err());
        assert!(terms("0*phi_l").unwrap_err().contains("non-zero"));
        assert!(terms("phi_l+phi_l").unwrap_err().contains("twice"));
    }
}
