//! Flags and helpers shared by several subcommands: the model and its parameters
//! (`--model`, `--params`, `--set`), a state and input (`--q`, `--qr-dot`, `--u`), the
//! LQR design flags, and which equations to use (`--source`).

use crate::error::{control_error, CliError, CliResult};
use crate::params::{parse_number, parse_vector, ParamSet};
use clap::{Args, ValueEnum};
use twbr_control::design::OperatingPoint;
use twbr_control::dlqr::{self, DlqrDesign};
use twbr_control::lqr::{self, LqrDesign, Weights};
use twbr_model::DynModel;

/// Finds a generated model by name, or says which exist.
pub fn find_model(name: &str) -> CliResult<&'static dyn DynModel> {
    twbr_model::model(name).ok_or_else(|| {
        let known: Vec<_> = twbr_model::MODELS.iter().map(|m| m.info().name).collect();
        CliError::usage(format!(
            "--model: unknown model '{name}'; known models: {}",
            known.join(", ")
        ))
    })
}

/// The names of a list of symbols (coordinates, quasi-velocities or inputs).
pub fn names(list: &[twbr_model::Symbol]) -> Vec<&'static str> {
    list.iter().map(|s| s.name).collect()
}

/// Which equations to evaluate or integrate.
#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
pub enum Source {
    /// The equations derived by twbr from the model (default).
    Derived,
    /// The paper's appendix (26)–(30), transcribed as printed (its claims file).
    Paper,
}

/// `--model`, `--params` and `--set`.
#[derive(Args, Debug)]
pub struct ModelArgs {
    /// Generated model (see `twbr models`).
    #[arg(long, default_value = "flexible_twbr")]
    pub model: String,
    /// JSON file with any subset of the parameters, e.g. {"k": 30}.
    #[arg(long, value_name = "FILE.json")]
    pub params: Option<String>,
    /// Override one parameter (repeatable), applied after --params.
    #[arg(long = "set", value_name = "NAME=VALUE", allow_hyphen_values = true)]
    pub set: Vec<String>,
}

impl ModelArgs {
    /// The model and its parameter vector.
    pub fn load(&self) -> CliResult<(&'static dyn DynModel, ParamSet)> {
        let model = find_model(&self.model)?;
        let p = ParamSet::from_flags(model.info(), self.params.as_deref(), &self.set)?;
        Ok((model, p))
    }
}

/// A state and input given on the command line.
#[derive(Args, Debug)]
pub struct PointArgs {
    /// Generalized coordinates q, comma-separated.
    #[arg(long, allow_hyphen_values = true)]
    pub q: Option<String>,
    /// Quasi-velocities q̇r, comma-separated.
    #[arg(long = "qr-dot", allow_hyphen_values = true)]
    pub qr_dot: Option<String>,
    /// Inputs u, comma-separated [default: zeros].
    #[arg(long, allow_hyphen_values = true)]
    pub u: Option<String>,
}

impl PointArgs {
    /// Parses the point; `--q` and `--qr-dot` are required.
    pub fn parse(&self, model: &dyn DynModel) -> CliResult<OperatingPoint> {
        let info = model.info();
        let need = |flag: &str, v: &Option<String>| {
            v.clone()
                .ok_or_else(|| CliError::usage(format!("{flag} is required")))
        };
        let q = parse_vector("--q", &need("--q", &self.q)?, &names(info.coordinates))?;
        let qr_dot = parse_vector(
            "--qr-dot",
            &need("--qr-dot", &self.qr_dot)?,
            &names(info.quasi_velocities),
        )?;
        let u = match &self.u {
            Some(t) if info.inputs.is_empty() => {
                return Err(CliError::usage(format!(
                    "--u {t}: model {} has no inputs",
                    info.name
                )))
            }
            Some(t) => parse_vector("--u", t, &names(info.inputs))?,
            None => vec![0.0; info.inputs.len()],
        };
        Ok(OperatingPoint { q, qr_dot, u })
    }
}

impl PointArgs {
    /// The point `twbr trim` finds with its defaults when `trimmed` (then no --q, --qr-dot
    /// or --u may be given), else the point given.
    pub fn or_trimmed(
        &self,
        trimmed: bool,
        model: &'static dyn DynModel,
        p: &[f64],
    ) -> CliResult<OperatingPoint> {
        if !trimmed {
            return self.parse(model);
        }
        if self.q.is_some() || self.qr_dot.is_some() || self.u.is_some() {
            return Err(CliError::usage(
                "--trimmed designs at the trimmed point; do not give --q, --qr-dot or --u",
            ));
        }
        Ok(crate::cmd_trim::solve(model, p, &[], &[], None)?.point)
    }
}

