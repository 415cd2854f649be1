//! Reading numbers, vectors and parameter sets from flags and files.

use crate::error::{CliError, CliResult};
use serde_json::Value;
use twbr_model::ModelInfo;

/// Parses one finite number; `what` names the flag or field for the message.
pub fn parse_number(what: &str, text: &str) -> CliResult<f64> {
    let v: f64 = text
        .trim()
        .parse()
        .map_err(|_| CliError::usage(format!("{what}: '{}' is not a number", text.trim())))?;
    if !v.is_finite() {
        return Err(CliError::usage(format!(
            "{what}: {} is not a finite number",
            text.trim()
        )));
    }
    Ok(v)
}

/// `text` parsed as a number ([`parse_number`]), or `default` when the flag is absent.
pub fn number(flag: &str, text: Option<&str>, default: f64) -> CliResult<f64> {
    text.map_or(Ok(default), |t| parse_number(flag, t))
}

/// `v` when it is positive, else an error naming `flag`.
pub fn positive(flag: &str, v: f64) -> CliResult<f64> {
    if v > 0.0 {
        Ok(v)
    } else {
        Err(CliError::usage(format!("{flag} must be positive, got {v}")))
    }
}

/// Parses a comma-separated vector of exactly `names.len()` finite numbers.
pub fn parse_vector(what: &str, text: &str, names: &[&str]) -> CliResult<Vec<f64>> {
    let parts: Vec<&str> = text.split(',').collect();
    if parts.len() != names.len() {
        return Err(CliError::usage(format!(
            "{what} needs {} comma-separated numbers ({}), got {}",
            names.len(),
            names.join(","),
            parts.len()
        )));
    }
    parts
        .iter()
        .zip(names)
        .map(|(p, n)| parse_number(&format!("{what} ({n})"), p))
        .collect()
}

/// Checks a JSON array of exactly `names.len()` finite numbers.
pub fn json_vector(what: &str, v: &Value, names: &[&str]) -> CliResult<Vec<f64>> {
    let arr = v.as_array().ok_or_else(|| {
        CliError::usage(format!(
            "{what} must be an array of {} numbers",
            names.len()
        ))
    })?;
    if arr.len() != names.len() {
        return Err(CliError::usage(format!(
            "{what} needs {} numbers ({}), got {}",
            names.len(),
            names.join(","),
            arr.len()
        )));
    }
    arr.iter()
        .zip(names)
        .map(|(x, n)| {
            x.as_f64()
                .filter(|x| x.is_finite())
                .ok_or_else(|| CliError::usage(format!("{what} ({n}): {x} is not a finite number")))
        })
        .collect()
}

/// A parameter vector of one model, filled from defaults, files and `--set`.
#[derive(Debug, Clone)]
pub struct ParamSet {
    info: &'static ModelInfo,
    values: Vec<f64>,
}

impl ParamSet {
    /// The model's defaults.
    pub fn defaults(info: &'static ModelInfo) -> Self {
        ParamSet {
            info,
            values: info.default_params(),
        }
    }

    /// Sets one parameter by name, checking the name, finiteness and sign.
    pub fn set(&mut self, where_: &str, name: &str, value: f64) -> CliResult {
        let i = self.info.param_index(name).ok_or_else(|| {
            CliError::usage(format!(
                "{where_}: unknown parameter '{name}' for model {}; valid names: {}",
                self.info.name,
                self.info.param_names()
            ))
        })?;
        if !value.is_finite() {
            return Err(CliError::usage(format!(
                "{where_}: parameter {name} = {value} is not finite"
            )));
        }
        let p = &self.info.parameters[i];
        if p.positive && value <= 0.0 {
            return Err(CliError::usage(format!(
                "{where_}: parameter {name} must be positive ({}), got {value}",
                p.meaning
            )));
        }
        self.values[i] = value;
        Ok(())
    }

    /// Applies a JSON object `{NAME: VALUE, ...}` (any subset of the names).
    pub fn apply_json(&mut self, where_: &str, v: &Value) -> CliResult {
        let obj = v.as_object().ok_or_else(|| {
            CliError::usage(format!(
                "{where_}: parameters must be a JSON object of name: number"
            ))
        })?;
        for (name, value) in obj {
            let x = value.as_f64().ok_or_else(|| {
                CliError::usage(format!(
                    "{where_}: parameter {name} must be a number, got {value}"
                ))
            })?;
            self.set(where_, name, x)?;
        }
        Ok(())
    }

    /// Applies a parameter file (a JSON object with any subset of the names).
    pub fn apply_file(&mut self, path: &str) -> CliResult {
        let text = std::fs::read_to_string(path)
            .map_err(|e| CliError::usage(format!("--params {path}: cannot read: {e}")))?;
        let v: Value = serde_json::from_str(&text)
            .map_err(|e| CliError::usage(format!("--params {path}: not valid JSON: {e}")))?;
        self.apply_json(&format!("--params {path}"), &v)
    }

    /// Applies one `--set NAME=VALUE`.
    pub fn apply_assignment(&mut self, text: &str) -> CliResult {
        let (name, value) = text
            .split_once('=')
            .ok_or_else(|| CliError::usage(format!("--set {text}: expected NAME=VALUE")))?;
        let value = parse_number(&format!("--set {name}"), value)?;
        self.set("--set", name.trim(), value)
    }

    /// Defaults, then the file, then each `--set`, in that order.
    pub fn from_flags(
        info: &'static ModelInfo,
        file: Option<&str>,
        sets: &[String],
    ) -> CliResult<Self> {
        let mut p = ParamSet::defaults(info);
        if let Some(f) = file {
            p.apply_file(f)?;
        }
        for s in sets {
            p.apply_assignment(s)?;
        }
        Ok(p)
    }

    /// The values, in the model's parameter order.
    pub fn values(&self) -> &[f64] {
        &self.values
    }
}