/// Design flags shared by `twbr lqr` and `twbr simulate balance`.
#[derive(Args, Debug, Default)]
pub struct DesignArgs {
    /// Weight of a design-state entry in Q (repeatable; default 1 each), e.g. theta_b1=100.
    #[arg(
        long = "weights-state",
        value_name = "NAME=W",
        allow_hyphen_values = true
    )]
    pub weights_state: Vec<String>,
    /// Weight of an input in R (repeatable; default 1 each), e.g. tau_l=0.1.
    #[arg(
        long = "weights-input",
        value_name = "NAME=W",
        allow_hyphen_values = true
    )]
    pub weights_input: Vec<String>,
    /// Keep a coordinate in the design state although the dynamics do not depend on it
    /// (repeatable), e.g. x to regulate position.
    #[arg(long = "keep", value_name = "NAME")]
    pub keep: Vec<String>,
}

fn weights(flag: &str, list: &[String]) -> CliResult<Vec<(String, f64)>> {
    named_positive(flag, list, "W", "weight")
}

/// Parses repeated `NAME=VALUE` flags with VALUE > 0 (`noun` names VALUE in errors).
pub fn named_positive(
    flag: &str,
    list: &[String],
    value: &str,
    noun: &str,
) -> CliResult<Vec<(String, f64)>> {
    list.iter()
        .map(|w| {
            let (name, text) = w
                .split_once('=')
                .ok_or_else(|| CliError::usage(format!("{flag} {w}: expected NAME={value}")))?;
            let name = name.trim();
            let v = parse_number(&format!("{flag} {name}"), text)?;
            if v <= 0.0 {
                return Err(CliError::usage(format!(
                    "{flag} {name}: {noun} must be positive, got {v}"
                )));
            }
            Ok((name.to_string(), v))
        })
        .collect()
}

impl DesignArgs {
    /// Whether any design flag was given.
    pub fn given(&self) -> Option<&'static str> {
        [
            ("--weights-state", !self.weights_state.is_empty()),
            ("--weights-input", !self.weights_input.is_empty()),
            ("--keep", !self.keep.is_empty()),
        ]
        .into_iter()
        .find_map(|(flag, given)| given.then_some(flag))
    }

    /// The LQR design at `point`.
    pub fn design(
        &self,
        model: &'static dyn DynModel,
        p: &[f64],
        point: &OperatingPoint,
    ) -> CliResult<LqrDesign> {
        let (w, keep) = self.weights_and_keep(model)?;
        lqr::design(model, p, point, &w, &keep).map_err(control_error)
    }

    /// The discrete-time LQR design at `point` for sampling period `dt`.
    pub fn design_discrete(
        &self,
        model: &'static dyn DynModel,
        p: &[f64],
        point: &OperatingPoint,
        dt: f64,
    ) -> CliResult<DlqrDesign> {
        let (w, keep) = self.weights_and_keep(model)?;
        dlqr::design(model, p, point, &w, &keep, dt).map_err(control_error)
    }

    /// The LQR weights and the coordinates to keep, parsed.
    pub fn weights_and_keep(
        &self,
        model: &'static dyn DynModel,
    ) -> CliResult<(Weights, Vec<usize>)> {
        let w = Weights {
            state: weights("--weights-state", &self.weights_state)?,
            input: weights("--weights-input", &self.weights_input)?,
        };
        Ok((w, keep_indices(model, &self.keep)?))
    }
}

/// The coordinate indices of `--keep` names.
pub fn keep_indices(model: &'static dyn DynModel, keep: &[String]) -> CliResult<Vec<usize>> {
    let info = model.info();
    {
        keep.iter()
            .map(|n| {
                info.coordinates
                    .iter()
                    .position(|s| s.name == n.trim())
                    .ok_or_else(|| {
                        CliError::usage(format!(
                            "--keep {n}: not a coordinate of model {}; coordinates: {}",
                            info.name,
                            names(info.coordinates).join(", ")
                        ))
                    })
            })
            .collect::<CliResult<Vec<usize>>>()
    }
}

/// The parameter indices of a flag's comma-separated parameter names (`--estimate`,
/// `--sensitivity`): each known and named once.
pub fn parameter_list(flag: &str, model: &dyn DynModel, list: &str) -> CliResult<Vec<usize>> {
    let info = model.info();
    let mut out = Vec::new();
    for name in list.split(',').map(str::trim) {
        let i = info.param_index(name).ok_or_else(|| {
            CliError::usage(format!(
                "{flag}: unknown parameter '{name}' for model {}; valid names: {}",
                info.name,
                info.parameters
                    .iter()
                    .map(|p| p.name)
                    .collect::<Vec<_>>()
                    .join(", ")
            ))
        })?;
        if out.contains(&i) {
            return Err(CliError::usage(format!(
                "{flag}: parameter '{name}' is named twice"
            )));
        }
        out.push(i);
    }
    Ok(out)
}
